"""The ``--watch`` poller on its own: a save that lands while it reads the closure is not lost.

The race (it failed a clean CI run once): the poller read the old file's closure, the editor's
save landed, and the poller then took the new file's (mtime, size, inode) as "seen" — so the
new file never looked changed and was never loaded. Here the save is made to land exactly
inside that read, every time.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import anyio
from symbolink.service import watch


@dataclass
class _Kb:
    digest: str


@dataclass
class _Snapshot:
    kb: _Kb


class _State:
    """Serves the digest it was given; a reload records the digest of the file as it is."""

    def __init__(self, path: Path, digest: str) -> None:
        self.path = path
        self.current = _Snapshot(_Kb(digest))
        self.reloads: list[str | None] = []

    def reload(self, trigger: str) -> None:
        assert trigger == "watch"
        digest, _ = watch.closure_digest(self.path, (self.path,))
        self.reloads.append(digest)
        self.current = _Snapshot(_Kb(digest))


def _run_watcher(state: _State, path: Path, reads_before_save: int, monkeypatch) -> None:
    """Run the poller until it reloads (at most a few seconds); the edit replaces ``path``
    right after the poller's read number ``reads_before_save`` of the closure returns."""
    original = watch.closure_digest
    reads = []

    def read_then_save(root: Path, known: tuple[Path, ...]):
        result = original(root, known)
        reads.append(result[0])
        if len(reads) == reads_before_save:
            saving = path.with_name(".saving")
            saving.write_bytes(path.read_bytes() + b"\n<!-- edited -->\n")
            os.replace(saving, path)
        return result

    monkeypatch.setattr(watch, "closure_digest", read_then_save)

    async def main() -> None:
        async with anyio.create_task_group() as tasks:
            tasks.start_soon(watch.watch_ontology, state, lambda: path, 0.01)
            with anyio.move_on_after(10):
                while not state.reloads:
                    await anyio.sleep(0.01)
            tasks.cancel_scope.cancel()

    anyio.run(main)


def test_a_save_during_the_pollers_read_of_the_closure_is_reloaded(owl_copy, monkeypatch):
    serving, _ = watch.closure_digest(owl_copy, (owl_copy,))
    state = _State(owl_copy, serving)
    # Read 1 is the start-up read; read 2 is the first comparison with the serving digest.
    _run_watcher(state, owl_copy, reads_before_save=2, monkeypatch=monkeypatch)
    edited, _ = watch.closure_digest(owl_copy, (owl_copy,))
    assert edited != serving
    assert state.reloads == [edited]


def test_a_save_between_the_start_up_read_and_the_first_poll_is_reloaded(owl_copy, monkeypatch):
    serving, _ = watch.closure_digest(owl_copy, (owl_copy,))
    state = _State(owl_copy, serving)
    _run_watcher(state, owl_copy, reads_before_save=1, monkeypatch=monkeypatch)
    assert state.reloads == [watch.closure_digest(owl_copy, (owl_copy,))[0]]
