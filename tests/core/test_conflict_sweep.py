"""The interval sweep of Eq. 6 equals the pairwise check, and its work is bounded by size."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from symbolink.core import INF, ConstraintSet, Linkage, LinkageConstraint
from symbolink.core import conflict_sweep as sweep
from symbolink.service.answers import StepOut

CYL = Linkage.CYLINDRICAL
BOUNDS = st.sampled_from([-INF, -1.0, 0.0, 0.5, 1.0, 2.0, INF])


@st.composite
def members(draw):
    n = draw(st.integers(1, 7))
    out = []
    for _ in range(n):
        positions = np.array([sorted(draw(st.tuples(BOUNDS, BOUNDS))) for _ in range(6)])
        forces = np.array([sorted(draw(st.tuples(BOUNDS, BOUNDS))) for _ in range(6)])
        if draw(st.booleans()):  # an empty range is possible on the wire of a merge result
            positions[0] = (1.0, 0.0)
        weights = np.array(draw(st.lists(st.sampled_from([0.0, 1.0]), min_size=6, max_size=6)))
        out.append(LinkageConstraint(CYL, "t", "o", positions, forces, weights))
    return out


def pairwise(group):
    return [c for i, a in enumerate(group) for b in group[i + 1 :] for c in a.conflicts_with(b)]


def merged_by_folding(group):
    merged = group[0]
    for other in group[1:]:
        merged = merged.merged_with(other)
    return merged


@settings(max_examples=300, deadline=None)
@given(members())
def test_the_sweep_lists_what_the_pairwise_check_lists_in_its_order(group):
    expected = pairwise(group)
    count, found = sweep.axis_conflicts(group, limit=1000)
    assert count == len(expected)
    assert found == expected
    if not expected:
        merged, folded = sweep.merge_all(group), merged_by_folding(group)
        assert np.array_equal(merged.positions, folded.positions)
        assert np.array_equal(merged.forces, folded.forces)
        assert np.array_equal(merged.weights, folded.weights)
        assert merged.sources == folded.sources


def opposed(n):
    """n constraints on one chain, half wanting height 0, half height 1: n²/4 conflicts."""
    group = []
    for k in range(n):
        positions = np.tile([-INF, INF], (6, 1))
        positions[2] = (k % 2, k % 2)
        weights = np.zeros(6)
        weights[2] = 1
        group.append(
            LinkageConstraint(CYL, "t", "o", positions, np.tile([-INF, INF], (6, 1)), weights)
        )
    return group


def test_conflicts_are_counted_in_full_but_listed_up_to_the_limit(monkeypatch):
    made = []
    real = sweep.AxisConflict

    def counting(*args):
        made.append(1)
        return real(*args)

    monkeypatch.setattr(sweep, "AxisConflict", counting)
    for n in (40, 400, 2000):
        made.clear()
        step = ConstraintSet.build("s", opposed(n))
        assert step.conflict_count == (n // 2) * (n - n // 2)
        assert len(step.conflicts) == len(made) == 100  # the work of listing is bounded
        assert not step.compatible
        assert StepOut.wire_of(step)["conflict_count"] == step.conflict_count


def test_the_build_never_compares_pairs(monkeypatch):
    calls = []
    monkeypatch.setattr(LinkageConstraint, "conflicts_with", lambda *a: calls.append(a) or ())
    monkeypatch.setattr(LinkageConstraint, "merged_with", lambda *a: calls.append(a))
    step = ConstraintSet.build("s", opposed(300)[::2])  # 150 alike: no conflict, one merge
    assert calls == []
    assert step.compatible and len(step.chains) == 1
    assert len(step.chains[0].sources) == 0
