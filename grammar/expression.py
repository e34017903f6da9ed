"""Offset expressions of the relation→axis rules: ``radius(obj2)``, ``-0.5*pi + 0.1``.

A tiny arithmetic language: numbers, the constant ``pi``, ``+ - * /``, unary minus,
parentheses, and calls ``NAME(obj1)`` / ``NAME(obj2)`` of an object property such as
``radius`` or ``height``. Values are in the unit of the rule's axis ([m] or [rad]).
No ``eval``: :meth:`Expression.evaluate` walks the tree.
"""

from __future__ import annotations

import functools
import math
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from typing import ClassVar

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedInput

from ._lark_errors import TerminalNames, problem_of
from .errors import ExpressionError

#: Object arguments a call may name: the constraint's first and second object.
OBJECTS = ("obj1", "obj2")

#: Functions of an evaluation: property name → (object argument → value).
Functions = Mapping[str, Callable[[str], float]]

# Binding strength, used by the printer to put back only the parentheses it needs.
_SUM, _PRODUCT, _UNARY, _ATOM = 1, 2, 3, 4


@dataclass(frozen=True, slots=True)
class Expression:
    """Base of the expression tree. Subclasses: Number, Pi, Call, Negate, BinaryOp."""

    precedence: ClassVar[int] = _ATOM

    def evaluate(self, functions: Functions) -> float:
        """The value, calling ``functions[name](arg)`` for each ``name(arg)``.

        Raises ExpressionError for an unknown function (listing the known ones, the keys of
        ``functions``), division by zero, or a non-finite result.
        """
        value = self._value(functions)
        if not math.isfinite(value):
            raise ExpressionError(f"{self} evaluates to {value}, not a finite number")
        return value

    def _value(self, functions: Functions) -> float:
        raise NotImplementedError

    @property
    def functions_used(self) -> frozenset[tuple[str, str]]:
        """Every ``(name, arg)`` the expression calls, e.g. ``{("radius", "obj2")}``."""
        return frozenset(self._calls())

    @property
    def is_constant(self) -> bool:
        """True when the value does not depend on any object property."""
        return not self.functions_used

    def _calls(self) -> tuple[tuple[str, str], ...]:
        return ()

    def _operand(self, child: Expression, minimum: int) -> str:
        text = str(child)
        return f"({text})" if child.precedence < minimum else text


@dataclass(frozen=True, slots=True)
class Number(Expression):
    """A finite literal number."""

    value: float

    def _value(self, functions: Functions) -> float:
        return self.value

    def __str__(self) -> str:
        value = self.value
        return repr(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)


@dataclass(frozen=True, slots=True)
class Pi(Expression):
    """The constant π."""

    def _value(self, functions: Functions) -> float:
        return math.pi

    def __str__(self) -> str:
        return "pi"


@dataclass(frozen=True, slots=True)
class Call(Expression):
    """``name(arg)``: a property (``radius``, ``height``, ...) of ``obj1`` or ``obj2``."""

    name: str
    arg: str

    def _value(self, functions: Functions) -> float:
        function = functions.get(self.name)
        if function is None:
            known = ", ".join(repr(k) for k in sorted(functions)) or "none"
            raise ExpressionError(
                f"unknown function {self.name!r} in {self}; known: {known}",
                name=self.name,
                known=sorted(functions),
            )
        value = function(self.arg)
        try:
            return float(value)
        except (TypeError, ValueError):
            raise ExpressionError(
                f"{self} returned {value!r}, not a number", name=self.name
            ) from None

    def _calls(self) -> tuple[tuple[str, str], ...]:
        return ((self.name, self.arg),)

    def __str__(self) -> str:
        return f"{self.name}({self.arg})"


@dataclass(frozen=True, slots=True)
class Negate(Expression):
    """``-operand``."""

    operand: Expression
    precedence: ClassVar[int] = _UNARY

    def _value(self, functions: Functions) -> float:
        return -self.operand._value(functions)

    def _calls(self) -> tuple[tuple[str, str], ...]:
        return self.operand._calls()

    def __str__(self) -> str:
        text = self._operand(self.operand, _UNARY)
        return f"- {text}" if text.startswith("-") else f"-{text}"


_OPERATORS: dict[str, Callable[[float, float], float]] = {
    "+": operator.add,
    "-": operator.sub,
    "*": operator.mul,
    "/": operator.truediv,
}


@dataclass(frozen=True, slots=True)
class BinaryOp(Expression):
    """``left op right`` with ``op`` one of ``+ - * /`` (left-associative)."""

    op: str
    left: Expression
    right: Expression

    def __post_init__(self) -> None:
        if self.op not in _OPERATORS:
            raise ExpressionError(f"unknown operator {self.op!r}; known: + - * /")

    @property
    def precedence(self) -> int:  # type: ignore[override]
        return _SUM if self.op in "+-" else _PRODUCT

    def _value(self, functions: Functions) -> float:
        left = self.left._value(functions)
        right = self.right._value(functions)
        if self.op == "/" and right == 0:
            raise ExpressionError(f"division by zero in {self} (the divisor {self.right} is 0)")
        return _OPERATORS[self.op](left, right)

    def _calls(self) -> tuple[tuple[str, str], ...]:
        return self.left._calls() + self.right._calls()

    def __str__(self) -> str:
        level = self.precedence
        left = self._operand(self.left, level)
        right = self._operand(self.right, level + 1)
        return f"{left} {self.op} {right}"


class _Build(Transformer):
    """Builds the tree while lark's LALR parser reduces (one pass, no intermediate tree)."""

    def number(self, children: list[Token]) -> Number:
        token = children[0]
        value = float(token)
        if not math.isfinite(value):
            raise ExpressionError(f"number {str(token)!r} is too large", column=token.column or 0)
        return Number(value)

    def pi(self, children: list[Token]) -> Pi:
        return Pi()

    def call(self, children: list[Token]) -> Call:
        return Call(str(children[0]), str(children[1]))

    def neg(self, children: list[Expression]) -> Negate:
        return Negate(children[0])

    def add(self, children: list[Expression]) -> BinaryOp:
        return BinaryOp("+", children[0], children[1])

    def sub(self, children: list[Expression]) -> BinaryOp:
        return BinaryOp("-", children[0], children[1])

    def mul(self, children: list[Expression]) -> BinaryOp:
        return BinaryOp("*", children[0], children[1])

    def div(self, children: list[Expression]) -> BinaryOp:
        return BinaryOp("/", children[0], children[1])


@functools.cache
def _parser() -> tuple[Lark, TerminalNames]:
    grammar = resources.files(__package__).joinpath("expression.lark").read_text("utf-8")
    parser = Lark(grammar, parser="lalr", lexer="contextual", transformer=_Build())
    names = TerminalNames(
        parser,
        {
            "NUMBER": ("number",),
            "NAME": ("function name",),
            "OBJECT": tuple(repr(o) for o in OBJECTS),
        },
        order=("number", "'pi'", "function name", "'obj1'", "'obj2'", "'-'", "'('"),
    )
    return parser, names


#: Longest expression accepted, in characters (rule offsets are short).
MAX_LENGTH = 1000


def parse_expression(text: str) -> Expression:
    """Parse an offset expression such as ``height(obj1) / 2 + 0.03``.

    Raises ExpressionError with the column of the problem and what was expected there.
    """
    if not isinstance(text, str):
        raise ExpressionError(f"an offset expression must be text, not {type(text).__name__}")
    return _parse(text)


@functools.lru_cache(maxsize=1024)
def _parse(text: str) -> Expression:
    if not text.strip():
        raise ExpressionError(
            "empty offset expression; expected a number, 'pi' or a call such as radius(obj2)",
            text=text,
        )
    if len(text) > MAX_LENGTH:
        raise ExpressionError(
            f"offset expression is {len(text)} characters; the limit is {MAX_LENGTH}",
            text=text[:40] + "...",
        )
    depth = 0
    for index, char in enumerate(text):
        depth += (char == "(") - (char == ")")
        if depth > 32:
            raise ExpressionError("parentheses nested deeper than 32", text=text, column=index + 1)
    parser, names = _parser()
    try:
        return parser.parse(text)
    except UnexpectedInput as error:
        problem = problem_of(error, text, names)
        raise ExpressionError(
            problem.message(), text=text, column=problem.column, expected=problem.expected
        ) from None
    except ExpressionError as error:
        raise ExpressionError(error.message, text=text, column=error.column) from None
