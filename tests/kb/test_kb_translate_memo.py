"""translate's memo (kb/memo.py): one worked-out answer per constraint and snapshot."""

from __future__ import annotations

import dataclasses
import gc
import importlib

import numpy as np
from symbolink.core import Mode, SymbolicConstraint
from symbolink.kb import memo, translate
from symbolink.kb.memo import memo_of


def test_a_repeated_constraint_is_worked_out_once_per_snapshot_with_its_own_source(kb, monkeypatch):
    translate_module = importlib.import_module("symbolink.kb.translate")  # not the function
    worked: list[str] = []
    real = translate_module._translate
    monkeypatch.setattr(
        translate_module, "_translate", lambda c, k: worked.append(c.action) or real(c, k)
    )
    kb = dataclasses.replace(kb)  # a snapshot of its own: other tests filled the session's memo
    first = translate(SymbolicConstraint("over", "spatula", "pancake", Mode.MOVE), kb)
    named = SymbolicConstraint("over", "spatula", "pancake", Mode.MOVE, name="again", priority=2)
    again = translate(named, kb)
    fresh = real(named, kb)  # worked out anew: what the memoised answer must equal
    for field in ("positions", "forces", "weights", "hard", "completion_precisions"):
        assert np.array_equal(getattr(again, field), getattr(fresh, field), equal_nan=True)
    assert again.sources == fresh.sources and again.sources[0].constraint is named
    assert (again.priority, first.priority) == (2, 0)
    assert first.sources[0].constraint.name is None  # the first answer is not changed
    # hard is part of the key: its ranges differ in the hard flags
    hard = translate(dataclasses.replace(named, hard=True), kb)
    assert hard.hard.any() and not again.hard.any()
    assert len(worked) == 2  # over/spatula/pancake once, and once more with hard


def test_a_new_snapshot_starts_with_an_empty_memo(kb):
    translate(SymbolicConstraint("over", "spatula", "pancake", Mode.MOVE), kb)
    assert memo_of(kb)
    reloaded = dataclasses.replace(kb)  # another snapshot object (as a reload makes)
    assert reloaded is not kb and memo_of(reloaded) == {}


def test_a_snapshot_s_memo_goes_with_it():
    class Snapshot:  # any object the memo can key (a KnowledgeBase in the service)
        pass

    snapshot = Snapshot()
    memo.memoised(snapshot, "key", lambda: "value")
    assert id(snapshot) in memo._memos
    key = id(snapshot)
    del snapshot
    gc.collect()
    assert key not in memo._memos
