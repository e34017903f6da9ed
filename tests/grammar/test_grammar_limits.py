"""Size and depth limits: refused with a position, never a RecursionError."""

from __future__ import annotations

from pathlib import Path

import pytest
from symbolink.grammar import MAX_DEPTH, GrammarError, parse_file, parse_text


def test_text_over_the_size_limit() -> None:
    text = "('lift', 'spatula')\n" * 10
    with pytest.raises(GrammarError) as caught:
        parse_text(text, max_bytes=100)
    assert caught.value.message == f"input is {len(text)} bytes; the limit is 100"


def test_size_counts_utf8_bytes_not_characters() -> None:
    text = "('lift', 'ä')"  # 13 characters, 14 bytes
    assert parse_text(text, max_bytes=14)
    with pytest.raises(GrammarError, match="input is 14 bytes; the limit is 13"):
        parse_text(text, max_bytes=13)


def test_file_over_the_size_limit(tmp_path: Path) -> None:
    path = tmp_path / "big.plan"
    path.write_text("('lift', 'spatula')\n" * 100)
    with pytest.raises(GrammarError, match="input is 2000 bytes; the limit is 1000"):
        parse_file(path, max_bytes=1000)


def test_default_limit_allows_the_default_size() -> None:
    unit = "(an action (type lift) (object spatula))\n"
    text = unit * (262_144 // len(unit))
    assert len(parse_text(text).steps[0].instructions) == 262_144 // len(unit)


def _nested(depth: int) -> str:
    return "(an action (x " + "(f " * (depth - 2) + "1" + ")" * depth


def test_nesting_at_the_limit_parses() -> None:
    assert parse_text(_nested(MAX_DEPTH))


def test_nesting_one_over_the_limit_is_refused_at_that_paren() -> None:
    with pytest.raises(GrammarError) as caught:
        parse_text(_nested(MAX_DEPTH + 1))
    # '(an action ' is 11 characters, '(x ' 3, each '(f ' 3: the 65th '(' is at column 12 + 3*63
    assert (caught.value.line, caught.value.column) == (1, 11 + 3 + 3 * (MAX_DEPTH - 2) + 1)
    assert "nested deeper than 64" in caught.value.message


@pytest.mark.parametrize("depth", [10_000, 100_000])
def test_very_deep_nesting_is_a_grammar_error_not_recursion(depth: int) -> None:
    for text in ("(" * depth + ")" * depth, "(" * depth, _nested(depth)):
        with pytest.raises(GrammarError) as caught:
            parse_text(text, max_bytes=10**7)
        assert caught.value.column == MAX_DEPTH + 1 or caught.value.line == 1
        assert len(str(caught.value).splitlines()[1]) < 200  # long line shown as an excerpt


def test_custom_depth_limit() -> None:
    text = "(an action (p (q (r 1))))"
    assert parse_text(text, max_depth=4)
    with pytest.raises(GrammarError) as caught:
        parse_text(text, max_depth=3)
    assert caught.value.column == 18


def test_parentheses_in_strings_and_comments_do_not_count() -> None:
    deep = "(" * 10_000
    text = f"(an action (label \"{deep}\") ; {deep}\n (note '{deep}'))"
    action = parse_text(text, max_bytes=10**6).steps[0].instructions[0].instruction
    assert action.get("label").value.value == deep
