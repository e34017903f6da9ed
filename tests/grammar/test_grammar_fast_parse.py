"""The recursive-descent reader (grammar/fast_parse.py) builds what the LALR parser builds, and
gives way to it on every text that does not parse."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lark.exceptions import UnexpectedInput
from symbolink.grammar import GrammarError, parse_text
from symbolink.grammar.designator import parser
from symbolink.grammar.errors import Located
from symbolink.grammar.fast_parse import read_items

ROOT = Path(__file__).resolve().parents[2]

PAPER = """(perform (an action
  (type push)
  (object (an object-part (part-of spatula) (type blade)))
  (destination ?loc = (a location (under pancake)))))"""

TEXTS = [
    PAPER,
    "('move under', 'spatula', 'pancake') ('lift',) (\"a\")",
    "(plan (step one (perform (an action (type lift)))) ; a comment\n)",
    "(desig:an action (type push) (?target (0.5 -0.5 1.5) ((0 0 0 1))) (at ()))",
    '(form ("a" "b") ("x" ?y = 1) (?x = (a location) 2) (1 2.5d0 +3))',
    "(a location (pose ?p = \"s\\n\" ?q = ('t', 'u',)))",
    "",
    "  ; only a comment",
]

BAD = [
    "(a)",  # a designator without its kind: the callback's problem
    "(an action (type push)",  # never closed
    "(an action) )",  # a stray ')'
    "(1 2)",  # a data list at the top
    "symbol",  # an atom at the top
    "(x ?a = ?b = c)",  # a chained binding
    "('a' 'b',)",  # a triple needs commas between its strings
    "(x #)",  # a character no terminal matches
    "('a', 'b', 'c', 'd')",  # four strings: the callback's problem
]


def _lalr(text: str):
    """What the LALR parser makes of ``text``: its items, or the exception's type."""
    lark, _ = parser()
    try:
        return lark.parse(text)
    except (UnexpectedInput, Located) as error:
        return type(error)


def _fast(text: str):
    lark, _ = parser()
    return read_items(text, lark.parser.lexer, lark.options.transformer)


@pytest.mark.parametrize("text", TEXTS)
def test_the_same_nodes_as_lalr(text: str) -> None:
    expected = _lalr(text)
    assert isinstance(expected, list)
    assert _fast(text) == expected


@pytest.mark.parametrize("text", BAD)
def test_what_does_not_parse_is_left_to_lalr(text: str) -> None:
    assert _fast(text) is None
    assert not isinstance(_lalr(text), list)
    with pytest.raises(GrammarError):
        parse_text(text)


def test_the_repository_plans_read_the_same() -> None:
    """Every plan file shipped with the project (examples, docs) reads to the same nodes."""
    files = sorted(p for p in ROOT.glob("examples/**/*") if p.suffix in (".lisp", ".plan"))
    read = 0
    for path in files:
        text = path.read_text("utf-8")
        expected = _lalr(text)
        if isinstance(expected, list):
            assert _fast(text) == expected, path
            read += 1
    assert read == len(files) > 0


#: Pieces of the grammar's tokens (and a few that are none), joined at random.
PIECES = ["(", ")", "(", ")", "a", "an", "action", "perform", "type", "?x", "?y", "="]
PIECES += [",", "'s'", '"t"', "''", "1", "-2.5e3", "1x", " ", "\n", "; c\n", "#", ":k"]


@settings(max_examples=3000, deadline=None)
@given(st.lists(st.sampled_from(PIECES), max_size=24), st.sampled_from([" ", ""]))
def test_random_texts_read_as_lalr_reads_them(pieces: list[str], glue: str) -> None:
    text = glue.join(pieces)
    expected = _lalr(text)
    fast = _fast(text)
    if isinstance(expected, list):
        assert fast == expected
    else:
        assert fast is None
