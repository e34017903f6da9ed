"""Plans: steps in order, names resolved, inline members, priorities, context."""

from __future__ import annotations

from pathlib import Path

import pytest
from symbolink.core.designator import Designator, Perform, Triple
from symbolink.grammar import GrammarError, parse_file, parse_text

ROOT = Path(__file__).parents[2]
FIXTURES = ROOT / "tests" / "fixtures" / "designators"

#: SPEC §8, typed in from the paper's table.
SPEC_TRIPLES = {
    "cp": Triple("point towards", "spatula", "oven"),
    "ch": Triple("keep horizontal", "spatula"),
    "cn": Triple("move next to", "spatula", "pancake"),
    "cu": Triple("move under", "spatula", "pancake"),
    "cl": Triple("lift", "spatula"),
    "co": Triple("keep over", "spatula", "oven"),
    "cf": Triple("flip", "spatula"),
}
SPEC_STEPS = [
    ("approach", ["cp", "ch", "cn"]),
    ("under", ["cp", "ch", "cu"]),
    ("lift", ["ch", "co", "cl"]),
    ("flip", ["co", "cf"]),
]


def test_pancake_example_is_spec_section_8() -> None:
    plan = parse_file(ROOT / "examples" / "pancake.plan")
    assert plan.name == "pancake-flipping"
    assert plan.context == (("tool", "spatula"),)
    assert plan.context_value("tool") == "spatula"
    assert [(s.name, [i.name for i in s.instructions]) for s in plan.steps] == SPEC_STEPS
    for step in plan.steps:
        for item in step.instructions:
            assert item.instruction == SPEC_TRIPLES[item.name]
            assert item.priority == 0


def test_designator_example_has_the_same_structure() -> None:
    plan = parse_file(ROOT / "examples" / "pancake_designators.plan")
    assert plan.context == (("tool", "spatula"),)
    assert [(s.name, [i.name for i in s.instructions]) for s in plan.steps] == SPEC_STEPS
    by_name = {i.name: i.instruction for s in plan.steps for i in s.instructions}
    assert isinstance(by_name["cu"], Perform)
    blade = by_name["cu"].action.get("object").value
    assert (blade.kind, blade.get("part-of").value.name) == ("object-part", "spatula")
    assert by_name["cu"].action.get("destination").value.get("under").value.name == "pancake"
    for name in ("cp", "ch", "cn", "cl", "co", "cf"):
        assert isinstance(by_name[name], Designator)
        assert by_name[name].get("object").value.name == "spatula"
    assert by_name["ch"].get("type").value.name == "keep-horizontal"
    assert by_name["co"].get("destination").value.get("over").value.name == "oven"
    assert by_name["cn"].get("destination").value.get("next-to").value.name == "pancake"


def test_plan_with_inline_members_priorities_and_context() -> None:
    plan = parse_file(FIXTURES / "plan_priority.plan")
    assert plan.context == (("tool", "spatula"), ("hand", "left arm"))
    _, lift, flip, again = plan.steps
    assert [s.name for s in plan.steps] == ["approach", "lift", "flip", "again"]
    assert [(i.name, i.priority) for i in lift.instructions] == [("ch", 0), ("co", 0), (None, 0)]
    assert lift.instructions[2].instruction == Triple("lift", "spatula")
    assert lift.instructions[2].text == "('lift', 'spatula')"
    assert [(i.name, i.priority) for i in flip.instructions] == [("co", 1), ("cf", 0)]
    assert [(i.name, i.priority) for i in again.instructions] == [("cx", 2), (None, 2), ("cp", 0)]
    cx = again.instructions[0]
    assert isinstance(cx.instruction, Perform)
    assert cx.text == "(perform (an action (type lift) (object spatula)))"
    assert again.instructions[1].instruction.get("type").value.name == "keep-horizontal"


def test_named_reference_carries_the_definition_text_and_span() -> None:
    text = "(plan p\n  (constraint cl ('lift', 'spatula'))\n  (step s cl))"
    (item,) = parse_text(text).steps[0].instructions
    assert item.name == "cl"
    assert item.text == "('lift', 'spatula')"
    assert (item.span.line, item.span.column) == (2, 18)


def test_constraints_may_be_defined_after_use() -> None:
    plan = parse_text("(plan p (step s cl) (constraint cl ('lift',)))")
    assert plan.steps[0].instructions[0].instruction == Triple("lift")


def test_bare_instructions_become_plan_main() -> None:
    plan = parse_file(FIXTURES / "mixed_instructions.lisp")
    assert plan.name == "main"
    assert plan.context == ()
    (step,) = plan.steps
    assert step.name == "main"
    kinds = [type(i.instruction).__name__ for i in step.instructions]
    assert kinds == ["Triple", "Designator", "Perform"]
    assert all(i.name is None and i.priority == 0 for i in step.instructions)


def test_step_spans_point_at_the_step() -> None:
    plan = parse_file(ROOT / "examples" / "pancake.plan")
    lines = (ROOT / "examples" / "pancake.plan").read_text().splitlines()
    for step in plan.steps:
        assert lines[step.span.line - 1][step.span.column - 1 :].startswith(f"(step {step.name}")


@pytest.mark.parametrize(
    "text",
    [
        "(plan p (step s cl) (constraint cl))",
        "(plan p (step s cl) (constraint cl ('a',) ('b',)))",
        "(plan p (constraint (cl) ('a',)) (step s ('a',)))",
        "(plan p (context tool) (step s ('a',)))",
        "(plan p (context (tool spatula) (tool knife)) (step s ('a',)))",
        "(plan p (context (tool (a b))) (step s ('a',)))",
        "(plan p (constraint c ('a',)) (step s c c))",
        "(plan p (step s (priority 1 (priority 2 ('a',)))))",
        "(plan p (step s (priority 1)))",
        "(plan p (step s (hard)))",
        "(plan p (step s (hard (priority 1 ('a',)))))",
        "(plan p (step s (hard (hard ('a',)))))",
        "(plan p (step s (foo bar)))",
        "(plan p (step s (?x y)))",
        "(plan p (step s 42))",
    ],
)
def test_bad_plans(text: str) -> None:
    with pytest.raises(GrammarError) as caught:
        parse_text(text)
    assert caught.value.line == 1
    assert caught.value.column > 1


def test_plan_without_name() -> None:
    with pytest.raises(GrammarError, match="needs a name"):
        parse_text("(plan)")


def test_unknown_name_lists_the_defined_ones() -> None:
    text = (
        "(plan p\n  (constraint keep-level ('keep horizontal', 'spatula'))\n  (step s keep-levl))"
    )
    with pytest.raises(GrammarError) as caught:
        parse_text(text, source="x.plan")
    error = caught.value
    assert (error.line, error.column) == (3, 11)
    assert "did you mean 'keep-level'" in error.message
    assert error.expected == ("keep-level",)


def test_hard_members_on_any_level_and_the_printer_keeps_them() -> None:
    from symbolink.grammar import format_plan

    text = (
        "(plan p (constraint co ('keep over', 'spatula', 'oven'))"
        " (step s (hard co) ('lift', 'spatula') (priority 1 (hard ('flip', 'spatula')) ('x',))))"
    )
    plan = parse_text(text)
    members = [(i.name, i.priority, i.hard) for i in plan.steps[0].instructions]
    assert members == [("co", 0, True), (None, 0, False), (None, 1, True), (None, 1, False)]
    printed = format_plan(plan)
    assert "(hard co)" in printed and "(priority 1 (hard ('flip', 'spatula')) ('x',))" in printed
    assert parse_text(printed) == plan
