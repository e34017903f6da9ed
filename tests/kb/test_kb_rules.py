"""Every row of SPEC §3, checked numerically against the ranges it must produce.

Expected values are computed here from the paper's table (written out below, independently of
the ontology) and the KB's object sizes, with the interval arithmetic of SPEC §3.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from symbolink.core import INF, Ignored, Linkage, Mode
from symbolink.core.designator import NamedInstruction, Triple
from symbolink.kb import translate_instruction

PI = math.pi


def run(kb, action, tool=None, obj=None):
    result = translate_instruction(NamedInstruction(Triple(action, tool, obj)), kb)
    assert not isinstance(result, Ignored), result.reason
    return result


def half(kb, name, prop):
    value = kb.object(name).size(prop)
    return 0.0 if value is None else value / 2


def _rows_without_sizes():
    """The rows whose ranges no object's size enters (orientation and angle)."""
    return {
        # point towards: (pitch, =, 0, 0.2)
        "point-towards": (
            ("point towards", "spatula.blade", "oven"),
            Linkage.CYLINDRICAL,
            {"pitch": (-0.2, 0.2)},
            {},
        ),
        # from left: (angle, =, 0.5π, 1.0)
        "from-left": (
            ("move from left", "spatula", "oven"),
            Linkage.CYLINDRICAL,
            {"angle": (0.5 * PI - 1.0, 0.5 * PI + 1.0)},
            {},
        ),
        # keep horizontal: (roll, =, 0, 0.05), (yaw, =, 0, 0.05); second object world
        "horizontal": (
            ("keep horizontal", "spatula.blade", None),
            Linkage.CYLINDRICAL,
            {"roll": (-0.05, 0.05), "yaw": (-0.05, 0.05)},
            {},
        ),
        # flip: (roll, =, 0, 0.15), (yaw, =, 0.6π, 0.1)
        "flip": (
            ("flip", "spatula", None),
            Linkage.CYLINDRICAL,
            {"roll": (-0.15, 0.15), "yaw": (0.6 * PI - 0.1, 0.6 * PI + 0.1)},
            {},
        ),
        # turn: completed to (yaw, =, 0.5π, 0.1)
        "turn": (
            ("turn", "spatula", None),
            Linkage.CYLINDRICAL,
            {"yaw": (0.5 * PI - 0.1, 0.5 * PI + 0.1)},
            {},
        ),
    }


def _sized_rows(kb):
    """The rows whose ranges the objects' sizes widen or shift (height and distance)."""
    blade_h = half(kb, "spatula.blade", "height")
    pancake_h = half(kb, "pancake", "height")
    oven_h = half(kb, "oven", "height")
    oven_r = kb.object("oven").radius
    pancake_r = kb.object("pancake").radius
    blade_l = half(kb, "spatula.blade", "length")
    next_to = pancake_r + blade_l + 0.03
    return {
        # move under: (height, <, 0, 0), (distance, =, 0, 0) — for an object on nothing
        "under": (
            ("move under", "spatula.blade", "oven"),
            Linkage.CYLINDRICAL,
            {"height": (-INF, -(0 + blade_h + oven_h)), "distance": (0.0, 0.0)},
            {},
        ),
        # move under an object resting on a support (pancake on oven): between the support's
        # top surface and the object's centre plane; the spatula is sized by its blade
        "under-supported": (
            ("move under", "spatula", "pancake"),
            Linkage.CYLINDRICAL,
            {"height": (blade_h - pancake_h, 0.0), "distance": (0.0, 0.0)},
            {},
        ),
        # move over: (height, >, 0.15, 0), (distance, <, radius(obj2), 0)
        "over": (
            ("move over", "spatula.blade", "oven"),
            Linkage.CYLINDRICAL,
            {"height": (0.15 + blade_h + oven_h, INF), "distance": (-INF, oven_r)},
            {},
        ),
        # move next to, edge to edge: (height, =, 0, 0),
        # (distance, =, radius(obj2) + length(obj1)/2 + 0.03, 0.01)
        "next-to": (
            ("move next to", "spatula", "pancake"),
            Linkage.CYLINDRICAL,
            {"height": (0.0, 0.0), "distance": (next_to - 0.01, next_to + 0.01)},
            {},
        ),
        # lift: (height, >, 0.2, 0); world has no size; the spatula is sized by its blade
        "lift": (
            ("lift", "spatula", None),
            Linkage.CYLINDRICAL,
            {"height": (0.2 + blade_h, INF)},
            {},
        ),
        # press down onto: position (height, >, -0.01, 0), force (height, =, -5 N, 1 N)
        "press-down-onto": (
            ("press down onto", "spatula.blade", "pancake"),
            Linkage.CYLINDRICAL,
            {"height": (-0.01 + blade_h + pancake_h, INF)},
            {"height": (-6.0, -4.0)},
        ),
    }


def expected_rows(kb):
    """Per rule row: (triple, linkage, {axis: (lo, hi)} for positions, {axis: (lo, hi)} for
    forces)."""
    return {**_rows_without_sizes(), **_sized_rows(kb)}


ROW_IDS = [
    "point-towards",
    "from-left",
    "under",
    "under-supported",
    "over",
    "next-to",
    "horizontal",
    "lift",
    "flip",
    "press-down-onto",
    "turn",
]


@pytest.mark.parametrize("row", ROW_IDS)
def test_rule_row_produces_the_papers_ranges(kb, row):
    rows = expected_rows(kb)
    assert set(rows) == set(ROW_IDS)  # every row is checked
    triple, linkage, positions, forces = rows[row]
    constraint = run(kb, *triple)
    assert constraint.linkage is linkage
    weighted = {a for a in constraint.axes if constraint.is_weighted(a)}
    assert weighted == set(positions) | set(forces)
    for axis in constraint.axes:
        got = constraint.position_range(axis)
        lo, hi = positions.get(axis, (-INF, INF))
        assert (got.lo, got.hi) == (pytest.approx(lo, abs=1e-12), pytest.approx(hi, abs=1e-12)), (
            axis
        )
        got_force = constraint.force_range(axis)
        flo, fhi = forces.get(axis, (-INF, INF))
        assert (got_force.lo, got_force.hi) == (pytest.approx(flo), pytest.approx(fhi)), axis


def test_unweighted_axes_are_unbounded(kb):
    constraint = run(kb, "point towards", "spatula", "oven")
    free = constraint.weights == 0
    assert free.sum() == 5
    assert np.all(constraint.positions[free] == [-INF, INF])
    assert np.all(constraint.forces == [-INF, INF])


def test_sources_carry_the_compiled_rules(kb):
    constraint = run(kb, "move over", "spatula.blade", "oven")
    (source,) = constraint.sources
    assert source.constraint.action == "over"
    assert source.constraint.mode is Mode.MOVE
    offsets = {r.axis: r.offset for r in source.rules}
    assert offsets == {"height": pytest.approx(0.15), "distance": pytest.approx(0.15)}


def test_sizes_are_the_briefs_realistic_ones(kb):
    blade = kb.object("spatula.blade")
    assert (blade.length, blade.width, blade.height) == (0.10, 0.08, 0.003)
    assert kb.object("spatula").length == 0.30
    assert (kb.object("pancake").radius, kb.object("pancake").height) == (0.07, 0.01)
    assert (kb.object("oven").radius, kb.object("oven").height) == (0.15, 0.10)
    world = kb.object("world")
    assert world.sizes == {} and world.radius is None
