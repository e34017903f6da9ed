"""The offset-expression language of the relation→axis rules."""

from __future__ import annotations

import math

import pytest
from symbolink.core import SymbolinkError
from symbolink.grammar import ExpressionError, parse_expression
from symbolink.grammar.expression import BinaryOp, Call, Negate, Number, Pi

SIZES = {"radius": {"obj1": 0.05, "obj2": 0.12}, "height": {"obj1": 0.3, "obj2": 0.02}}
FUNCTIONS = {name: values.__getitem__ for name, values in SIZES.items()}


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("0", 0.0),
        ("0.6 * pi", 0.6 * math.pi),
        ("0.5*pi", 0.5 * math.pi),
        ("-0.5*pi + 0.1", -0.5 * math.pi + 0.1),
        ("radius(obj2)", 0.12),
        ("height(obj1) / 2 + 0.03", 0.3 / 2 + 0.03),
        ("2 * (radius(obj1) + radius(obj2))", 2 * (0.05 + 0.12)),
        ("1 - 2 - 3", -4.0),  # left-associative
        ("8 / 4 / 2", 1.0),
        ("1 + 2 * 3", 7.0),  # * binds tighter than +
        ("-(1 + 2)", -3.0),
        ("--1", 1.0),
        ("1e-3", 0.001),
        (".5", 0.5),
        ("2.5E+1", 25.0),
        ("  pi  ", math.pi),
    ],
)
def test_evaluates_like_arithmetic(text: str, expected: float) -> None:
    assert parse_expression(text).evaluate(FUNCTIONS) == pytest.approx(expected)


def test_tree_shape() -> None:
    tree = parse_expression("-0.5*pi + radius(obj2)")
    assert tree == BinaryOp("+", BinaryOp("*", Negate(Number(0.5)), Pi()), Call("radius", "obj2"))


def test_functions_used_and_constant() -> None:
    tree = parse_expression("height(obj1) / 2 + radius(obj2) - radius(obj2)")
    assert tree.functions_used == frozenset({("height", "obj1"), ("radius", "obj2")})
    assert not tree.is_constant
    assert parse_expression("0.6 * pi").is_constant
    assert parse_expression("0.6 * pi").functions_used == frozenset()


def test_parsed_results_are_cached() -> None:
    assert parse_expression("radius(obj2) + 1") is parse_expression("radius(obj2) + 1")


@pytest.mark.parametrize(
    "text",
    [
        "radius(obj2)",
        "-0.5*pi + 0.1",
        "1 - (2 - 3)",
        "1 - 2 - 3",
        "1 / (2 * 3)",
        "(1 + 2) * 3",
        "-(1 + 2)",
        "- -1",
        "-radius(obj1) * -2",
        "height(obj1) / 2 + 0.03",
        "1e-20 + 123456789.125",
        "0.1 + 0.2",
    ],
)
def test_printing_round_trips(text: str) -> None:
    tree = parse_expression(text)
    assert parse_expression(str(tree)) == tree


def test_printer_keeps_needed_parentheses() -> None:
    assert str(parse_expression("1 - (2 - 3)")) == "1 - (2 - 3)"
    assert str(parse_expression("(1 - 2) - 3")) == "1 - 2 - 3"
    assert str(parse_expression("2 * (3 + 4)")) == "2 * (3 + 4)"


@pytest.mark.parametrize(
    ("text", "column", "expected_item"),
    [
        ("radius(obj3)", 8, "'obj1'"),
        ("radius(obj2", 12, "')'"),
        ("1 +", 4, "number"),
        ("2 3", 3, "end of input"),
        ("1 $ 2", 3, "'+'"),
        ("pi(obj1)", 3, "'*'"),
        ("obj1", 5, "'('"),
        ("(1 + 2", 7, "')'"),
    ],
)
def test_syntax_errors_say_where_and_what(text: str, column: int, expected_item: str) -> None:
    with pytest.raises(ExpressionError) as caught:
        parse_expression(text)
    error = caught.value
    assert isinstance(error, SymbolinkError)
    assert error.column == column
    assert expected_item in error.expected
    assert f"column {column}" in str(error)
    assert "expected" in str(error)


@pytest.mark.parametrize("text", ["", "   ", "1e999", "(" * 40 + "1" + ")" * 40])
def test_other_bad_texts(text: str) -> None:
    with pytest.raises(ExpressionError):
        parse_expression(text)


def test_unknown_function_lists_known_ones() -> None:
    with pytest.raises(ExpressionError) as caught:
        parse_expression("diameter(obj2)").evaluate(FUNCTIONS)
    assert "'height', 'radius'" in str(caught.value)
    assert "diameter" in str(caught.value)


def test_division_by_zero() -> None:
    with pytest.raises(ExpressionError, match="division by zero"):
        parse_expression("1 / (radius(obj1) - radius(obj1))").evaluate(FUNCTIONS)


def test_function_receives_the_object_argument() -> None:
    seen: list[str] = []

    def radius(obj: str) -> float:
        seen.append(obj)
        return 1.0

    assert parse_expression("radius(obj1) + radius(obj2)").evaluate({"radius": radius}) == 2.0
    assert seen == ["obj1", "obj2"]


def test_non_number_result_is_an_error() -> None:
    with pytest.raises(ExpressionError, match="not a number"):
        parse_expression("radius(obj1)").evaluate({"radius": lambda obj: "big"})


@pytest.mark.parametrize("value", [None, 0.5, ["radius(obj2)"]])
def test_non_text_is_an_expression_error(value: object) -> None:
    with pytest.raises(ExpressionError, match="must be text"):
        parse_expression(value)  # type: ignore[arg-type]
