"""The one-pass lexer (grammar/one_pass_lexer.py): pure-Python Lark's tokens, positions and
errors."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lark import Lark
from symbolink.grammar import GrammarError, parse_text
from symbolink.grammar.designator import parser
from symbolink.grammar.one_pass_lexer import OnePassLexer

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


def _lexer() -> OnePassLexer:
    lexer = parser()[0].parser.lexer
    assert isinstance(lexer, OnePassLexer)
    return lexer


def _tokens(lexer: OnePassLexer, text: str) -> list:
    tokens, error = lexer.tokens(text)
    assert error is None
    return tokens


#: The one-pass lexer's edges: CRLF, tabs, form feeds, names in other scripts, a string over
#: lines followed by more tokens, comments at the end, text that is only ignored.
EDGES = [
    "(perform\r\n\t(an action\r\n\t\t(type push)))\r\n",
    "(\u0430\u0431\u0432 \u00e9t\u00e9 \u4e2d\u6587 ?\u00fc \u00b5m)\f(x)",
    "(a 'one\ntwo\n\nthree' b\n  c) \"x\ny\" (d)",
    "(a) ; trailing comment",
    "  \n\t ; only a comment\n",
    "(a -1.5e3 +2 .5 1d0 1.0f0 x1 :k *s* </a> !b)",
]


@pytest.mark.parametrize("text", TEXTS + EDGES)
def test_the_tokens_and_their_positions_are_larks_own(text):
    larks = [_fields(t) for t in Lark(GRAMMAR, parser="lalr", lexer="basic").lex(text)]
    ours = [_fields(t) for t in _tokens(_lexer(), text)]
    assert ours == larks
    assert len(ours) > 3 or text in EDGES


#: Texts where a character no terminal takes stops the lexer (unterminated strings too).
UNLEXABLE = [
    "(a #)",
    "(a 'never closed)",
    '(a "never\nclosed',
    "(a\r\n\t b)\r\n\t\u00a0",
    "(\u00e9t\u00e9 \u2603)",
    "(a 1abc)",
    "(x)\n\n   ; c\n  '",
]


@pytest.mark.parametrize("text", UNLEXABLE)
def test_where_no_terminal_matches_is_where_lark_stops(text):
    """The tokens before the bad character and the error's offset, line and column are
    pure-Python Lark's (its basic lexer on the same grammar)."""
    from lark.exceptions import UnexpectedCharacters

    larks = []
    with pytest.raises(UnexpectedCharacters) as caught:
        for token in Lark(GRAMMAR, parser="lalr", lexer="basic").lex(text):
            larks.append(_fields(token))
    tokens, error = _lexer().tokens(text)
    assert [_fields(t) for t in tokens] == larks
    expected = caught.value
    assert error is not None
    assert (error.pos_in_stream, error.line, error.column, error.char) == (
        expected.pos_in_stream,
        expected.line,
        expected.column,
        expected.char,
    )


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


BAD_TEXTS = [
    *UNLEXABLE,
    "(x 'y')\r\n\t(b # c)",  # CRLF and a tab before the bad character
    "(x b))\n#",  # a syntax error before a character no terminal takes: the first is reported
    "(a (b c) ,)",  # LALR reduces before it sees the comma: expected is wider than accepted
    "(perform\n  (an action # push))",  # a character no terminal takes
    "('a' 'b',)",
    "(?x = )",
    "(a ?b = ?c = d)",
    "(a 1abc)",
    "('a',,)",
    "())",
    "(perform (an action (type push)",
]


@pytest.mark.parametrize("text", BAD_TEXTS)
def test_syntax_errors_expect_what_pure_python_lark_expects(text):
    from lark.exceptions import UnexpectedInput
    from symbolink.grammar._lark_errors import problem_of

    compiled, names = parser()
    python = Lark(GRAMMAR, parser="lalr", lexer="contextual", maybe_placeholders=False)
    problems = []
    for lark in (compiled, python):
        with pytest.raises(UnexpectedInput) as caught:
            lark.parse(text)
        problems.append(problem_of(caught.value, text, names))
    assert problems[0] == problems[1]
    assert problems[0].expected


def test_a_parse_calls_no_python_equality_or_hash_of_larks_rules_and_tokens(monkeypatch):
    """The parse loop's table is keyed by plain strings and identity-hashed reductions
    (lalr_runtime.compile_tables): no Rule or Token method runs per reduction."""
    import lark.grammar
    import lark.lexer

    compiled, _ = parser()  # built (its tables made) before the spies are in
    calls: list[str] = []
    for owner, name in [
        (lark.grammar.Rule, "__eq__"),
        (lark.grammar.Rule, "__hash__"),
        (lark.grammar.Symbol, "__eq__"),
        (lark.lexer.Token, "__eq__"),
    ]:
        real = getattr(owner, name)

        def spy(*args, _real=real, _name=f"{owner.__name__}.{name}"):
            calls.append(_name)
            return _real(*args)

        monkeypatch.setattr(owner, name, spy)
    tree = compiled.parse((EXAMPLES / "pancake_designators.plan").read_text("utf-8"))
    assert tree  # parsed, with the transformer's nodes
    assert calls == []
    with pytest.raises(GrammarError):  # errors still work them out from the same table
        parse_text("(perform (an action (type push)")


#: Pieces random texts are made of: every terminal's characters, their edges and a few that
#: no terminal takes.
PIECES = [
    "(",
    ")",
    " ",
    "\n",
    "\r\n",
    "\t",
    "\f",
    ",",
    "=",
    ";",
    "'",
    '"',
    "\\",
    "?",
    ":",
    "-",
    "+",
    ".",
    "1",
    "0.5",
    "1e3",
    "1d0",
    "abc",
    "désig:an",
    "中",
    "é",
    "#",
    "\u00a0",
    "'a b'",
    '"x\ny"',
]


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(PIECES), max_size=30).map("".join))
def test_random_texts_lex_as_pure_python_lark_lexes_them(text):
    """Tokens, positions and where a character no terminal takes stops the lexer: the same
    as pure-Python Lark's basic lexer on the same grammar, for any text of these pieces."""
    from lark.exceptions import UnexpectedCharacters

    larks, stop = [], None
    try:
        for token in _PYTHON_LEXER.lex(text):
            larks.append(_fields(token))
    except UnexpectedCharacters as error:
        stop = (error.pos_in_stream, error.line, error.column)
    tokens, error = _lexer().tokens(text)
    assert [_fields(t) for t in tokens] == larks
    assert (None if error is None else (error.pos_in_stream, error.line, error.column)) == stop


_PYTHON_LEXER = Lark(GRAMMAR, parser="lalr", lexer="basic")
