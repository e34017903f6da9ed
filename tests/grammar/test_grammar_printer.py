"""The printer: text that parses back to an equal AST, for every fixture and random trees."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from symbolink.core.designator import (
    Binding,
    Designator,
    Form,
    NamedInstruction,
    Number,
    Perform,
    Plan,
    Property,
    Step,
    String,
    Symbol,
    Triple,
    Variable,
)
from symbolink.grammar import (
    GrammarError,
    bare_name,
    format_instruction,
    format_plan,
    parse_file,
    parse_text,
)

ROOT = Path(__file__).parents[2]
FIXTURES = ROOT / "tests" / "fixtures" / "designators"
VALID = sorted(FIXTURES.glob("*.lisp")) + sorted(FIXTURES.glob("*.plan"))
VALID += [ROOT / "examples" / "pancake.plan", ROOT / "examples" / "pancake_designators.plan"]


def test_fixtures_exist() -> None:
    assert len(VALID) >= 10


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.name)
def test_round_trip_of_every_fixture(path: Path) -> None:
    plan = parse_file(path)
    text = format_plan(plan)
    again = parse_text(text)
    assert again == plan
    assert format_plan(again) == text  # printing is stable


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.name)
def test_each_instruction_prints_alone(path: Path) -> None:
    for step in parse_file(path).steps:
        for item in step.instructions:
            text = format_instruction(item.instruction)
            (back,) = parse_text(text).steps[0].instructions
            assert back.instruction == item.instruction


def test_printed_triples_look_like_the_paper() -> None:
    assert format_instruction(Triple("move under", "spatula", "pancake")) == (
        "('move under', 'spatula', 'pancake')"
    )
    assert format_instruction(Triple("lift")) == "('lift',)"
    assert format_instruction(Triple("it's", None, "x")) == "('it\\'s', '', 'x')"


def test_bare_plan_prints_bare() -> None:
    plan = parse_text("('lift', 'spatula')\n(an action (type flip))")
    assert format_plan(plan) == "('lift', 'spatula')\n(an action (type flip))\n"


@pytest.mark.parametrize(
    "node",
    [
        Symbol("has space"),
        Symbol("1abc"),
        Number(float("inf")),
        Triple(""),
        Form("an", (Symbol("action"),)),
        Designator("some", "action", ()),
    ],
)
def test_unprintable_nodes_are_refused(node) -> None:
    with pytest.raises(GrammarError):
        format_instruction(node)


def test_one_name_for_two_instructions_is_refused() -> None:
    plan = Plan(
        "p",
        (
            Step("a", (NamedInstruction(Triple("lift"), "c"),)),
            Step("b", (NamedInstruction(Triple("flip"), "c"),)),
        ),
    )
    with pytest.raises(GrammarError, match="two different"):
        format_plan(plan)


# Random trees ------------------------------------------------------------------------------

_first = st.sampled_from("abcxyzAZ_:*<>!/äß")
_rest = st.text(alphabet="abcxyz019_:*<>!/+.-ä", max_size=8)
#: Any symbol except those that read as designator or perform heads (case and package do not
#: count: ``desig:an`` and ``AN`` open designators too).
names = st.builds(lambda a, b: a + b, _first, _rest).filter(
    lambda n: bare_name(n) not in ("a", "an", "the", "perform")
)
#: Designator kinds as the reader stores them: lower case, no package.
kinds = names.map(bare_name).filter(lambda k: k != "" and (k[0].isalpha() or k[0] in "_*<>!/"))
atoms = st.one_of(
    st.builds(Symbol, names),
    st.builds(Number, st.integers(-(10**12), 10**12)),
    st.builds(Number, st.floats(allow_nan=False, allow_infinity=False)),
    st.builds(String, st.text(max_size=12)),
    st.builds(Variable, st.builds(lambda a, b: a + b, st.sampled_from("ab1_"), st.text("ab1_-."))),
)
text_parts = st.text(min_size=1, max_size=10).filter(lambda s: s.strip() != "")
triples = st.builds(
    Triple,
    text_parts,
    st.one_of(st.none(), text_parts),
    st.one_of(st.none(), text_parts),
)
quantifiers = st.sampled_from(["a", "an", "the"])


def _designators(values):
    properties = st.lists(
        st.builds(lambda k, vs: Property(k, tuple(vs)), names, st.lists(values, max_size=3)),
        max_size=4,
    )
    return st.builds(lambda q, k, ps: Designator(q, k, tuple(ps)), quantifiers, kinds, properties)


def _extend(values):
    forms = st.builds(lambda h, a: Form(h, tuple(a)), names, st.lists(values, max_size=3))
    bound = st.one_of(atoms, forms, _designators(values), triples)
    bindings = st.builds(lambda v, x: Binding(Variable(v), x), st.text("abc", min_size=1), bound)
    return st.one_of(forms, _designators(values), bindings)


values = st.recursive(st.one_of(atoms, triples), _extend, max_leaves=12)
actions = st.builds(
    lambda q, ps: Designator(q, "action", ps.properties),
    quantifiers,
    _designators(values),
)
instructions = st.one_of(actions, st.builds(Perform, actions), triples)


@settings(max_examples=150, deadline=None)
@given(instructions)
def test_random_instructions_round_trip(instruction) -> None:
    text = format_instruction(instruction)
    (item,) = parse_text(text).steps[0].instructions
    assert item.instruction == instruction


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            names, st.lists(st.tuples(st.integers(0, 3), instructions), min_size=1, max_size=3)
        ),
        min_size=1,
        max_size=3,
        unique_by=lambda s: s[0],
    ),
    st.lists(st.tuples(names, names), max_size=2, unique_by=lambda kv: kv[0]),
)
def test_random_plans_round_trip(steps, context) -> None:
    counter = iter(range(10**6))
    plan = Plan(
        "random-plan",
        tuple(
            Step(
                name,
                tuple(
                    NamedInstruction(i, f"c{next(counter)}" if level % 2 else None, level)
                    for level, i in members
                ),
            )
            for name, members in steps
        ),
        tuple(context),
    )
    assert parse_text(format_plan(plan)) == plan
