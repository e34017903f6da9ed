"""Read designator or plan text: ``parse_text`` and ``parse_file``.

Order of work: size limit, parenthesis-depth pre-scan, one LALR pass that builds the nodes
(its lexer, :mod:`.one_pass_lexer`, reads the text once), then the plan reader. Every problem
leaves as a :class:`GrammarError` with the source, line, column, the line's text and what was
expected; lark's exceptions are converted here only.
"""

from __future__ import annotations

import os
from pathlib import Path

from lark.exceptions import UnexpectedCharacters, UnexpectedInput
from symbolink.core.designator import Plan

from . import lalr_runtime, limits
from ._lark_errors import END, problem_of
from .designator import parser
from .errors import GrammarError, Located
from .plan import SourceText, read_plan

#: Default limits: the largest input [B] and the deepest list nesting accepted.
MAX_BYTES = 262_144
MAX_DEPTH = 64
#: The source name of standard input in errors and spans.
STDIN = "<stdin>"


def _line_text(text: str, line: int) -> str:
    if line <= 0:
        return ""
    lines = text.split("\n", line)
    return lines[line - 1].rstrip("\r") if line <= len(lines) else ""


def _error(
    text: str, source: str, message: str, line: int, column: int, expected=()
) -> GrammarError:
    return GrammarError(
        message,
        source=source,
        line=line,
        column=column,
        line_text=_line_text(text, line),
        expected=tuple(expected),
    )


def _syntax_error(error: UnexpectedInput, text: str, source: str) -> GrammarError:
    """The one place where lark's UnexpectedInput becomes a GrammarError."""
    _, names = parser()
    problem = problem_of(error, text, names)
    message = f"syntax error: {problem.message()}"
    line, column = problem.line, problem.column
    if (
        isinstance(error, UnexpectedCharacters)
        and text[problem.offset : problem.offset + 1] in "\"'"
    ):
        message = "syntax error: string is never closed (a quote starts here and no quote ends it)"
    elif problem.unexpected == END:
        opened = limits.unclosed(text)
        if opened is not None:
            message = (
                f"syntax error: this '(' is never closed (the input ends at line {line}, "
                f"column {column}); expected one of: {', '.join(problem.expected)}"
            )
            line, column = opened
    return _error(text, source, message, line, column, problem.expected)


def parse_text(
    text: str,
    *,
    source: str = "<text>",
    max_bytes: int = MAX_BYTES,
    max_depth: int = MAX_DEPTH,
) -> Plan:
    """Read designators, triples or one ``(plan ...)`` from ``text``.

    Bare instructions are read as the plan ``main`` with one step ``main``. ``source`` names
    the text in messages. Raises GrammarError for text larger than ``max_bytes`` [B], lists
    nested deeper than ``max_depth``, syntax errors and plans that do not hold together.
    """
    if not isinstance(text, str):
        raise GrammarError(f"expected text (str), got {type(text).__name__}", source=source)
    try:
        limits.check_size(text, max_bytes)
        limits.check_depth(text, max_depth)
        lark, _ = parser()
        try:
            items = lalr_runtime.parse(lark, text)
        except UnexpectedInput as error:
            raise _syntax_error(error, text, source) from None
        return read_plan(items, SourceText(text))
    except Located as problem:
        raise _error(
            text, source, problem.message, problem.line, problem.column, problem.expected
        ) from None


def decode_utf8(data: bytes, source: str) -> str:
    """``data`` as text (UTF-8, a leading BOM dropped); :class:`GrammarError` at the line and
    column of the first byte that is not UTF-8 (``source`` ``"<stdin>"``: standard input)."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        start = error.start
        line_start = data.rfind(b"\n", 0, start) + 1
        line = data.count(b"\n", 0, start) + 1
        column = len(data[line_start:start].decode("utf-8-sig", "replace")) + 1
        line_end = data.find(b"\n", start)
        line_text = data[line_start : None if line_end < 0 else line_end].decode("utf-8", "replace")
        raise GrammarError(
            f"the {'input' if source == STDIN else 'file'} is not valid UTF-8: byte "
            f"0x{data[start]:02x} cannot start or continue a character here; "
            + ("send UTF-8 text" if source == STDIN else "save the file as UTF-8"),
            source=source,
            line=line,
            column=column,
            line_text=line_text.rstrip("\r"),
        ) from None


def parse_file(
    path: str | os.PathLike[str],
    *,
    max_bytes: int = MAX_BYTES,
    max_depth: int = MAX_DEPTH,
) -> Plan:
    """Read the plan in the UTF-8 file at ``path`` (see :func:`parse_text`).

    Raises GrammarError naming the path when it is missing or unreadable, when it is larger
    than ``max_bytes`` [B], or with the line and column of the first byte that is not UTF-8.
    """
    source = os.fspath(path)
    file = Path(source)
    try:
        with file.open("rb") as stream:
            data = stream.read(max_bytes + 1)
            if len(data) > max_bytes:
                size = os.fstat(stream.fileno()).st_size
                # A pipe or device reports size 0: say only what was seen.
                said = f"{size} bytes" if size > max_bytes else f"more than {max_bytes} bytes"
                raise GrammarError(f"input is {said}; the limit is {max_bytes}", source=source)
    except FileNotFoundError:
        raise GrammarError("no such file", source=source) from None
    except IsADirectoryError:
        raise GrammarError("is a directory, not a plan file", source=source) from None
    except OSError as error:
        raise GrammarError(
            f"cannot read {source}: {error.strerror or error}", source=source
        ) from None
    return parse_text(
        decode_utf8(data, source), source=source, max_bytes=max_bytes, max_depth=max_depth
    )
