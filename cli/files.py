"""Reading the files a command is given: regular files only, with a size cap, as UTF-8.

A FIFO, device or directory is refused before anything is read (opened non-blocking, so a FIFO
without a writer cannot hang the command); a file larger than its cap is refused after reading
at most the cap plus one byte (``/dev/zero`` included); text that is not UTF-8 is refused with the
line and column of the first bad byte. Every refusal is a :class:`SymbolinkError` (exit 2).
Text echoed to the terminal goes through :func:`printable` so control characters in a file
cannot move the cursor or recolour the terminal.
"""

from __future__ import annotations

import contextlib
import os
import re
from pathlib import Path

from symbolink.core import SymbolinkError
from symbolink.core.bounded_read import (
    DIRECTORY,
    GREW,
    MISSING,
    SPECIAL,
    TOO_LARGE,
    UnreadableFile,
    read_regular_file,
)

#: Size caps [bytes] per kind of file.
MAX_PLAN_BYTES = 262_144
MAX_SCENE_BYTES = 1_048_576
MAX_ONTOLOGY_BYTES = 64 * 1_048_576
MAX_ROBOT_BYTES = 16 * 1_048_576

#: C0 and C1 control characters but newline and tab, DEL, and lone surrogates.
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\ud800-\udfff]")


def printable(text: str) -> str:
    """``text`` with control characters shown as escapes (``\\x1b``), safe for a terminal."""
    return _CONTROL.sub(
        lambda m: m.group().encode("unicode_escape", "backslashreplace").decode(), text
    )


def check_regular(path: Path, what: str, max_bytes: int) -> None:
    """Refuse ``path`` unless it is a regular file of at most ``max_bytes``; a missing file is
    left to the loader, which says so in its own words."""
    if os.path.lexists(path):
        read_bytes(path, what, max_bytes, read=False)


def read_bytes(path: Path, what: str, max_bytes: int, *, read: bool = True) -> bytes:
    """The content of the regular file ``path`` (at most ``max_bytes``)."""
    shown = printable(str(path))
    try:
        return read_regular_file(path, max_bytes, read=read)
    except UnreadableFile as refusal:
        kind = refusal.kind
        if kind == MISSING:
            message = f"cannot read {what} file {shown!r}: no such file"
        elif kind in (DIRECTORY, SPECIAL):
            shape = "a directory" if kind == DIRECTORY else "not a regular file"
            message = f"{what} {shown!r} is {shape}; give a regular file"
        elif kind == TOO_LARGE:
            message = f"{what} {shown!r}: input is {refusal.size} bytes; the limit is {max_bytes}"
        elif kind == GREW:
            message = (
                f"{what} {shown!r}: input is more than {max_bytes} bytes; the limit is {max_bytes}"
            )
        else:
            verb = "open" if refusal.opening else "read"
            message = f"{what} {shown!r}: cannot {verb}: {refusal.reason}"
        raise SymbolinkError(message) from None


def read_text(path: Path, what: str, max_bytes: int) -> str:
    """The UTF-8 text of the regular file ``path``; undecodable bytes are refused with where."""
    data = read_bytes(path, what, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        column = error.start - (data.rfind(b"\n", 0, error.start) + 1) + 1
        raise SymbolinkError(
            f"{what} {printable(str(path))!r} is not UTF-8: byte {error.start} "
            f"(line {line}, column {column}): {error.reason}"
        ) from None


def plot_formats() -> frozenset[str]:
    """The file suffixes matplotlib's ``savefig`` writes (``.png``, ``.svg``, …); an error
    saying how to install matplotlib where it is missing (an optional dependency)."""
    from symbolink.evaluation.figures import pyplot

    pyplot()  # matplotlib is there (else the error says how to install it)
    from matplotlib.backend_bases import FigureCanvasBase

    return frozenset("." + name for name in FigureCanvasBase.get_supported_filetypes())


def check_output(path: Path, what: str, *, plot: bool = False) -> None:
    """Refuse an output ``path`` that cannot be written, before any work is done: the path must
    not be a folder, a plot's suffix must name an image format, and the folder must exist and
    be writable."""
    shown = printable(str(path))
    if path.is_dir():
        raise SymbolinkError(f"{what} {shown!r} is a directory; give a file name")
    if plot and path.suffix.lower() not in (formats := plot_formats()):
        raise SymbolinkError(
            f"{what} {shown!r}: unknown image format {path.suffix or '(no suffix)'!r}; "
            f"use one of: {', '.join(sorted(formats))}"
        )
    folder = path.parent
    if not folder.is_dir():
        folder_shown = printable(str(folder))
        raise SymbolinkError(f"{what} {shown!r}: the folder {folder_shown!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise SymbolinkError(f"{what} {shown!r}: the folder is not writable")


def write_atomically(path: Path, text: str, what: str = "--json") -> None:
    """Write ``text`` (UTF-8) to ``path`` beside it first, then rename: never a half-written
    results file, and no temporary file left when either step fails."""
    temporary = path.with_name(path.name + ".tmp")
    try:
        temporary.write_text(text, encoding="utf-8")
        os.replace(temporary, path)
    except OSError as error:
        with contextlib.suppress(OSError):
            temporary.unlink()
        raise SymbolinkError(
            f"{what} {printable(str(path))!r}: cannot write: {error.strerror or error}"
        ) from None
