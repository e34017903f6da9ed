"""translate / translate_plan: sizes, errors as Ignored, compatibility and merge per step."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from symbolink.core import INF, Ignored, Linkage, Mode, SymbolicConstraint, UnknownNameError
from symbolink.core.designator import NamedInstruction, Plan, Span, Step, Triple
from symbolink.kb import Context, TranslationError, translate, translate_instruction, translate_plan
from symbolink.service.answers import ChainOut, TranslationOut


def item(action, tool=None, obj=None, name=None, priority=0):
    return NamedInstruction(Triple(action, tool, obj), name=name, priority=priority)


def plan(*steps, tool=None):
    context = (("tool", tool),) if tool else ()
    return Plan("test", tuple(Step(n, tuple(items)) for n, items in steps), context)


def constraint(kb, action, tool, obj, mode=Mode.MOVE):
    return translate(SymbolicConstraint(action, tool, obj, mode), kb)


# -- interval arithmetic with sizes -----------------------------------------------------------
def test_both_vertical_extents_count_above(kb):
    """'above by o' is bottom(obj1) >= top(obj2) + o: the tool's own height counts."""
    pancake = constraint(kb, "over", "pancake", "oven").position_range("height")
    blade = constraint(kb, "over", "spatula.blade", "oven").position_range("height")
    diff = (kb.object("pancake").height - kb.object("spatula.blade").height) / 2
    assert pancake.lo - blade.lo == pytest.approx(diff)
    # a tool is sized by its acting part: the spatula by its blade, not its 3 cm overall height
    spatula = constraint(kb, "over", "spatula", "pancake").position_range("height")
    blade = constraint(kb, "over", "spatula.blade", "pancake").position_range("height")
    assert spatula.lo == pytest.approx(blade.lo)
    top_of_pancake = kb.object("pancake").height / 2
    bottom_of_blade = blade.lo - kb.object("spatula.blade").height / 2
    assert bottom_of_blade - top_of_pancake == pytest.approx(0.15)


def test_below_means_top_of_tool_under_bottom_of_object(kb):
    rng = constraint(kb, "under", "spatula.blade", "oven").position_range("height")
    top_of_blade = rng.hi + kb.object("spatula.blade").height / 2
    bottom_of_oven = -kb.object("oven").height / 2
    assert top_of_blade == pytest.approx(bottom_of_oven)
    assert rng.lo == -INF


def test_below_an_object_on_a_support_stops_at_the_support(kb):
    """The pancake rests on the oven: the blade's bottom no lower than the oven's top (the
    pancake's bottom), its centre no higher than the pancake's centre plane."""
    rng = constraint(kb, "under", "spatula", "pancake").position_range("height")
    bottom_of_blade = rng.lo - kb.object("spatula.blade").height / 2
    assert bottom_of_blade == pytest.approx(-kb.object("pancake").height / 2)
    assert rng.hi == pytest.approx(0.0)


def test_equal_relates_centres_and_distance_has_no_extent(kb):
    c = constraint(kb, "next to", "spatula", "oven")
    assert c.position_range("height").lo == c.position_range("height").hi == 0.0
    # edge to edge: the blade's near edge 0.03 ± 0.01 m outside the oven's rim
    edge = kb.object("oven").radius + kb.object("spatula.blade").length / 2
    distance = c.position_range("distance")
    assert (distance.lo, distance.hi) == (pytest.approx(edge + 0.02), pytest.approx(edge + 0.04))


def test_radius_expression_uses_the_second_object(kb):
    for obj in ("oven", "pancake", "plate"):
        c = constraint(kb, "over", "spatula", obj)
        assert c.position_range("distance").hi == pytest.approx(kb.object(obj).radius)


def test_cartesian_reference_uses_z_with_heights(kb):
    c = constraint(kb, "lift", "pancake", "board")
    assert c.linkage is Linkage.CARTESIAN
    expected = 0.2 + (kb.object("pancake").height + kb.object("board").height) / 2
    assert c.position_range("z").lo == pytest.approx(expected)


def test_force_rule_fills_forces_and_position_rule_bounds_position(kb):
    c = constraint(kb, "press down onto", "spatula.blade", "pancake")
    assert c.has_force
    force = c.force_range("height")
    assert (force.lo, force.hi) == (pytest.approx(-6.0), pytest.approx(-4.0))
    assert c.position_range("height").lo == pytest.approx(-0.01 + (0.003 + 0.01) / 2)
    assert c.is_weighted("height")
    kinds = sorted(r.kind.value for r in c.sources[0].rules)
    assert kinds == ["force", "position"]


# -- errors that become Ignored ----------------------------------------------------------------
def test_axis_not_on_the_reference_linkage(kb):
    with pytest.raises(TranslationError) as info:
        constraint(kb, "from left", "spatula", "board")
    message = info.value.message
    assert "'angle'" in message and "cartesian linkage of 'board'" in message
    assert "x, y, z, roll, pitch, yaw" in message
    result = translate_instruction(item("move from left", "spatula", "board"), kb)
    assert isinstance(result, Ignored) and result.reason == message


def test_missing_size_named_in_an_expression(kb):
    """world has no radius, so 'over world' cannot evaluate radius(obj2)."""
    result = translate_instruction(item("keep over", "spatula", "world"), kb)
    assert isinstance(result, Ignored)
    assert "radius(obj2)" in result.reason and "'world' has no radius" in result.reason


def test_missing_size_of_the_tool_in_an_expression(kb):
    over = kb.actions["over"]
    rules = tuple(
        dataclasses.replace(
            r,
            offset_expression="radius(obj1) + 0.01",
            offset_value=None,
            functions=(("radius", "obj1"),),
        )
        if r.axis == "distance"
        else r
        for r in over.rules
    )
    changed = dataclasses.replace(
        kb, actions={**kb.actions, "over": dataclasses.replace(over, rules=rules)}
    )
    cup = constraint(changed, "over", "cup", "oven")
    assert cup.position_range("distance").hi == pytest.approx(0.04 + 0.01)
    with pytest.raises(TranslationError, match=r"first object \(tool\) 'spatula' has no radius"):
        constraint(changed, "over", "spatula", "oven")


def test_unknown_action_or_frame_raises_for_hand_made_constraints(kb):
    with pytest.raises(UnknownNameError):
        constraint(kb, "dance", "spatula", "oven")
    with pytest.raises(UnknownNameError):
        constraint(kb, "over", "spatula", "moon")


# -- steps: compatibility (Eq. 6) and merge ----------------------------------------------------
def test_under_and_over_the_same_object_conflict_on_height(kb):
    p = plan(
        (
            "s",
            [
                item("move under", "spatula", "oven", name="cu"),
                item("keep over", "spatula", "oven", name="co"),
            ],
        )
    )
    step = translate_plan(p, kb).step("s")
    assert not step.compatible
    (conflict,) = step.conflicts
    assert conflict.axis == "height" and conflict.what == "position"
    text = str(conflict)
    assert "cu" in text and "co" in text
    assert len(step.chains) == 2  # left unmerged


def test_compatible_constraints_on_one_chain_merge(kb):
    p = plan(
        (
            "s",
            [
                item("point towards", "spatula", "oven", name="cp"),
                item("keep over", "spatula", "oven", name="co"),
            ],
        )
    )
    step = translate_plan(p, kb).step("s")
    assert step.compatible
    (chain,) = step.chains
    assert {a for a in chain.axes if chain.is_weighted(a)} == {"pitch", "height", "distance"}
    assert chain.position_range("pitch").hi == pytest.approx(0.2)
    assert [s.label for s in chain.sources] == ["cp", "co"]


def test_different_chains_are_kept_apart(kb):
    p = plan(("s", [item("keep horizontal", "spatula"), item("point towards", "spatula", "oven")]))
    step = translate_plan(p, kb).step("s")
    assert step.compatible
    assert sorted(c.chain for c in step.chains) == [("spatula", "oven"), ("spatula", "world")]


def test_priorities_are_separate_levels(kb):
    p = plan(
        (
            "s",
            [
                item("move under", "spatula", "oven", priority=0),
                item("keep over", "spatula", "oven", priority=1),
            ],
        )
    )
    step = translate_plan(p, kb).step("s")
    assert step.compatible
    assert [c.priority for c in step.chains] == [0, 1]


def test_plan_context_supplies_the_tool_and_ignored_get_their_step(kb):
    p = plan(
        ("one", [item("keep horizontal"), item("dance")]),
        ("two", [item("move under", None, None)]),
        tool="spatula",
    )
    result = translate_plan(p, kb)
    assert [s.name for s in result.steps] == ["one", "two"]
    assert result.step("one").chains[0].chain == ("spatula", "world")
    assert [(i.step, i.reason.split(";")[0]) for i in result.ignored] == [
        ("one", "unknown action 'dance'"),
        ("two", "'under' relates two objects, but the triple names only the tool 'spatula'"),
    ]
    override = translate_plan(p, kb, Context("knife"))
    assert override.step("one").chains[0].tool == "knife"


def test_translation_is_json_ready(kb):
    p = plan(
        (
            "s",
            [
                NamedInstruction(Triple("keep over", "spatula", "oven"), span=Span(2, 3, 2, 9)),
                item("lift", "spatula"),
            ],
        )
    )
    wire = TranslationOut.wire_of(translate_plan(p, kb))
    text = json.dumps(wire)
    chain = wire["steps"][0]["chains"][0]
    assert chain["linkage"] == "cylindrical" and chain["positions"][0] == [None, None]
    assert "Infinity" not in text


def test_height_rules_apply_to_z_on_a_cartesian_reference(kb):
    """press down onto a board: the height rules land on the board's z (height ↔ z)."""
    c = constraint(kb, "press down onto", "knife", "board")
    assert c.linkage is Linkage.CARTESIAN
    assert {a for a in c.axes if c.is_weighted(a)} == {"z"}
    expected = -0.01 + (kb.object("knife").height + kb.object("board").height) / 2
    assert c.position_range("z").lo == pytest.approx(expected)
    assert (c.force_range("z").lo, c.force_range("z").hi) == (-6.0, -4.0)
    assert [r.axis for r in c.sources[0].rules] == ["z", "z"]


def test_a_hard_instruction_marks_its_position_axes_hard_and_merging_keeps_them(kb):
    hard = NamedInstruction(Triple("keep over", "spatula", "oven"), hard=True)
    p = plan(("s", [hard, item("keep over", "spatula", "oven", name="again")]))
    (chain,) = translate_plan(p, kb).step("s").chains
    keep_over = translate_plan(plan(("k", [hard])), kb).step("k").chains[0]
    assert keep_over.hard.any() and np.array_equal(keep_over.hard, keep_over.weights)
    # merged with a soft instruction on the same chain: the hard axes stay hard, no others
    assert np.array_equal(chain.hard, keep_over.hard)
    assert ChainOut.wire_of(chain)["hard"] == [int(h) for h in keep_over.hard]
    soft = translate_plan(plan(("k", [item("keep over", "spatula", "oven")])), kb).step("k")
    assert not soft.chains[0].hard.any() and "hard" not in ChainOut.wire_of(soft.chains[0])
