"""CRAM's own designator syntax: package-qualified heads, keywords, case, motions, variables
in key position, lists as values — read, printed back, and still refused when not Lisp."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from symbolink.core.designator import (
    Binding,
    DataList,
    Designator,
    Form,
    Node,
    Number,
    Perform,
    Property,
    String,
    Symbol,
    Variable,
)
from symbolink.grammar import GrammarError, format_instruction, format_plan, parse_text

FIXTURE = Path(__file__).parents[1] / "fixtures" / "designators" / "cram_styles.lisp"


def _instructions(text: str) -> list[Node]:
    return [item.instruction for item in parse_text(text).steps[0].instructions]


def _only(text: str) -> Node:
    (instruction,) = _instructions(text)
    return instruction


def P(key: str, *values: Node) -> Property:
    return Property(key, values)


# -- the fixture, form by form -----------------------------------------------------------------
def test_every_cram_style_form_of_the_fixture_is_read() -> None:
    forms = _instructions(FIXTURE.read_text())
    assert len(forms) == 10
    kinds = [(f.action if isinstance(f, Perform) else f).kind for f in forms]
    assert kinds == ["action"] * 4 + ["motion", "location", "object", "action", "action", "motion"]


def test_package_qualified_perform_and_designator() -> None:
    form = _only("(exe:perform (desig:an action (type flipping) (tool spatula)))")
    assert form == Perform(
        Designator("an", "action", (P("type", Symbol("flipping")), P("tool", Symbol("spatula"))))
    )


def test_upper_case_heads_are_designators_and_keys_keep_their_case() -> None:
    form = _only("(DESIG:AN ACTION (TYPE FLIPPING))")
    assert (form.quantifier, form.kind) == ("an", "action")
    assert form.properties == (P("TYPE", Symbol("FLIPPING")),)


def test_keywords_are_kept_as_written() -> None:
    form = _only("(an action (:type :push) (:object spatula))")
    assert form.properties == (P(":type", Symbol(":push")), P(":object", Symbol("spatula")))


def test_a_variable_in_key_position_is_a_property_with_a_variable_key() -> None:
    form = _only("(desig:a motion (type moving-tcp) (?target (desig:a location (pose ?pose))))")
    location = Designator("a", "location", (P("pose", Variable("pose")),))
    assert form.properties[1] == P("?target", location)


def test_lists_of_values() -> None:
    form = _only(
        "(a motion (goal (?x ?y 0)) (poses ((0.5 -0.5 1.5) (0 0 0 1))) (none ()) "
        '(names ("a" "b")) (arms (left right)))'
    )
    values = {p.key: p.value for p in form.properties}
    assert values["goal"] == DataList((Variable("x"), Variable("y"), Number(0)))
    pose = DataList((Number(0.5), Number(-0.5), Number(1.5)))
    assert values["poses"] == DataList((pose, DataList(tuple(map(Number, (0, 0, 0, 1))))))
    assert values["none"] == DataList(())
    assert values["names"] == DataList((String("a"), String("b")))
    assert values["arms"] == Form("left", (Symbol("right"),))


def test_lisp_float_exponents() -> None:
    form = _only("(a motion (a-angle 0.5d0) (b 1f1) (c -2.0D-1) (d 3))")
    assert [p.value for p in form.properties] == [
        Number(0.5),
        Number(10.0),
        Number(-0.2),
        Number(3),
    ]


def test_location_and_object_designators_alone_are_read() -> None:
    location = _only('(desig:a location (on (desig:an object (type counter-top))) (name "x"))')
    assert isinstance(location, Designator) and location.kind == "location"
    assert isinstance(_only("(the object (type cup))"), Designator)


def test_the_fixture_prints_back_to_the_same_tree() -> None:
    plan = parse_text(FIXTURE.read_text())
    printed = format_plan(plan)
    assert parse_text(printed) == plan
    assert format_plan(parse_text(printed)) == printed


# -- what is still refused ---------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "line", "column", "fragment"),
    [
        ("push the spatula under the pancake", 1, 1, "syntax error"),
        ('{"type": "push"}', 1, 1, "syntax error"),
        ("(an action\n  (type push)))", 2, 15, "syntax error"),
        ("(desig:an (type push))", 1, 2, "needs its kind"),
        ("(exe:perform (desig:a location (on x)))", 1, 2, "exactly one action designator"),
        ("(pose spatula ?loc)", 1, 1, "not an instruction"),
        ("(an action (type push) ((type) x))", 1, 24, "every entry is a property"),
        ("(an action (type push) (cost 5€))", 1, 30, "syntax error"),
    ],
)
def test_text_that_is_not_cram_is_still_an_error_with_its_position(
    text: str, line: int, column: int, fragment: str
) -> None:
    with pytest.raises(GrammarError) as caught:
        parse_text(text)
    assert (caught.value.line, caught.value.column) == (line, column), str(caught.value)
    assert fragment in caught.value.message


# -- property: built from the grammar's pieces, read and printed back the same ----------------
RESERVED = {"a", "an", "the", "perform"}
_letters = st.text("abcdefgxyzKLM", min_size=1, max_size=6)
_words = st.builds(lambda a, b: a + b, _letters, st.text("abz019-*.", max_size=4)).filter(
    lambda w: w.lower() not in RESERVED
)
#: A symbol as CRAM may write it: plain, package-qualified, or a keyword.
symbol_texts = st.one_of(
    _words,
    st.builds(
        lambda p, w: f"{p}:{w}", st.sampled_from(["desig", "cl-tf", "cram-designators"]), _words
    ),
    st.builds(lambda w: f":{w}", _words),
)
variables = st.builds(lambda w: ("?" + w, Variable(w)), _words)
_string_chars = st.text(st.characters(codec="utf-8", exclude_characters="\x00"), max_size=8)


def _string(value: str) -> tuple[str, Node]:
    text = value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{text}"', String(value)


def _number_pair(draw_value: tuple[int, int]) -> tuple[str, Node]:
    mantissa, exponent = draw_value
    return f"{mantissa}.5d{exponent}", Number(float(f"{mantissa}.5e{exponent}"))


atoms = st.one_of(
    symbol_texts.map(lambda s: (s, Symbol(s))),
    st.integers(-(10**9), 10**9).map(lambda n: (str(n), Number(n))),
    st.floats(-1e6, 1e6, allow_nan=False).map(lambda x: (repr(x), Number(x))),
    st.tuples(st.integers(-99, 99), st.integers(-5, 5)).map(_number_pair),
    _string_chars.map(_string),
    variables,
)


def _join(head: str, pairs: list[tuple[str, Node]]) -> str:
    return "(" + " ".join([head, *(text for text, _ in pairs)]) + ")"


def _extend(values):
    lists = st.lists(values, max_size=3)
    forms = st.builds(
        lambda h, vs: (_join(h, vs), Form(h, tuple(n for _, n in vs))), symbol_texts, lists
    )
    heads = values.filter(lambda pair: not isinstance(pair[1], Symbol | String))
    data_lists = st.builds(
        lambda h, vs: (_join(h[0], vs), DataList((h[1], *(n for _, n in vs)))), heads, lists
    )
    bound = values.filter(lambda pair: not isinstance(pair[1], Binding))
    bindings = st.builds(lambda v, x: (f"{v[0]} = {x[0]}", Binding(v[1], x[1])), variables, bound)
    return st.one_of(forms, data_lists, bindings, designators(values))


QUANTIFIER_TEXTS = ["a", "an", "the", "desig:an", "DESIG:A", "cram-designators:the", "An"]
KIND_TEXTS = ["action", "motion", "location", "object", "object-part", "ACTION", "desig:location"]


def designators(values, kinds=KIND_TEXTS):
    keys = st.one_of(symbol_texts, variables.map(lambda v: v[0]))
    properties = st.lists(
        st.builds(
            lambda k, vs: (_join(k, vs), P(k, *(n for _, n in vs))),
            keys,
            st.lists(values, max_size=3),
        ),
        max_size=4,
    )

    def build(quantifier: str, kind: str, props) -> tuple[str, Node]:
        text = _join(f"{quantifier} {kind}", props)
        node = Designator(
            quantifier.rpartition(":")[2].lower(),
            kind.rpartition(":")[2].lower(),
            tuple(n for _, n in props),
        )
        return text, node

    return st.builds(build, st.sampled_from(QUANTIFIER_TEXTS), st.sampled_from(kinds), properties)


values = st.recursive(atoms, _extend, max_leaves=10)
instructions = st.one_of(
    designators(values),
    designators(values, ["action", "MOTION"]).map(
        lambda pair: (f"(exe:perform {pair[0]})", Perform(pair[1]))
    ),
)


@settings(max_examples=200, deadline=None)
@given(instructions)
def test_any_well_formed_designator_parses_and_prints_back_the_same(pair) -> None:
    text, expected = pair
    assert _only(text) == expected
    printed = format_instruction(expected)
    assert _only(printed) == expected
    assert format_instruction(_only(printed)) == printed
