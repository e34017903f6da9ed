"""``--watch``: reload the knowledge base when its ontology file, or a file it imports, changes.

Every ``interval`` [s] the (mtime, size, inode) of each file of the import closure is read;
after a change the watcher waits one more interval for the writer (Protégé) to finish, then
hashes the closure (as the knowledge base's digest is computed) and reloads when it differs from
the serving snapshot's digest and from the last attempt. A failed reload (a half-written or
inconsistent file) is logged and kept for /readyz and /metrics by the
:class:`~symbolink.service.state.KnowledgeState`; the previous snapshot keeps serving and the
next change is tried again.

Why polling and not ``watchfiles`` (inotify): inotify events are not delivered for bind mounts
changed from the host, NFS, or Kubernetes ConfigMaps (updated by a symlink swap), which are
exactly where a served ontology lives; the poll of a handful of ``stat`` calls per interval
costs nothing and needs no dependency.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
from collections.abc import Callable
from pathlib import Path

import anyio
from symbolink.core import SymbolinkError
from symbolink.kb.imports import read_closure

from .errors import OntologyRejected
from .state import KnowledgeState

log = logging.getLogger("symbolink.service")

Fingerprint = tuple[tuple[int, int, int] | None, ...]


def fingerprint(paths: tuple[Path, ...]) -> Fingerprint:
    """``(mtime [ns], size [bytes], inode)`` of each of ``paths``, None for one that cannot be
    read."""
    marks = []
    for path in paths:
        try:
            st = os.stat(path)
        except OSError:
            marks.append(None)
        else:
            marks.append((st.st_mtime_ns, st.st_size, st.st_ino))
    return tuple(marks)


def file_digest(path: Path) -> str | None:
    """sha256 (hex) of the file's bytes, None when it cannot be read."""
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def closure_digest(path: Path, known: tuple[Path, ...]) -> tuple[str | None, tuple[Path, ...]]:
    """The import closure's digest (as the knowledge base computes it) and its files. When
    the closure cannot be read (a half-written file), the root file's sha256, so that the
    reload is tried and its failure reported, and the files known so far."""
    try:
        closure = read_closure(path)
    except SymbolinkError:
        return file_digest(path), tuple(dict.fromkeys((path, *known)))
    return closure.digest, closure.paths


async def watch_ontology(
    state: KnowledgeState, path_of: Callable[[], Path | None], interval: float
) -> None:
    """Poll the closure of the file ``path_of()`` names every ``interval`` [s]; runs until
    cancelled."""
    path = path_of()
    while path is None:  # the bundled ontology's path is known once the first load is done
        await anyio.sleep(interval)
        path = path_of()
    _, files = await anyio.to_thread.run_sync(closure_digest, path, (path,))
    seen = fingerprint(files)
    settled = False  # compare once with the serving digest: the file may have changed already
    attempted: str | None = None
    log.info("watching %s for changes every %.2g s", ", ".join(map(str, files)), interval)
    while True:
        await anyio.sleep(interval)
        path = path_of()
        if path is None:
            continue
        now = fingerprint(files)
        if now != seen:
            seen, settled = now, False  # changed: let the writer finish first
            continue
        if settled or all(mark is None for mark in now):
            continue
        settled = True
        digest, read = await anyio.to_thread.run_sync(closure_digest, path, files)
        if read != files:  # the closure gained or lost files: look at them once more
            files, seen, settled = read, fingerprint(read), False
        # else ``seen`` stays the marks taken before the read, so a save that lands while the
        # closure is read is still a change at the next poll.
        current = state.current
        if digest is None or digest == attempted:
            continue
        if current is not None and digest == current.kb.digest:
            continue
        attempted = digest
        log.info("%s changed; reloading the knowledge base", path)
        # A failure is logged and kept by the state; the previous snapshot serves on.
        with contextlib.suppress(OntologyRejected):
            await anyio.to_thread.run_sync(state.reload, "watch")
