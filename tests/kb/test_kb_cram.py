"""CRAM-style designators from text to constraints: gerund verbs mapped in the ontology,
keywords, motions, (tool ...), and a reason for every form that describes no constraint."""

from __future__ import annotations

from pathlib import Path

import pytest
from symbolink.core import Mode
from symbolink.grammar import parse_text
from symbolink.kb import translate_plan

FIXTURE = Path(__file__).parents[1] / "fixtures" / "designators" / "cram_styles.lisp"


def _translate(kb, text: str):
    return translate_plan(parse_text(text), kb)


def _sources(translation) -> list[tuple[str, str, str, Mode]]:
    return [
        (s.constraint.action, s.constraint.tool, s.constraint.object, s.constraint.mode)
        for step in translation.steps
        for chain in step.constraints
        for s in chain.sources
    ]


def test_the_cram_style_fixture(kb):
    result = _translate(kb, FIXTURE.read_text())
    assert sorted(_sources(result)) == sorted(
        [
            ("flip", "spatula", "world", Mode.MOVE),
            ("under", "spatula.blade", "pancake", Mode.MOVE),
            ("lift", "spatula", "world", Mode.MOVE),
            ("place on", "pancake", "plate", Mode.MOVE),
            ("flip", "spatula", "world", Mode.MOVE),
        ]
    )
    reasons = {item.span.line: item.reason for item in result.ignored}
    assert sorted(reasons) == [13, 14, 15, 16, 18]
    assert reasons[13].startswith("unknown motion 'moving tcp'")
    assert reasons[14].startswith("a location designator is not an instruction")
    assert reasons[15].startswith("an object designator is not an instruction")
    assert reasons[16].startswith("unknown action 'going'; ")
    assert "known: " in reasons[16]
    assert reasons[18].startswith("unknown motion 'looking'")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("(desig:an action (type flipping) (object spatula))", ("flip", "spatula", "world")),
        ("(an action (type lifting) (object spatula))", ("lift", "spatula", "world")),
        ("(an action (type raising) (object knife))", ("lift", "knife", "world")),
        (
            "(an action (type pushing) (object spatula)"
            " (destination (a location (under pancake))))",
            ("under", "spatula", "pancake"),
        ),
        (
            "(an action (:type :push) (:object spatula)"
            " (:destination (a location (:under pancake))))",
            ("under", "spatula", "pancake"),
        ),
        (
            "(an action (type placing) (object pancake) (target (a location (on plate))))",
            ("place on", "pancake", "plate"),
        ),
        (
            "(an action (type putting) (object cup) (target (a location (on plate))))",
            ("place on", "cup", "plate"),
        ),
        (
            "(a motion (type pressing-down-onto) (object spatula) (target pan))",
            ("press down onto", "spatula", "pan"),
        ),
        (
            "(an action (type point-at) (tool spatula) (object oven))",
            ("point towards", "spatula", "oven"),
        ),
        ("(exe:perform (a motion (type turning) (object spatula)))", ("turn", "spatula", "world")),
    ],
)
def test_cram_verbs_become_the_actions_the_ontology_maps_them_to(kb, text, expected):
    result = _translate(kb, text)
    assert result.ignored == (), result.ignored
    (source,) = _sources(result)
    assert source[:3] == expected


def test_with_a_tool_the_object_acted_on_is_not_the_tool(kb):
    result = _translate(kb, "(an action (type flipping) (tool spatula) (object ?pancake))")
    assert _sources(result) == [("flip", "spatula", "world", Mode.MOVE)]


def test_placing_on_sizes_the_height_by_both_objects(kb):
    text = "(an action (type placing) (object pancake) (target (a location (on plate))))"
    (chain,) = _translate(kb, text).steps[0].constraints
    height = chain.positions[chain.linkage.axes.index("height")]
    pancake, plate = kb.object("pancake").height, kb.object("plate").height
    middle = (pancake + plate) / 2
    assert height.tolist() == pytest.approx([middle - 0.01, middle + 0.01])


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("(desig:an action (type going) (target ?goal))", "unknown action 'going'; "),
        ("(a motion (type moving-tcp) (left-pose ?p))", "unknown motion 'moving tcp'"),
        ("(an action (type pushing) (left-poses ?p))", "unknown action 'pushing'; did you mean"),
        (
            "(an action (type placing) (target (a location (pose ?p))))",
            "unknown action 'placing pose'",
        ),
        ("(an action (type lifting) (left-poses ?p))", "'lift' names no tool"),
        ("(an action (type flipping) (object ?obj))", "the variable ?obj is not bound"),
        ("(a motion (type ?kind))", "(type ?kind) is a variable"),
        ("(desig:a location (pose ?p))", "a location designator is not an instruction"),
        ("(the object (type cup))", "an object designator is not an instruction"),
    ],
)
def test_every_form_without_a_constraint_says_why(kb, text, reason):
    result = _translate(kb, text)
    assert _sources(result) == []
    (item,) = result.ignored
    assert reason in item.reason
