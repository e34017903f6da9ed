"""Cheap checks that run before the parser: input size and parenthesis depth.

The depth check ignores parentheses inside strings and ``;`` comments. It runs before lark so
that absurdly deep input (10,000 nested lists) is refused with a position instead of ever
reaching code that recurses over the tree.
"""

from __future__ import annotations

import re
from itertools import accumulate

from ._lark_errors import line_column
from .errors import Located

#: Strings (possibly unterminated) and comments: their parentheses do not count.
_SKIP = r""""(?:[^"\\]|\\.)*"?|'(?:[^'\\]|\\.)*'?|;[^\n]*"""
_SKIP_RE = re.compile(_SKIP, re.S)
_PAREN_RE = re.compile(r"[()]")
_SCAN_RE = re.compile(_SKIP + r"|[()]", re.S)
_DELTA = {"(": 1, ")": -1}


def byte_size(text: str) -> int:
    """Size of ``text`` in UTF-8 bytes [B]."""
    return len(text.encode("utf-8", "surrogatepass"))


def check_size(text: str, max_bytes: int) -> None:
    """Raise Located (without a position) when ``text`` is larger than ``max_bytes`` [B]."""
    if len(text) > max_bytes or (len(text) * 4 > max_bytes and byte_size(text) > max_bytes):
        raise Located(f"input is {byte_size(text)} bytes; the limit is {max_bytes}", 0, 0)


def _parens(text: str) -> list[str]:
    if '"' in text or "'" in text or ";" in text:
        text = _SKIP_RE.sub("", text)
    return _PAREN_RE.findall(text)


def peak_depth(text: str) -> int:
    """The deepest parenthesis nesting in ``text`` (0 for none)."""
    return max(accumulate(map(_DELTA.__getitem__, _parens(text))), default=0)


def check_depth(text: str, max_depth: int) -> None:
    """Raise Located at the first '(' that nests deeper than ``max_depth``."""
    # no deeper than there are '(' at all: most texts are decided by one count, in C
    if text.count("(") <= max_depth or peak_depth(text) <= max_depth:
        return
    depth = 0
    for match in _SCAN_RE.finditer(text):
        char = match.group()
        if char == "(":
            depth += 1
            if depth > max_depth:
                line, column = line_column(text, match.start())
                raise Located(
                    f"lists nested deeper than {max_depth} levels; the limit is {max_depth}",
                    line,
                    column,
                )
        elif char == ")":
            depth -= 1


def unclosed(text: str) -> tuple[int, int] | None:
    """Line and column of the innermost '(' that is never closed, or None."""
    stack: list[int] = []
    for match in _SCAN_RE.finditer(text):
        char = match.group()
        if char == "(":
            stack.append(match.start())
        elif char == ")" and stack:
            stack.pop()
    return line_column(text, stack[-1]) if stack else None
