"""Reading the files a command is given: regular files only, with a size cap, as UTF-8.

A FIFO, device or directory is refused before anything is read (opened non-blocking, so a FIFO
without a writer cannot hang the command); a file larger than its cap is refused after reading
at most the cap plus one byte (``/dev/zero`` included); text that is not UTF-8 is refused with the
line and column of the first bad byte. Every refusal is a :class:`SymbolinkError` (exit 2).
Text echoed to the terminal goes through :func:`printable` so control characters in a file
cannot move the cursor or recolour the terminal.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

from symbolink.core import SymbolinkError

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
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise SymbolinkError(f"cannot read {what} file {shown!r}: no such file") from None
    except OSError as error:
        raise SymbolinkError(f"{what} {shown!r}: cannot open: {error.strerror}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "a directory" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise SymbolinkError(f"{what} {shown!r} is {kind}; give a regular file")
        if info.st_size > max_bytes:
            raise SymbolinkError(
                f"{what} {shown!r}: input is {info.st_size} bytes; the limit is {max_bytes}"
            )
        if not read:
            return b""
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as stream:
            data = stream.read(max_bytes + 1)
    except OSError as error:
        raise SymbolinkError(f"{what} {shown!r}: cannot read: {error.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > max_bytes:  # it grew while it was read
        raise SymbolinkError(
            f"{what} {shown!r}: input is more than {max_bytes} bytes; the limit is {max_bytes}"
        )
    return data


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
