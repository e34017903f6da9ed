"""Turn lark's ``UnexpectedInput`` into what went wrong, where, and what was expected.

Lark names anonymous terminals ``LPAR`` or ``__ANON_3``; messages use human names instead:
the literal itself for punctuation and keywords (``'('``), a table per grammar for patterns.

What was expected is worked out from the parser's state where the error happened, by Lark's own
code (its interactive parser on that state stack), whichever LALR runtime raised it: the
designator parser runs on lark-cython, whose errors carry its state but whose interactive parser
cannot be stepped, and its basic lexer reports every terminal as allowed where Lark's contextual
lexer names only those the parser's state takes.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from lark import Lark
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.lexer import LexerThread, PatternStr
from lark.parsers.lalr_interactive_parser import InteractiveParser
from lark.parsers.lalr_parser_state import ParseConf, ParserState

END = "end of input"


@dataclass(frozen=True, slots=True)
class Problem:
    """One syntax problem: 1-based ``line``/``column``, what was found, what would be valid."""

    line: int
    column: int
    offset: int
    unexpected: str
    expected: tuple[str, ...]

    def message(self) -> str:
        text = f"unexpected {self.unexpected}"
        if self.expected:
            text += "; expected " + ("one of: " if len(self.expected) > 1 else "")
            text += ", ".join(self.expected)
        return text


class TerminalNames:
    """Human names for one parser's terminals.

    ``patterns`` maps a named pattern terminal (``SYMBOL``) to one or more display names;
    ``order`` gives the display order (names not in it come after, literals last).
    """

    def __init__(
        self,
        parser: Lark,
        patterns: Mapping[str, tuple[str, ...]],
        order: Iterable[str] = (),
    ) -> None:
        self._names: dict[str, tuple[str, ...]] = {"$END": (END,)}
        for terminal in parser.terminals:
            if terminal.name in patterns:
                self._names[terminal.name] = patterns[terminal.name]
            elif isinstance(terminal.pattern, PatternStr):
                self._names[terminal.name] = (repr(terminal.pattern.value),)
            elif not terminal.name.startswith("__"):
                self._names[terminal.name] = (terminal.name,)
        self._rank = {name: i for i, name in enumerate(order)}
        self._terminals = frozenset(t.name for t in parser.terminals) - set(parser.ignore_tokens)
        (self._start,) = parser.options.start

    def allowed(self, error: UnexpectedCharacters) -> set[str]:
        """The terminals the parser's state takes where no terminal matched (what Lark's
        contextual lexer reports). The one-pass lexer raises its error before the parser
        has its state, which the parser then leaves on the error's interactive parser."""
        state = error.state
        if state is None:
            state = getattr(error.interactive_parser, "parser_state", None)
        if state is None:  # lexing on its own
            return set(error.allowed or ())
        takes = state.parse_conf.parse_table.states[state.position]
        return (set(takes) & self._terminals) or {"<END-OF-FILE>"}

    def accepted(self, error: UnexpectedToken) -> set[str]:
        """The terminals the parser would really accept where ``error`` happened (LALR's
        ``expected`` over-approximates), by Lark's interactive parser on a copy of the state
        stack; ``expected`` where that fails (as Lark's does when the end is among them)."""
        state = error.state
        try:
            conf = ParseConf(state.parse_conf.parse_table, {}, self._start)
            thread = LexerThread(None, None)
            copy = ParserState(conf, thread, list(state.state_stack))
            return set(InteractiveParser(None, copy, thread).accepts() or error.expected or ())
        except Exception:  # the exact set is a nicety; fall back to the table's
            return set(error.expected or ())

    def expected(self, terminals: Iterable[str]) -> tuple[str, ...]:
        """Display names for a set of lark terminal names, ignored/internal ones dropped."""
        shown: set[str] = set()
        for terminal in terminals:
            shown.update(self._names.get(terminal, ()))

        def key(name: str) -> tuple[int, int, str]:
            if name in self._rank:
                return (0, self._rank[name], name)
            return (1 if name.startswith("'") else 2 if name == END else 0, 0, name)

        return tuple(sorted(shown, key=key))


def _describe_char(text: str, offset: int) -> str:
    if offset >= len(text):
        return END
    return f"character {text[offset]!r}"


def _describe_token(value: str, kind: str) -> str:
    if kind == "$END":
        return END
    if len(value) > 40:
        value = value[:37] + "..."
    return repr(value)


def line_column(text: str, offset: int) -> tuple[int, int]:
    """1-based line and column of character ``offset`` in ``text``."""
    offset = min(max(offset, 0), len(text))
    line = text.count("\n", 0, offset) + 1
    column = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return line, column


def problem_of(error: UnexpectedInput, text: str, names: TerminalNames) -> Problem:
    """Where ``error`` happened in ``text`` and what was expected there."""
    if isinstance(error, UnexpectedCharacters):
        offset = error.pos_in_stream
        line, column = line_column(text, offset)
        return Problem(
            line, column, offset, _describe_char(text, offset), names.expected(names.allowed(error))
        )
    if isinstance(error, UnexpectedToken):
        token = error.token
        at_end = token.type == "$END" or token.start_pos is None
        offset = len(text) if at_end else token.start_pos
        line, column = line_column(text, offset)
        return Problem(
            line,
            column,
            offset,
            _describe_token(str(token), token.type),
            names.expected(names.accepted(error)),
        )
    if isinstance(error, UnexpectedEOF):
        line, column = line_column(text, len(text))
        return Problem(line, column, len(text), END, names.expected(error.expected or ()))
    offset = getattr(error, "pos_in_stream", None) or 0
    line, column = line_column(text, offset)
    return Problem(line, column, offset, "input", ())
