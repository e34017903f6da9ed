"""``--watch``: reload the knowledge base when its ontology file changes on disk.

Every ``interval`` [s] the file's (mtime, size, inode) is read; after a change the watcher
waits one more interval for the writer (Protégé) to finish, then hashes the file and reloads
when the sha256 differs from the serving snapshot's digest and from the last attempt. A failed
reload (a half-written or inconsistent file) is logged and kept for /readyz and /metrics by the
:class:`~symbolink.service.state.KnowledgeState`; the previous snapshot keeps serving and the
next change is tried again. Polling needs no extra dependency and works on every filesystem
(bind mounts and ConfigMaps included).
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
from collections.abc import Callable
from pathlib import Path

import anyio

from .errors import OntologyRejected
from .state import KnowledgeState

log = logging.getLogger("symbolink.service")

Fingerprint = tuple[int, int, int]


def fingerprint(path: Path) -> Fingerprint | None:
    """``(mtime [ns], size [bytes], inode)`` of ``path``, or None when it cannot be read."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size, st.st_ino)


def file_digest(path: Path) -> str | None:
    """sha256 (hex) of the file's bytes, as the knowledge base's digest is computed."""
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


async def watch_ontology(
    state: KnowledgeState, path_of: Callable[[], Path | None], interval: float
) -> None:
    """Poll the file ``path_of()`` names every ``interval`` [s]; runs until cancelled."""
    path = path_of()
    while path is None:  # the bundled ontology's path is known once the first load is done
        await anyio.sleep(interval)
        path = path_of()
    seen = fingerprint(path)
    settled = False  # compare once with the serving digest: the file may have changed already
    attempted: str | None = None
    log.info("watching %s for changes every %.2g s", path, interval)
    while True:
        await anyio.sleep(interval)
        path = path_of()
        if path is None:
            continue
        now = fingerprint(path)
        if now != seen:
            seen, settled = now, False  # changed: let the writer finish first
            continue
        if settled or now is None:
            continue
        settled = True
        digest = await anyio.to_thread.run_sync(file_digest, path)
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
