"""The compiled-snapshot cache: one pickle per (ontology bytes, compiler version).

A warm start reads the pickle and never imports owlready2. Entries are written atomically
(temporary file + ``os.replace``); an entry that cannot be read, or holds something other than
the expected snapshot, is ignored (and overwritten by the next cold load).
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import pickle
import tempfile
from pathlib import Path

import platformdirs

from .snapshot import KnowledgeBase

log = logging.getLogger(__name__)

#: Environment variable naming the cache directory (default: the platform's user cache folder).
CACHE_ENV = "SYMBOLINK_CACHE_DIR"


def default_cache_dir() -> Path:
    """``$SYMBOLINK_CACHE_DIR``, else the platform's user cache folder for symbolink
    (platformdirs: ``$XDG_CACHE_HOME/symbolink`` or ``~/.cache/symbolink`` on Linux,
    ``~/Library/Caches/symbolink`` on macOS, ``%LOCALAPPDATA%\\symbolink\\Cache`` on Windows)."""
    configured = os.environ.get(CACHE_ENV)
    if configured:
        return Path(configured).expanduser()
    return Path(platformdirs.user_cache_dir("symbolink", appauthor=False))


def digest_of(data: bytes) -> str:
    """sha256 of the ontology file's bytes, hex."""
    return hashlib.sha256(data).hexdigest()


def entry_path(cache_dir: Path, digest: str, compiler_version: str) -> Path:
    key = hashlib.sha256(f"{compiler_version}\0{digest}".encode()).hexdigest()
    return cache_dir / f"kb-{key}.pickle"


def read(cache_dir: Path, digest: str, compiler_version: str) -> KnowledgeBase | None:
    """The cached snapshot for these bytes and compiler, or None (missing or unusable)."""
    path = entry_path(cache_dir, digest, compiler_version)
    try:
        with path.open("rb") as handle:
            snapshot = pickle.load(handle)
    except FileNotFoundError:
        return None
    except Exception as error:  # a corrupt or foreign entry: rebuild it
        log.info("ignoring unreadable knowledge-base cache entry %s: %s", path, error)
        return None
    if (
        not isinstance(snapshot, KnowledgeBase)
        or snapshot.digest != digest
        or snapshot.compiler_version != compiler_version
    ):
        log.info("ignoring knowledge-base cache entry %s: it holds another snapshot", path)
        return None
    return snapshot


def write(cache_dir: Path, snapshot: KnowledgeBase) -> Path | None:
    """Store ``snapshot`` atomically; returns the entry's path, None when it cannot be
    written (the cache is an optimisation: a read-only directory is not an error)."""
    path = entry_path(cache_dir, snapshot.digest, snapshot.compiler_version)
    try:
        cache_dir.mkdir(parents=True, exist_ok=True)
        fd, temporary = tempfile.mkstemp(dir=cache_dir, prefix=".kb-", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as handle:
                pickle.dump(snapshot, handle, protocol=pickle.HIGHEST_PROTOCOL)
                handle.flush()
                os.fsync(handle.fileno())
            os.replace(temporary, path)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(temporary)
            raise
    except OSError as error:
        log.warning("cannot write knowledge-base cache entry %s: %s", path, error)
        return None
    return path
