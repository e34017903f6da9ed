"""Translations memoised per knowledge-base snapshot.

The ranges, weights and compiled rules of a symbolic constraint depend only on its action,
tool, object and ``hard`` flag and on the snapshot (rules, sizes, linkages): they are worked
out once per snapshot and key, and each later constraint gets them with its own source (plan
name, line) and priority. A snapshot's memo lives as long as the snapshot: a reload installs
a new snapshot, whose memo starts empty (memos are keyed by the snapshot object's identity
and go with it). It holds at most :data:`MAX_ENTRIES` keys per snapshot (then it starts
over); only translations that succeeded are kept (a key's names exist in the snapshot, so the
keys are bounded by it too).

This is not the service's answer cache: it memoises no parse and no answer, only the part of
translating that is a pure function of the snapshot.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable, Hashable
from typing import Any

#: Most memoised keys per snapshot.
MAX_ENTRIES = 4096

#: id(snapshot) → its memo; an entry goes when its snapshot is collected (weakref.finalize),
#: before its id can be reused. Keyed by identity: snapshots compare equal by content.
_memos: dict[int, dict[Hashable, Any]] = {}
_lock = threading.Lock()


def memo_of(kb: Any) -> dict[Hashable, Any]:
    """The memo of the snapshot ``kb`` (empty for a snapshot not seen before)."""
    memo = _memos.get(id(kb))
    if memo is None:
        with _lock:
            memo = _memos.get(id(kb))
            if memo is None:
                memo = _memos[id(kb)] = {}
                weakref.finalize(kb, _memos.pop, id(kb), None)
    return memo


def memoised(kb: Any, key: Hashable, compute: Callable[[], Any]) -> Any:
    """``compute()``, once per snapshot ``kb`` and ``key`` (an exception is not kept)."""
    memo = memo_of(kb)
    value = memo.get(key)
    if value is None:
        value = compute()
        if len(memo) >= MAX_ENTRIES:
            memo.clear()
        memo[key] = value
    return value
