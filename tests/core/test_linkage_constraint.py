"""Eq. 1 validation, Eq. 6 compatibility and the merge (SPEC §7; OR of importance, see errata)."""

import numpy as np
import pytest
from symbolink.core import (
    INF,
    AxisRule,
    ConstraintError,
    ConstraintSet,
    ConstraintSource,
    Linkage,
    LinkageConstraint,
    Mode,
    Relation,
    SymbolicConstraint,
)
from symbolink.service.answers import StepOut

CYL = Linkage.CYLINDRICAL


def constraint(ranges: dict[str, tuple[float, float]], tool="spatula", obj="oven", name=None):
    """A constraint weighting exactly the axes in ``ranges``."""
    positions = np.tile([-INF, INF], (6, 1))
    weights = np.zeros(6)
    for axis, (lo, hi) in ranges.items():
        i = CYL.axes.index(axis)
        positions[i] = (lo, hi)
        weights[i] = 1
    source = ConstraintSource(
        SymbolicConstraint("test", tool, obj, Mode.KEEP, name=name),
        tuple(
            AxisRule(a, Relation.EQUAL, (lo + hi) / 2, (hi - lo) / 2)
            for a, (lo, hi) in ranges.items()
        ),
    )
    return LinkageConstraint(
        CYL, tool, obj, positions, np.tile([-INF, INF], (6, 1)), weights, (source,)
    )


def test_shape_and_weights_are_validated():
    with pytest.raises(ConstraintError, match="shape"):
        LinkageConstraint(CYL, "a", "b", np.zeros((2, 6)), np.zeros((6, 2)), np.zeros(6))
    with pytest.raises(ConstraintError, match="0/1"):
        LinkageConstraint(CYL, "a", "b", np.zeros((6, 2)), np.zeros((6, 2)), np.full(6, 0.5))


def test_arrays_are_read_only():
    c = constraint({"height": (0.0, 1.0)})
    with pytest.raises(ValueError):
        c.positions[0, 0] = 3.0


def test_overlapping_weighted_axes_are_compatible_and_merge_to_the_intersection():
    a = constraint({"height": (0.0, 1.0)}, name="a")
    b = constraint({"height": (0.5, 2.0), "pitch": (-0.2, 0.2)}, name="b")
    assert a.compatible_with(b)
    merged = a.merged_with(b)
    assert merged.position_range("height").lo == 0.5
    assert merged.position_range("height").hi == 1.0
    # OR of importance: pitch matters in b, so it matters in the merge.
    assert merged.is_weighted("pitch")
    assert merged.position_range("pitch").hi == pytest.approx(0.2)
    assert not merged.is_weighted("angle")
    assert [s.label for s in merged.sources] == ["a", "b"]


def test_disjoint_weighted_axis_is_a_named_conflict():
    under = constraint({"height": (-INF, -0.01)}, name="cu")
    over = constraint({"height": (0.2, INF)}, name="co")
    conflicts = under.conflicts_with(over)
    assert [c.axis for c in conflicts] == ["height"]
    assert "cu" in str(conflicts[0]) and "co" in str(conflicts[0])
    with pytest.raises(ConstraintError, match="conflicting"):
        under.merged_with(over)


def test_disjoint_ranges_on_an_unweighted_axis_do_not_conflict():
    a = constraint({"height": (0.0, 1.0)})
    b = constraint({"pitch": (0.0, 0.1)})
    # b leaves height free even though its stored range is unbounded; a leaves pitch free.
    assert a.compatible_with(b)


def test_constraints_on_different_chains_are_not_merged():
    a = constraint({"height": (0.0, 1.0)}, obj="oven")
    b = constraint({"height": (5.0, 6.0)}, obj="pancake")
    assert a.compatible_with(b)
    with pytest.raises(ConstraintError, match="different chains"):
        a.merged_with(b)


def test_constraint_set_merges_per_chain_and_reports_conflicts_without_merging():
    ok = ConstraintSet.build(
        "s",
        [
            constraint({"pitch": (-0.2, 0.2)}, obj="oven", name="cp"),
            constraint({"height": (0.0, 0.1)}, obj="oven", name="x"),
            constraint({"distance": (0.0, 0.0)}, obj="pancake", name="cu"),
        ],
    )
    assert ok.compatible
    assert len(ok.constraints) == 3
    assert sorted(c.object for c in ok.chains) == ["oven", "pancake"]
    oven = next(c for c in ok.chains if c.object == "oven")
    assert oven.is_weighted("pitch") and oven.is_weighted("height")

    bad = ConstraintSet.build(
        "s",
        [
            constraint({"height": (-INF, -0.01)}, name="cu"),
            constraint({"height": (0.2, INF)}, name="co"),
        ],
    )
    assert not bad.compatible
    assert len(bad.chains) == 2  # left unmerged
    wire = StepOut.wire_of(bad)
    assert wire["compatible"] is False
    assert wire["conflicts"][0]["axis"] == "height"


def test_same_frames_on_two_linkages_are_two_chains_not_a_crash():
    cyl = constraint({"height": (0.0, 1.0)}, name="cyl")
    positions = np.tile([-INF, INF], (6, 1))
    positions[2] = (0.0, 0.5)  # z
    cart = LinkageConstraint(
        Linkage.CARTESIAN,
        "spatula",
        "oven",
        positions,
        np.tile([-INF, INF], (6, 1)),
        np.eye(6)[2],
    )
    step = ConstraintSet.build("s", [cyl, cart])
    assert step.compatible
    assert sorted(c.linkage.value for c in step.chains) == ["cartesian", "cylindrical"]
    with pytest.raises(ConstraintError, match=r"\(cylindrical\) and .*\(cartesian\)"):
        cyl.merged_with(cart)
