"""Reading a file whose size is bounded before it is read: regular files only.

A FIFO, socket or device (``/dev/zero`` never ends; a FIFO blocks until a writer comes) is
refused before anything is read; so is a regular file larger than the bound, and one that grows
past it while it is read. Each caller words the refusal for its users (:class:`UnreadableFile`
says which refusal it is).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

#: :attr:`UnreadableFile.kind` values
MISSING, DIRECTORY, SPECIAL, TOO_LARGE, GREW, FAILED = (
    "missing",
    "directory",
    "special",
    "too large",
    "grew",
    "failed",
)


class UnreadableFile(Exception):
    """``path`` was not read: ``kind`` (one of the module's constants), ``size`` [B] (the
    file's, for TOO_LARGE), ``reason`` (the system's words, for FAILED)."""

    def __init__(self, kind: str, size: int = 0, reason: str = "", opening: bool = False) -> None:
        super().__init__(kind, size, reason)
        self.kind, self.size, self.reason = kind, size, reason
        #: for FAILED: whether opening the file failed (else reading it)
        self.opening = opening


def read_regular_file(path: Path | str, max_bytes: int, *, read: bool = True) -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` [B] (``read`` False: only
    checked, ``b""`` returned); :class:`UnreadableFile` otherwise."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise UnreadableFile(MISSING) from None
    except IsADirectoryError:
        raise UnreadableFile(DIRECTORY) from None
    except OSError as error:
        raise UnreadableFile(FAILED, reason=str(error.strerror or error), opening=True) from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise UnreadableFile(DIRECTORY)
        if not stat.S_ISREG(info.st_mode):
            raise UnreadableFile(SPECIAL)
        if info.st_size > max_bytes:
            raise UnreadableFile(TOO_LARGE, size=info.st_size)
        if not read:
            return b""
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as stream:
            data = stream.read(max_bytes + 1)
    except OSError as error:
        raise UnreadableFile(FAILED, reason=str(error.strerror or error)) from None
    finally:
        os.close(fd)
    if len(data) > max_bytes:
        raise UnreadableFile(GREW)
    return data
