"""Builders of instructions and designators for the interpret() tests (AST built directly)."""

from __future__ import annotations

from symbolink.core import Ignored, SymbolicConstraint
from symbolink.core.designator import Designator, NamedInstruction, Property, Symbol, Triple
from symbolink.kb import Context

SPATULA = Context(tool_in_hand="spatula")


def triple(action, tool=None, obj=None, **kw):
    return NamedInstruction(Triple(action, tool, obj), **kw)


def prop(key, *values):
    return Property(key, tuple(Symbol(v) if isinstance(v, str) else v for v in values))


def an(kind, *properties, quantifier="an"):
    return Designator(quantifier, kind, tuple(properties))


def blade():
    return an("object-part", prop("part-of", "spatula"), prop("type", "blade"))


def constraint(result) -> SymbolicConstraint:
    assert isinstance(result, SymbolicConstraint), getattr(result, "reason", result)
    return result


def ignored(result) -> Ignored:
    assert isinstance(result, Ignored), result
    return result
