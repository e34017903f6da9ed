"""The grammar layer's errors: where the text is wrong and what would have been valid."""

from __future__ import annotations

from symbolink.core import SymbolinkError

#: Longest excerpt of a source line shown under a message, in characters.
_MAX_EXCERPT = 100


def _excerpt(line_text: str, column: int) -> tuple[str, int]:
    """Cut a long line to a window around ``column``; return the text and the new column."""
    if len(line_text) <= _MAX_EXCERPT:
        return line_text, column
    start = max(0, min(column - 1 - _MAX_EXCERPT // 2, len(line_text) - _MAX_EXCERPT))
    window = line_text[start : start + _MAX_EXCERPT]
    prefix = "..." if start else ""
    suffix = "..." if start + _MAX_EXCERPT < len(line_text) else ""
    return prefix + window + suffix, column - start + len(prefix)


def _caret(line_text: str, column: int) -> str:
    """A caret under ``column`` (1-based) of ``line_text``, keeping its tabs so it lines up."""
    head = line_text[: max(column - 1, 0)]
    return "".join("\t" if ch == "\t" else " " for ch in head) + "^"


class GrammarError(SymbolinkError):
    """Designator or plan text that cannot be read.

    ``line`` and ``column`` are 1-based (0 when the problem has no position, e.g. a missing
    file); ``line_text`` is that source line; ``expected`` lists what would have been valid there,
    in human names (``SYMBOL``, ``'('``, ``end of input``). ``str(err)`` reads
    ``source:line:column: message`` followed by the line and a caret.
    """

    title = "syntax error"

    def __init__(
        self,
        message: str,
        *,
        source: str = "<text>",
        line: int = 0,
        column: int = 0,
        line_text: str = "",
        expected: tuple[str, ...] = (),
    ) -> None:
        super().__init__(
            message,
            source=source,
            line=line,
            column=column,
            line_text=line_text,
            expected=list(expected),
        )
        self.source = source
        self.line = line
        self.column = column
        self.line_text = line_text
        self.expected = tuple(expected)

    def __str__(self) -> str:
        if not self.line:
            return f"{self.source}: {self.message}"
        head = f"{self.source}:{self.line}:{self.column}: {self.message}"
        if not self.line_text.strip():
            return head
        text, column = _excerpt(self.line_text.rstrip("\r\n"), self.column)
        return f"{head}\n{text}\n{_caret(text, column)}"


class ExpressionError(SymbolinkError):
    """An offset expression (``radius(obj2) + 0.03``) that cannot be parsed or evaluated.

    ``text`` is the expression, ``column`` the 1-based column of the problem (0 when it is not
    about one place, e.g. division by zero at evaluation), ``expected`` what would have been
    valid there.
    """

    title = "invalid offset expression"

    def __init__(
        self,
        message: str,
        *,
        text: str = "",
        column: int = 0,
        expected: tuple[str, ...] = (),
        **details: object,
    ) -> None:
        where = f" at column {column}" if column else ""
        full = f"offset expression {text!r}{where}: {message}" if text else message
        super().__init__(full, text=text, column=column, expected=list(expected), **details)
        self.text = text
        self.column = column
        self.expected = tuple(expected)


class Located(Exception):
    """Raised inside the grammar layer with a position; the reader turns it into GrammarError.

    ``line``/``column`` are 1-based. Never escapes ``symbolink.grammar``.
    """

    def __init__(
        self, message: str, line: int, column: int, expected: tuple[str, ...] = ()
    ) -> None:
        super().__init__(message)
        self.message = message
        self.line = line
        self.column = column
        self.expected = expected
