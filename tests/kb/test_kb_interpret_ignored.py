"""interpret(): what is ignored, and the reason it says (close matches, parts, spans)."""

from __future__ import annotations

import pytest
from interpret_helpers import SPATULA, an, constraint, ignored, prop, triple
from symbolink.core import UnknownNameError
from symbolink.core.designator import NamedInstruction, Perform, Span, Variable
from symbolink.kb import interpret


# -- ignored, with a reason ----------------------------------------------------------------------
def test_unknown_phrase_is_ignored_with_close_matches(kb):
    result = ignored(interpret(triple("flpi", "spatula"), kb, SPATULA))
    assert "unknown action 'flpi'" in result.reason
    assert "did you mean 'flip'" in result.reason
    with pytest.raises(UnknownNameError) as info:
        kb.lookup_phrase("flpi")
    assert info.value.suggestions[0] == "flip"


def test_unknown_designator_phrase_is_ignored(kb):
    place = an("location", prop("on", "oven"), quantifier="a")
    design = an(
        "action", prop("type", "push"), prop("object", "spatula"), prop("destination", place)
    )
    result = ignored(interpret(NamedInstruction(design), kb))
    assert "unknown action 'push on'" in result.reason


def test_unknown_object_is_ignored(kb):
    result = ignored(interpret(triple("move under", "spatula", "waffle"), kb))
    assert "unknown object 'waffle'" in result.reason and "'pancake'" in result.reason
    result = ignored(interpret(triple("lift", "sptula"), kb))
    assert "did you mean 'spatula'" in result.reason


def test_two_object_action_without_second_object_is_ignored(kb):
    result = ignored(interpret(triple("move under", "spatula"), kb))
    assert "'under' relates two objects" in result.reason
    assert "name the second object" in result.reason


def test_no_tool_and_no_tool_in_hand_is_ignored(kb):
    result = ignored(interpret(triple("keep horizontal"), kb))
    assert "no tool in hand" in result.reason and "(context (tool" in result.reason


def test_non_action_designator_is_ignored(kb):
    result = ignored(interpret(NamedInstruction(an("object", prop("type", "spatula"))), kb))
    assert result.reason.startswith("an object designator is not an instruction")
    result = ignored(interpret(NamedInstruction(Perform(an("location", prop("on", "oven")))), kb))
    assert result.reason.startswith("a location designator is not an instruction")


def test_missing_part_is_ignored_listing_the_parts(kb):
    tip = an("object-part", prop("part-of", "spatula"), prop("type", "tip"))
    design = an("action", prop("type", "flip"), prop("object", tip))
    result = ignored(interpret(NamedInstruction(design), kb))
    assert "'spatula' has no part of type 'tip'" in result.reason
    assert "'blade' (spatula.blade)" in result.reason
    assert "'handle' (spatula.grip)" in result.reason


def test_ambiguous_object_type_is_ignored(kb):
    design = an("action", prop("type", "lift"), prop("object", an("object", prop("type", "cup"))))
    assert constraint(interpret(NamedInstruction(design), kb)).tool == "cup"
    vague = an("object", prop("type", "physical-object"))
    result = ignored(
        interpret(NamedInstruction(an("action", prop("type", "lift"), prop("object", vague))), kb)
    )
    assert "ambiguous" in result.reason and "'spatula'" in result.reason


def test_designator_without_type_or_with_unbound_variable_is_ignored(kb):
    result = ignored(interpret(NamedInstruction(an("action", prop("object", "spatula"))), kb))
    assert "no (type ...)" in result.reason
    design = an(
        "action",
        prop("type", "push"),
        prop("object", "spatula"),
        prop("destination", Variable("nowhere")),
    )
    result = ignored(interpret(NamedInstruction(design), kb))
    assert "?nowhere is not bound" in result.reason


def test_tool_related_to_itself_is_ignored(kb):
    result = ignored(interpret(triple("move over", "oven", "oven"), kb))
    assert "to itself" in result.reason


def test_ignored_keeps_text_and_span(kb):
    span = Span(7, 1, 7, 30)
    result = ignored(interpret(triple("dance", "spatula", text="(dance)", span=span), kb))
    assert (result.text, result.span) == ("(dance)", span)
    unnamed = ignored(interpret(triple("dance", "spatula"), kb))
    assert "dance" in unnamed.text  # printed back from the AST
