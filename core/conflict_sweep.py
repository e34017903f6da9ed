"""Eq. 6 over a whole chain group in O(n log n) per axis: an interval sweep, not all pairs.

Two constraints of one chain and priority conflict on an axis when both weight it and their
position (or force) ranges do not meet. Per axis and kind, the ranges are sorted by their lower
end once; the partners of a range ``[lo, hi]`` that lie wholly above it are then a suffix of that
order (lower end > ``hi``), found by bisection. Counting every conflict costs O(n log n); listing
them costs one step per listed conflict, and at most ``limit`` are listed, so a group of n
constraints costs O(n log n + limit) whatever the number of conflicting pairs (up to n²/4).

The listed conflicts are sorted as the pairwise check listed them: by first member, second
member, axis, then position before force. When there are more than ``limit``, the ones listed are
the first ``limit`` the sweep meets (axis by axis), in that order.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from .constraints import AxisConflict, LinkageConstraint
from .ranges import Range

#: Kinds of range per axis, in the order conflicts are listed.
KINDS = ("position", "force")


def _pairs_above(lo: np.ndarray, hi: np.ndarray) -> tuple[int, Iterator[tuple[int, int]]]:
    """Disjoint pairs among non-empty ranges: how many, and an iterator over them as (a, b)
    indices where range b lies wholly above range a."""
    order = np.argsort(lo, kind="stable")
    sorted_lo = lo[order]
    starts = np.searchsorted(sorted_lo, hi, side="right")  # first b with lo_b > hi_a
    count = int((len(lo) - starts).sum())

    def pairs() -> Iterator[tuple[int, int]]:
        for a, start in enumerate(starts.tolist()):
            for b in order[start:].tolist():
                yield a, b

    return count, pairs()


def _pairs_with_empty(empty: np.ndarray) -> tuple[int, Iterator[tuple[int, int]]]:
    """Pairs with an empty range in them (an empty range meets nothing): how many, and them."""
    n = len(empty)
    e = int(empty.sum())
    count = e * (n - e) + e * (e - 1) // 2

    def pairs() -> Iterator[tuple[int, int]]:
        for a in np.flatnonzero(empty).tolist():
            for b in range(n):
                if b != a and (not empty[b] or a < b):
                    yield a, b

    return count, pairs()


def axis_conflicts(
    members: Sequence[LinkageConstraint], limit: int
) -> tuple[int, list[AxisConflict]]:
    """Every Eq. 6 conflict among ``members`` (one chain and priority): the number of
    conflicting (pair, axis, kind) triples, and at most ``limit`` of them."""
    if len(members) < 2:
        return 0, []
    weights = np.stack([m.weights for m in members]).astype(bool)  # (n, 6)
    ranges = {
        "position": np.stack([m.positions for m in members]),  # (n, 6, 2)
        "force": np.stack([m.forces for m in members]),
    }
    axes = members[0].axes
    total = 0
    found: list[tuple[int, int, int, int]] = []  # (first, second, axis, kind)
    for axis in range(6):
        index = np.flatnonzero(weights[:, axis])
        if len(index) < 2:
            continue
        for k, kind in enumerate(KINDS):
            lo = ranges[kind][index, axis, 0]
            hi = ranges[kind][index, axis, 1]
            empty = lo > hi
            full = np.flatnonzero(~empty)
            count, pairs = _pairs_above(lo[full], hi[full])
            lists = [(count, ((full[a], full[b]) for a, b in pairs))]
            if empty.any():
                lists.append(_pairs_with_empty(empty))
            for count, pairs in lists:
                total += count
                for a, b in pairs:
                    if len(found) >= limit:
                        break
                    i, j = sorted((int(index[a]), int(index[b])))
                    found.append((i, j, axis, k))
    found.sort()
    return total, [_conflict(members, i, j, axes[axis], KINDS[k], axis) for i, j, axis, k in found]


def _conflict(
    members: Sequence[LinkageConstraint], i: int, j: int, name: str, kind: str, axis: int
) -> AxisConflict:
    def rng(m: LinkageConstraint) -> Range:
        return m.position_range(axis) if kind == "position" else m.force_range(axis)

    a, b = members[i], members[j]
    return AxisConflict(name, kind, rng(a), rng(b), a.sources, b.sources)


def merge_all(members: Sequence[LinkageConstraint]) -> LinkageConstraint:
    """One constraint for a conflict-free group: per axis the intersection of the ranges of the
    members that weight it (a free axis keeps the last member's ranges), weights OR-ed, sources
    concatenated, the highest priority, hard axes OR-ed, the smallest completion precision
    and the largest control gain. Equals folding :meth:`LinkageConstraint.merged_with` over
    the group, in O(n) instead of O(n²) source copies."""
    first = members[0]
    if len(members) == 1:
        return first
    weights = np.stack([m.weights for m in members]).astype(bool)  # (n, 6)
    merged = {}
    for kind in KINDS:
        stacked = np.stack([getattr(m, kind + "s") for m in members])  # (n, 6, 2)
        lo = np.where(weights, stacked[:, :, 0], -np.inf).max(axis=0)
        hi = np.where(weights, stacked[:, :, 1], np.inf).min(axis=0)
        free = ~weights.any(axis=0)
        lo[free] = stacked[-1, free, 0]
        hi[free] = stacked[-1, free, 1]
        merged[kind] = np.column_stack((lo, hi))
    return LinkageConstraint(
        first.linkage,
        first.tool,
        first.object,
        merged["position"],
        merged["force"],
        weights.any(axis=0).astype(float),
        tuple(s for m in members for s in m.sources),
        min(m.priority for m in members),
        hard=np.stack([m.hard for m in members]).max(axis=0),
        # the stricter completion precision and the faster gain per axis (NaN: not stated)
        completion_precisions=np.fmin.reduce([m.completion_precisions for m in members]),
        control_gains=np.fmax.reduce([m.control_gains for m in members]),
    )
