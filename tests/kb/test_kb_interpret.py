"""interpret(): triples and designators (AST built directly) → symbolic constraints or Ignored."""

from __future__ import annotations

import pytest
from interpret_helpers import SPATULA, an, blade, constraint, prop, triple
from symbolink.core import Mode
from symbolink.core.designator import (
    Binding,
    Form,
    NamedInstruction,
    Perform,
    Span,
    Symbol,
    Variable,
)
from symbolink.kb import Context, interpret


# -- triples and synonyms ----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("phrase", "action", "mode"),
    [
        ("keep above", "over", Mode.KEEP),
        ("hold over", "over", Mode.KEEP),
        ("move above", "over", Mode.MOVE),
        ("slide under", "under", Mode.MOVE),
        ("push under", "under", Mode.MOVE),
        ("keep under", "under", Mode.KEEP),
        ("move beside", "next to", Mode.MOVE),
        ("point at", "point towards", Mode.KEEP),
        ("turn towards", "point towards", Mode.MOVE),
        ("approach from left", "from left", Mode.MOVE),
        ("push down onto", "press down onto", Mode.MOVE),
        ("Keep-Above", "over", Mode.KEEP),
        ("slide_under", "under", Mode.MOVE),
        ("  KEEP   over ", "over", Mode.KEEP),
    ],
)
def test_phrase_synonyms_give_action_and_mode(kb, phrase, action, mode):
    c = constraint(interpret(triple(phrase, "spatula", "pancake"), kb))
    assert (c.action, c.tool, c.object, c.mode) == (action, "spatula", "pancake", mode)


@pytest.mark.parametrize(
    ("phrase", "action", "mode"),
    [
        ("keep horizontal", "horizontal", Mode.KEEP),
        ("keep-horizontal", "horizontal", Mode.KEEP),
        ("keep level", "horizontal", Mode.KEEP),
        ("level", "horizontal", Mode.MOVE),
        ("lift", "lift", Mode.MOVE),
        ("raise", "lift", Mode.MOVE),
        ("turn over", "flip", Mode.MOVE),
        ("rotate", "turn", Mode.MOVE),
    ],
)
def test_one_object_actions_are_completed_with_world(kb, phrase, action, mode):
    c = constraint(interpret(triple(phrase, "spatula"), kb))
    assert (c.action, c.tool, c.object, c.mode) == (action, "spatula", "world", mode)


def test_missing_tool_is_the_tool_in_hand(kb):
    c = constraint(interpret(triple("keep horizontal"), kb, SPATULA))
    assert (c.tool, c.object) == ("spatula", "world")
    c = constraint(interpret(triple("keep horizontal"), kb, Context("spatula.blade")))
    assert c.tool == "spatula.blade"


def test_named_tool_wins_over_the_tool_in_hand(kb):
    c = constraint(interpret(triple("lift", "knife"), kb, SPATULA))
    assert c.tool == "knife"


def test_name_priority_text_and_span_are_carried(kb):
    span = Span(3, 5, 3, 40)
    item = triple("keep over", "spatula", "oven", name="co", priority=2, text="T", span=span)
    c = constraint(interpret(item, kb))
    assert (c.name, c.priority, c.text, c.span) == ("co", 2, "T", span)


def test_object_names_are_matched_loosely(kb):
    c = constraint(interpret(triple("move over", "Spatula_Blade".replace("_", "."), "OVEN"), kb))
    assert (c.tool, c.object) == ("spatula.blade", "oven")


# -- designators -------------------------------------------------------------------------------
def spec_designator():
    """SPEC §2's example, built as the parser would."""
    location = an("location", prop("under", "pancake"), quantifier="a")
    lift = an(
        "action",
        prop("type", "lift"),
        prop("object", "pancake"),
        prop("starting-pose", Variable("loc")),
    )
    return Perform(
        an(
            "action",
            prop("type", "push"),
            prop("object", blade()),
            prop("destination", Binding(Variable("loc"), location)),
            prop(
                "desired-effect",
                Form(
                    "and",
                    (Form("pose", (Symbol("spatula"), Variable("loc"))), Form("succeeds", (lift,))),
                ),
            ),
            prop("undesired-effects", Form("and", (Form("damaged", (Symbol("pancake"),)),))),
        )
    )


def test_spec_designator_becomes_push_under(kb):
    c = constraint(interpret(NamedInstruction(spec_designator()), kb))
    assert (c.action, c.tool, c.object, c.mode) == ("under", "spatula.blade", "pancake", Mode.MOVE)


def test_bare_action_designator_and_hyphenated_type(kb):
    item = NamedInstruction(an("action", prop("type", "keep-horizontal")))
    c = constraint(interpret(item, kb, SPATULA))
    assert (c.action, c.tool, c.object, c.mode) == ("horizontal", "spatula", "world", Mode.KEEP)


def test_location_through_a_variable_bound_elsewhere(kb):
    location = an("location", prop("over", "oven"), quantifier="a")
    design = an(
        "action",
        prop("type", "keep"),
        prop("object", "spatula"),
        prop("target", Variable("place")),
        prop("desired-effect", Form("at", (Binding(Variable("place"), location),))),
    )
    c = constraint(interpret(NamedInstruction(design), kb))
    assert (c.action, c.object, c.mode) == ("over", "oven", Mode.KEEP)


def test_relation_key_with_hyphen_and_object_designators(kb):
    place = an("location", prop("next-to", an("object", prop("type", "pancake"))), quantifier="a")
    design = an(
        "action",
        prop("type", "move"),
        prop("object", an("object", prop("type", "spatula"))),
        prop("location", place),
    )
    c = constraint(interpret(NamedInstruction(Perform(design)), kb))
    assert (c.action, c.tool, c.object) == ("next to", "spatula", "pancake")


def test_object_designator_by_class_and_by_name(kb):
    design = an(
        "action",
        prop("type", "point"),
        prop("object", an("object", prop("name", "knife"))),
        prop(
            "target",
            an(
                "location",
                prop("towards", an("object", prop("type", "PancakeMaker"))),
                quantifier="a",
            ),
        ),
    )
    c = constraint(interpret(NamedInstruction(design), kb))
    assert (c.action, c.tool, c.object, c.mode) == ("point towards", "knife", "oven", Mode.KEEP)


def test_target_holding_an_object_is_the_second_object(kb):
    design = an(
        "action", prop("type", "point-at"), prop("object", "spatula"), prop("target", "oven")
    )
    c = constraint(interpret(NamedInstruction(design), kb))
    assert (c.action, c.object) == ("point towards", "oven")


def test_the_first_relation_that_makes_a_known_phrase_wins(kb):
    place = an("location", prop("on", "oven"), prop("under", "pancake"), quantifier="a")
    design = an(
        "action", prop("type", "slide"), prop("object", "spatula"), prop("destination", place)
    )
    c = constraint(interpret(NamedInstruction(design), kb))
    assert (c.action, c.object) == ("under", "pancake")
