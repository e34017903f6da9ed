"""The designator parser's lexer: the grammar's terminals, one compiled alternation, one pass.

lark-cython's basic lexer calls Python's ``re`` once per token from C, through a scanner that
loops over its patterns, a line counter and a callback lookup per token: about half of a
designator's parse (70 µs of 140 for the 39 tokens of the service's benchmark designator).
This lexer (the ``BasicLexer`` plugin given to ``Lark``) compiles the same alternation Lark's
scanner compiles, from Lark's own terminal definitions in Lark's order (priority, then width
and length, then name, as ``lark.lexer.BasicLexer`` sorts them, with the same keyword
``unless`` analysis), and walks it with ``Pattern.scanner(text).match``: each match starts
where the last one ended, as Lark's loop does, and the first alternative that matches wins,
as in Lark's. So it finds the same tokens, of the same types (keywords retyped by a dict),
with the same values, offsets, lines and columns (lines counted only at tokens that lie
after a newline); ignored terminals make no tokens.

The whole text is read before the parse starts and the parser is fed the tokens from a list
(:class:`TokenThread`: its ``next_token`` is C, ``next`` over a ``chain``), so no Python runs
per token between the parser and the lexer. A character no terminal takes is raised as
lark-cython raises it (``UnexpectedCharacters``, every terminal allowed) when the parser asks
for the token that would be there, after the tokens before it have been parsed, so an earlier
syntax error is still the one reported; the parser's state at that point is on the error's
``interactive_parser``, where ``_lark_errors`` finds what that state takes.
"""

from __future__ import annotations

from functools import partial
from itertools import chain
from typing import Any

from lark.exceptions import UnexpectedCharacters
from lark.lexer import BasicLexer, PatternStr, UnlessCallback, _create_unless
from lark_cython import Token


def _keywords(callbacks: dict[str, Any]) -> dict[str, dict[str, str]]:
    """Lark's ``unless`` callbacks (a pattern terminal's match that equals a string terminal
    is retyped to it) as ``{pattern terminal: {string: string terminal}}``."""
    keywords: dict[str, dict[str, str]] = {}
    for name, callback in callbacks.items():
        terminals = getattr(getattr(callback, "scanner", None), "terminals", None)
        if not isinstance(callback, UnlessCallback) or terminals is None:
            raise ValueError(f"the one-pass lexer takes no lexer callbacks (terminal {name})")
        if any(not isinstance(t.pattern, PatternStr) or t.pattern.flags for t in terminals):
            raise ValueError(f"the one-pass lexer retypes only plain string keywords ({name})")
        keywords[name] = {t.pattern.value: t.name for t in terminals}
    return keywords


class OnePassLexer:
    """The grammar's terminals as one alternation; :meth:`tokens` reads a text in one pass.

    Counts the texts it has read (``texts``), for tests that count passes (each text is read
    once); not atomic across threads, so exact only for requests one at a time.
    """

    def __init__(self, conf: Any) -> None:
        if conf.use_bytes or conf.callbacks:
            raise ValueError("the one-pass lexer reads str text and takes no lexer callbacks")
        basic = BasicLexer(conf)  # validates the terminals and sorts them as Lark does
        terminals, callbacks = _create_unless(
            basic.terminals, conf.g_regex_flags, conf.re_module, conf.use_bytes
        )
        self._keywords = _keywords(callbacks)
        self._ignore = frozenset(conf.ignore)
        if not self._ignore <= basic.newline_types:
            raise ValueError("the one-pass lexer counts every newline of ignored text")
        self._newline_types = basic.newline_types
        # Lark's alternation, each terminal's group moved behind its pattern as an empty
        # marker: the same language and choices, but Python's re can turn a branch down by
        # its first character when the branch does not start with a group.
        self._scanner = conf.re_module.compile(
            "|".join(f"(?:{t.pattern.to_regexp()})(?P<{t.name}>)" for t in terminals),
            conf.g_regex_flags,
        ).scanner
        self._allowed = ({t.name for t in terminals} - self._ignore) or {"<END-OF-FILE>"}
        self._terminals_by_name = conf.terminals_by_name
        self.texts = 0

    def tokens(self, text: str) -> tuple[list[Token], UnexpectedCharacters | None]:
        """The tokens of ``text`` up to the first character no terminal takes, and the error
        there (None when the whole text was read)."""
        self.texts += 1
        tokens: list[Token] = []
        append, ignore, size = tokens.append, self._ignore, len(text)
        line, base, pos = 1, -1, 0  # base: the offset before the current line's first character
        newline = text.find("\n")  # the first newline after the last token (size: none)
        newline = size if newline < 0 else newline
        for match in iter(self._scanner(text).match, None):
            kind = match.lastgroup
            if kind in ignore:
                continue
            start, end = match.span()
            if end > newline:  # a newline before this token (ignored text) or inside it
                line, base = _advance(text, pos, start, line, base)
                first_line, column = line, start - base
                if kind in self._newline_types:
                    line, base = _advance(text, start, end, line, base)
                value = text[start:end]
                append(Token(kind, value, start, first_line, column, line, end - base, end))
                newline = text.find("\n", end)
                newline = size if newline < 0 else newline
            else:
                append(
                    Token(kind, text[start:end], start, line, start - base, line, end - base, end)
                )
            pos = end
        if self._keywords:
            _retype(tokens, self._keywords)
        stop = _scan_end(self._scanner(text, pos), pos)
        if stop == size:
            return tokens, None
        line, base = _advance(text, pos, stop, line, base)
        error = UnexpectedCharacters(
            text,
            stop,
            line,
            stop - base,
            allowed=set(self._allowed),
            token_history=tokens[-1:] or None,
            terminals_by_name=self._terminals_by_name,
        )
        return tokens, error


def _advance(text: str, start: int, end: int, line: int, base: int) -> tuple[int, int]:
    """``line`` and ``base`` after the newlines of ``text[start:end]``."""
    newlines = text.count("\n", start, end)
    if newlines:
        return line + newlines, text.rfind("\n", start, end)
    return line, base


def _scan_end(scanner: Any, pos: int) -> int:
    """Where the scanning that stopped at ``pos`` (after the last token) really stopped: past
    the ignored text that follows it."""
    for match in iter(scanner.match, None):
        pos = match.end()
    return pos


def _retype(tokens: list[Token], keywords: dict[str, dict[str, str]]) -> None:
    """Lark's ``unless`` callbacks: a keyword matched by a pattern terminal takes its type."""
    for token in tokens:
        words = keywords.get(token.type)
        if words is not None:
            token.type = words.get(token.value, token.type)


def _end(error: UnexpectedCharacters | None):
    """The tail of a token stream: lark's end of text (``EOFError``), or the lexing error."""
    raise EOFError if error is None else error
    yield  # a generator: raised when the parser asks for the token after the last one


class TokenThread:
    """The ``LexerThread`` plugin: the parser's token source for one text (its tokens read in
    one pass by :class:`OnePassLexer`); ``next_token(parser_state)`` is ``next`` in C."""

    __slots__ = ("next_token",)

    def __init__(self, tokens: list[Token], error: UnexpectedCharacters | None) -> None:
        self.next_token = partial(next, chain(tokens, _end(error)))

    @classmethod
    def from_text(cls, lexer: OnePassLexer, text: str) -> TokenThread:
        """The tokens of ``text`` (what Lark's frontend calls once per parse)."""
        return cls(*lexer.tokens(text))
