"""A Lark lexer that reads the grammar's own terminals with one regular expression per text.

Lark's basic and contextual lexers spend about 2 µs of Python per token (a line counter object,
a scanner call and attribute writes per match; 60 % of parsing a 150-character designator).
This lexer is a plain Lark custom lexer (``Lark(lexer=TerminalLexer)``): it builds one
alternation of the grammar's terminals, in the order Lark's basic lexer tries them (priority,
then width and length), so it finds the same tokens; it walks the text with it, counting lines
only in terminals that can hold a newline. Ignored terminals (whitespace, comments) are skipped
without making tokens.

Errors are the ones Lark's contextual lexer raises: a character no terminal matches is an
``UnexpectedCharacters`` whose ``allowed`` set is what the parser accepts in its state there;
a token the parser does not accept becomes Lark's own ``UnexpectedToken``.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

from lark import Token
from lark.exceptions import UnexpectedCharacters
from lark.lexer import BasicLexer, Lexer, LexerState


class TerminalLexer(Lexer):
    """The grammar's terminals as one compiled alternation; tokens carry positions like Lark's
    (1-based ``line``/``column``, ``end_column`` one past the last character)."""

    __future_interface__ = 2

    def __init__(self, conf: Any) -> None:
        basic = BasicLexer(conf)  # validates the terminals and sorts them as Lark would
        self._pattern = re.compile(
            "|".join(f"(?P<{t.name}>{t.pattern.to_regexp()})" for t in basic.terminals),
            conf.g_regex_flags,
        )
        self._ignore = frozenset(conf.ignore)
        self._multiline = basic.newline_types
        self._terminals = frozenset(t.name for t in basic.terminals)
        self._terminals_by_name = conf.terminals_by_name
        #: Number of texts lexed, for tests that count passes (each text is read once); not
        #: atomic across threads, so exact only for requests one at a time.
        self.texts = 0

    def lex(self, lexer_state: LexerState, parser_state: Any) -> Iterator[Token]:
        """The tokens of ``lexer_state``'s text, not counting ignored terminals."""
        self.texts += 1
        text = lexer_state.text.text
        pos, end = lexer_state.text.start, lexer_state.text.end
        line, line_start = 1, 0
        match, ignore, multiline = self._pattern.match, self._ignore, self._multiline
        while pos < end:
            found = match(text, pos, end)
            if found is None:
                raise self._unexpected(text, pos, line, pos - line_start + 1, parser_state)
            kind, stop = found.lastgroup, found.end()
            if kind in multiline:
                newlines = text.count("\n", pos, stop)
                if newlines:
                    start_line, start_column = line, pos - line_start + 1
                    line += newlines
                    line_start = text.rfind("\n", pos, stop) + 1
                    if kind not in ignore:
                        yield Token(
                            kind,
                            found.group(),
                            pos,
                            start_line,
                            start_column,
                            line,
                            stop - line_start + 1,
                            stop,
                        )
                    pos = stop
                    continue
            if kind not in ignore:
                column = pos - line_start + 1
                yield Token(kind, found.group(), pos, line, column, line, column + stop - pos, stop)
            pos = stop

    def _unexpected(
        self, text: str, pos: int, line: int, column: int, parser_state: Any
    ) -> UnexpectedCharacters:
        """What the contextual lexer raises here: the terminals the parser's state accepts."""
        try:
            accepts = parser_state.parse_conf.parse_table.states[parser_state.position]
            allowed = (set(accepts) & self._terminals) - self._ignore
        except AttributeError:  # no parser state (lexing on its own)
            allowed = set(self._terminals - self._ignore)
        return UnexpectedCharacters(
            text,
            pos,
            line,
            column,
            allowed=allowed or {"<END-OF-FILE>"},
            state=parser_state,
            terminals_by_name=self._terminals_by_name,
        )
