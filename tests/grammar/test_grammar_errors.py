"""Malformed input: every error says where (line, column) and what would have been valid."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from symbolink.core import SymbolinkError
from symbolink.grammar import GrammarError, parse_file, parse_text

MALFORMED = Path(__file__).parents[1] / "fixtures" / "designators" / "malformed"
CASES = sorted(p for p in MALFORMED.iterdir() if p.suffix in (".lisp", ".plan"))
_EXPECT = re.compile(r"; expect: (\d+):(\d+) (.+)")


def test_there_are_malformed_fixtures() -> None:
    assert len(CASES) >= 20


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.name)
def test_malformed_fixture_reports_its_position(path: Path) -> None:
    match = _EXPECT.match(path.read_text().splitlines()[0])
    assert match, f"{path.name} lacks its '; expect: LINE:COLUMN TEXT' line"
    line, column, fragment = int(match[1]), int(match[2]), match[3]
    with pytest.raises(GrammarError) as caught:
        parse_file(path)
    error = caught.value
    assert (error.line, error.column) == (line, column), str(error)
    assert fragment in error.message
    assert error.source == str(path)
    assert error.line_text == path.read_text().splitlines()[line - 1]


def test_message_format_with_caret(tmp_path: Path) -> None:
    path = tmp_path / "bad.plan"
    path.write_text("(perform (an action\n  (type push)))\n  (type push))\n")
    with pytest.raises(GrammarError) as caught:
        parse_file(path)
    first, shown, caret = str(caught.value).splitlines()
    assert first.startswith(f"{path}:3:14: syntax error: unexpected ')'; expected ")
    assert shown == "  (type push))"
    assert caret == " " * 13 + "^"


def test_expected_uses_human_names() -> None:
    with pytest.raises(GrammarError) as caught:
        parse_text("(an action (type push) ,)")
    error = caught.value
    assert set(error.expected) >= {"SYMBOL", "STRING", "NUMBER", "VARIABLE", "'('", "')'"}
    assert not any("ANON" in name or name in ("LPAR", "RPAR", "$END") for name in error.expected)
    assert "__" not in str(error)


def test_details_for_problem_documents() -> None:
    with pytest.raises(GrammarError) as caught:
        parse_text("(an action\n  (type push)))", source="mem")
    error = caught.value
    assert isinstance(error, SymbolinkError)
    assert error.details["line"] == 2
    assert error.details["column"] == 15
    assert error.details["source"] == "mem"
    assert "end of input" in error.details["expected"]


def test_unclosed_paren_says_where_it_opened() -> None:
    with pytest.raises(GrammarError) as caught:
        parse_text("('lift',)\n(an action\n  (type (push)\n")
    error = caught.value
    assert (error.line, error.column) == (3, 3)  # the innermost unclosed '(' is "(type"
    assert "never closed" in error.message
    assert "line 4, column 1" in error.message  # where the input ended


def test_parens_in_strings_and_comments_do_not_count_as_unclosed() -> None:
    text = '(an action (label "(((") ; ((( \n (type push))'
    assert parse_text(text).steps[0].instructions[0].instruction.get("label").value.value == "((("


def test_tab_keeps_the_caret_aligned() -> None:
    with pytest.raises(GrammarError) as caught:
        parse_text("\t(a)")
    assert str(caught.value).splitlines()[-1] == "\t ^"


def test_empty_text() -> None:
    for text in ("", "   \n", "; only a comment"):
        with pytest.raises(GrammarError, match="no instructions"):
            parse_text(text)


def test_non_text_is_refused() -> None:
    with pytest.raises(GrammarError, match="str"):
        parse_text(b"(an action)")  # type: ignore[arg-type]


def test_missing_file_names_the_path(tmp_path: Path) -> None:
    missing = tmp_path / "nope.plan"
    with pytest.raises(GrammarError) as caught:
        parse_file(missing)
    assert str(missing) in str(caught.value)
    assert caught.value.source == str(missing)


def test_directory_is_refused(tmp_path: Path) -> None:
    with pytest.raises(GrammarError, match="directory"):
        parse_file(tmp_path)


def test_undecodable_utf8_reports_first_bad_byte(tmp_path: Path) -> None:
    path = tmp_path / "latin1.plan"
    # line 2: '  (note "é" (type pu' then a Latin-1 byte; é is one character (2 bytes in UTF-8)
    path.write_bytes(b'(an action\n  (note "\xc3\xa9") (type pu\xe9sh)))\n')
    with pytest.raises(GrammarError) as caught:
        parse_file(path)
    error = caught.value
    assert (error.line, error.column) == (2, 22)
    assert "UTF-8" in error.message
    assert "0xe9" in error.message


def test_utf8_bom_is_accepted(tmp_path: Path) -> None:
    path = tmp_path / "bom.plan"
    path.write_bytes(b"\xef\xbb\xbf('lift', 'spatula')\n")
    assert parse_file(path).steps[0].instructions[0].text == "('lift', 'spatula')"


def test_symbols_may_use_any_script() -> None:
    action = parse_text("(an action (type wenden) (objekt spätel))").steps[0].instructions[0]
    assert action.instruction.get("objekt").value.name == "spätel"


def test_stray_character_is_a_syntax_error_with_its_column() -> None:
    with pytest.raises(GrammarError) as caught:
        parse_text("(an action (type flip) (cost 5€))")
    # "(an action (type flip) (cost 5" is 30 characters; '5€' is not a number nor a word
    assert caught.value.column == 30
    assert "'5'" in caught.value.message or "character" in caught.value.message
