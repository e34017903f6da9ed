"""The one-pass terminal lexer: Lark's tokens and positions, each text read once."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import pytest
from lark import Lark
from lark.lexer import LexerState, TextSlice
from symbolink.grammar import GrammarError, parse_text
from symbolink.grammar.designator import parser
from symbolink.grammar.fast_lexer import TerminalLexer

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
GRAMMAR = resources.files("symbolink.grammar").joinpath("designator.lark").read_text("utf-8")

TEXTS = [
    "(perform (an action (type push)))",
    "(a location (under pancake))\n\n; a comment (with parentheses)\n('lift', 'spatula')",
    '(an object (name "two\nlines") (pose ((0.5 -1.5e3 .5) (0 0 0 1d0))))',
    "('move under', 'spatula', 'pancake')  ('keep horizontal',)\r\n(desig:an action (:type flip))",
    "(?x ?y = (a location (on oven)) \"é ü\" 'x\\'y') ()",
    (EXAMPLES / "pancake.plan").read_text("utf-8"),
    (EXAMPLES / "pancake_designators.plan").read_text("utf-8"),
]


def _fields(token) -> tuple:
    return (
        token.type,
        str(token),
        token.start_pos,
        token.line,
        token.column,
        token.end_line,
        token.end_column,
        token.end_pos,
    )


def _lexer() -> TerminalLexer:
    lexer = parser()[0].parser.lexer
    assert isinstance(lexer, TerminalLexer)
    return lexer


@pytest.mark.parametrize("text", TEXTS)
def test_the_tokens_and_their_positions_are_larks_own(text):
    larks = [_fields(t) for t in Lark(GRAMMAR, parser="lalr", lexer="basic").lex(text)]
    ours = [_fields(t) for t in _lexer().lex(LexerState(TextSlice.cast_from(text)), None)]
    assert ours == larks
    assert len(ours) > 3


def test_a_text_is_lexed_once_per_parse():
    lexer = _lexer()
    before = lexer.texts
    plan = parse_text((EXAMPLES / "pancake.plan").read_text("utf-8"))
    assert lexer.texts - before == 1
    assert len(plan.steps) == 4


def test_a_character_no_terminal_takes_is_located_with_what_the_parser_wanted():
    lexer = _lexer()
    before = lexer.texts
    with pytest.raises(GrammarError) as caught:
        parse_text("(perform\n  (an action # push))")
    assert (caught.value.line, caught.value.column) == (2, 14)
    assert "'('" in caught.value.expected and "SYMBOL" in caught.value.expected
    assert lexer.texts - before == 1  # the error is found in the one pass, not by a re-read
