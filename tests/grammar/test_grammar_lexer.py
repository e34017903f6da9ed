"""The compiled lexer (lark-cython): pure-Python Lark's tokens, positions and errors."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import pytest
from lark import Lark
from symbolink.grammar import GrammarError, parse_text
from symbolink.grammar.designator import parser
from symbolink.grammar.lalr_runtime import CountingLexer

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


def _lexer() -> CountingLexer:
    lexer = parser()[0].parser.lexer
    assert isinstance(lexer, CountingLexer)
    return lexer


def _tokens(lexer: CountingLexer, text: str) -> list:
    state, tokens = lexer.make_lexer_state(text), []
    with pytest.raises(EOFError):  # how lark-cython's lexer says the text is over
        while True:
            tokens.append(lexer.next_token(state, None))
    return tokens


@pytest.mark.parametrize("text", TEXTS)
def test_the_tokens_and_their_positions_are_larks_own(text):
    larks = [_fields(t) for t in Lark(GRAMMAR, parser="lalr", lexer="basic").lex(text)]
    ours = [_fields(t) for t in _tokens(_lexer(), text)]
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


BAD_TEXTS = [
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
