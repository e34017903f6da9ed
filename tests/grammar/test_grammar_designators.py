"""CRAM designators and triples: the paper's designator verbatim, variants, atoms, spans."""

from __future__ import annotations

from pathlib import Path

import pytest
from symbolink.core.designator import (
    Binding,
    Designator,
    Form,
    Number,
    Perform,
    Property,
    Span,
    String,
    Symbol,
    Triple,
    Variable,
)
from symbolink.grammar import parse_file, parse_text

FIXTURES = Path(__file__).parents[1] / "fixtures" / "designators"


def _only(text_or_path: str | Path):
    """The single instruction of a bare text or file."""
    plan = parse_file(text_or_path) if isinstance(text_or_path, Path) else parse_text(text_or_path)
    assert plan.name == "main"
    assert [s.name for s in plan.steps] == ["main"]
    (item,) = plan.steps[0].instructions
    return item.instruction


def S(name: str) -> Symbol:
    return Symbol(name)


def P(key: str, *values) -> Property:
    return Property(key, tuple(values))


#: The SPEC §2 designator written out by hand with the core constructors.
PAPER = Perform(
    Designator(
        "an",
        "action",
        (
            P("type", S("push")),
            P(
                "object",
                Designator(
                    "an", "object-part", (P("part-of", S("spatula")), P("type", S("blade")))
                ),
            ),
            P(
                "destination",
                Binding(Variable("loc"), Designator("a", "location", (P("under", S("pancake")),))),
            ),
            P(
                "desired-effect",
                Form(
                    "and",
                    (
                        Form("pose", (S("spatula"), Variable("loc"))),
                        Form(
                            "succeeds",
                            (
                                Designator(
                                    "an",
                                    "action",
                                    (
                                        P("type", S("lift")),
                                        P("object", S("pancake")),
                                        P("starting-pose", Variable("loc")),
                                    ),
                                ),
                            ),
                        ),
                    ),
                ),
            ),
            P(
                "undesired-effects",
                Form(
                    "and",
                    (Form("damaged", (S("pancake"),)), Form("on", (S("pancake"), S("counter")))),
                ),
            ),
        ),
    )
)


def test_paper_designator_parses_verbatim_to_the_expected_tree() -> None:
    assert _only(FIXTURES / "paper.lisp") == PAPER


def test_paper_designator_specific_nodes() -> None:
    perform = _only(FIXTURES / "paper.lisp")
    assert isinstance(perform, Perform)
    action = perform.action
    assert (action.quantifier, action.kind) == ("an", "action")
    assert action.get("type").value == Symbol("push")
    part = action.get("object").value
    assert isinstance(part, Designator)
    assert part.kind == "object-part"
    assert part.get("part-of").value.name == "spatula"
    assert part.get("type").value.name == "blade"
    binding = action.get("destination").value
    assert isinstance(binding, Binding)
    assert binding.variable.name == "loc"
    location = binding.value
    assert (location.quantifier, location.kind) == ("a", "location")
    assert location.get("under") == Property("under", (Symbol("pancake"),))
    effect = action.get("desired-effect").value
    assert isinstance(effect, Form)
    assert effect.head == "and"
    assert effect.args[0] == Form("pose", (Symbol("spatula"), Variable("loc")))


def test_paper_designator_spans() -> None:
    action = _only(FIXTURES / "paper.lisp").action
    # line 2 is "  (type push)": '(' in column 3, ')' in column 13
    assert action.get("type").span == Span(2, 3, 2, 13)
    assert action.get("type").value.span == Span(2, 9, 2, 12)
    # line 4 is "  (destination ?loc = (a location (under pancake)))"
    binding = action.get("destination").value
    assert binding.variable.span == Span(4, 16, 4, 19)
    assert binding.value.span == Span(4, 23, 4, 50)
    assert action.span.line == 1 and action.span.column == 10
    assert action.span.end_line == 7


@pytest.mark.parametrize("name", ["paper_one_line.lisp", "paper_commented.lisp", "paper_crlf.lisp"])
def test_whitespace_and_comment_variants_are_equal(name: str) -> None:
    assert _only(FIXTURES / name) == PAPER


def test_crlf_variant_really_has_crlf() -> None:
    assert b"\r\n" in (FIXTURES / "paper_crlf.lisp").read_bytes()


def test_bindings() -> None:
    action = _only(FIXTURES / "bindings.lisp").action
    tool = action.get("object").value
    assert tool == Binding(Variable("tool"), Designator("an", "object", (P("type", S("spatula")),)))
    assert action.get("desired-effect").value == Form("pose", (Variable("tool"), Variable("loc")))


def test_atoms() -> None:
    action = _only(FIXTURES / "atoms.lisp")
    values = {p.key: p.value for p in action.properties}
    assert values["count"] == Number(3)
    assert isinstance(values["count"].value, int)
    assert values["speed"] == Number(0.25)
    assert values["offset"] == Number(-0.015)
    assert values["scale"] == Number(2000.0)
    assert values["fraction"] == Number(0.5)
    assert values["label"] == String('a "quoted" word\tand a tab')
    assert values["note"] == String('single quoted, with "double" inside')
    assert values["frame"] == Symbol("spatula.blade")
    assert values["keep-horizontal"] == Symbol("true")


def test_nested_designators() -> None:
    action = _only(FIXTURES / "nested.lisp").action
    cup = action.get("object").value
    assert (cup.quantifier, cup.kind) == ("the", "object")
    table = action.get("destination").value.get("on").value
    assert table.get("type").value == Symbol("table")
    kitchen = table.get("at").value
    assert kitchen == Designator("a", "location", (P("in", S("kitchen")),))


def test_triples() -> None:
    plan = parse_file(FIXTURES / "triples.lisp")
    triples = [i.instruction for i in plan.steps[0].instructions]
    assert triples == [
        Triple("move under", "spatula", "pancake"),
        Triple("keep horizontal", "spatula"),
        Triple("lift"),
        Triple("flip", "spatula"),
        Triple("point towards", "spatula", "oven"),
        Triple("move next to", None, "pancake"),
    ]
    assert triples[2].tool is None and triples[2].object is None


def test_properties_only_directly_inside_designators() -> None:
    action = _only("(an action (type lift) (extra (foo bar)))")
    assert action.get("extra").value == Form("foo", (Symbol("bar"),))
    assert isinstance(action.get("type"), Property)


def test_hyphenated_and_case_kept() -> None:
    action = _only("(an action (type Keep-Horizontal) (object spatula))")
    assert action.get("type").value.name == "Keep-Horizontal"


def test_instruction_text_is_the_exact_source_slice() -> None:
    text = "  ('lift', 'spatula')  ; c\n(an action\n  (type flip))\n"
    first, second = parse_text(text).steps[0].instructions
    assert first.text == "('lift', 'spatula')"
    assert second.text == "(an action\n  (type flip))"
    assert first.name is None and first.priority == 0


def test_parse_is_repeatable() -> None:
    text = (FIXTURES / "paper.lisp").read_text()
    assert parse_text(text) == parse_text(text)
