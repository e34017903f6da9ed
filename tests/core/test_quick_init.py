"""core.quick_init: the cheaper __init__ builds the same frozen dataclass instances."""

from __future__ import annotations

import dataclasses

import pytest
from symbolink.core.designator import NamedInstruction, Span, Symbol
from symbolink.core.quick_init import quick_init


def test_nodes_are_built_as_the_dataclass_would_build_them():
    symbol = Symbol("x")
    named = NamedInstruction(symbol, "n", 2, hard=True)
    assert (named.instruction, named.name, named.priority, named.text, named.hard) == (
        symbol,
        "n",
        2,
        "",
        True,
    )
    assert named.span == Span(0, 0, 0, 0)
    assert Span(1, 2, 3, 4) == Span(1, 2, 3, 4) and hash(Span(1, 2, 3, 4)) == hash(Span(1, 2, 3, 4))
    assert repr(Span(1, 2, 3, 4)) == "Span(line=1, column=2, end_line=3, end_column=4)"
    assert dataclasses.replace(Span(1, 2, 3, 4), line=9) == Span(9, 2, 3, 4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        Span(1, 2, 3, 4).line = 5  # type: ignore[misc]
    with pytest.raises(TypeError):
        NamedInstruction(symbol, "n", 0, "", Span(0, 0, 0, 0), True)  # hard is keyword-only
    with pytest.raises(TypeError):
        Span(1, 2, 3)  # type: ignore[call-arg]


def test_it_refuses_classes_whose_init_does_more():
    @dataclasses.dataclass(frozen=True, slots=True)
    class Derived:
        a: int
        b: list = dataclasses.field(default_factory=list)

    @dataclasses.dataclass(slots=True)
    class Mutable:
        a: int

    @dataclasses.dataclass(frozen=True, slots=True)
    class Checked:
        a: int

        def __post_init__(self) -> None:
            raise ValueError

    for cls in (Derived, Mutable, Checked, int):
        with pytest.raises(TypeError, match="quick_init"):
            quick_init(cls)
