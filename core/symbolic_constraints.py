"""Symbolic constraints: an interpreted instruction, its compiled axis rules, and the source a
linkage constraint remembers them by (the paper's first level; the numbers are in
:mod:`.constraints`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from .designator import NO_SPAN, Span


class Mode(StrEnum):
    """``move``: violated at the start, holds at the end. ``keep``: holds throughout."""

    MOVE = "move"
    KEEP = "keep"


class Relation(StrEnum):
    """How the first object's axis value relates to the second's, by an offset."""

    LESS = "<"
    GREATER = ">"
    EQUAL = "="


class RuleKind(StrEnum):
    """Whether a rule bounds the axis' position ([m]/[rad]) or its force ([N]/[N m])."""

    POSITION = "position"
    FORCE = "force"


@dataclass(frozen=True, slots=True)
class AxisRule:
    """One compiled 4-tuple ``(axis, relation, offset, tolerance)`` with its numbers evaluated.

    ``offset`` and ``tolerance`` are in the axis' unit ([m] or [rad]; [N] for force rules).
    ``completion_precision`` (axis unit, >= 0) is how far outside its range the axis may be
    and still count as reached in the step's completion test (the ontology's
    ``completionPrecision``; None = the controller's default) — not the range ``tolerance``,
    which widens the range itself. ``control_gain`` K_p [1/s] > 0 is Eq. 2a's gain on the
    rule's axis (the ontology's ``controlGain``; None = the controller's default).
    """

    axis: str
    relation: Relation
    offset: float
    tolerance: float
    kind: RuleKind = RuleKind.POSITION
    completion_precision: float | None = None
    control_gain: float | None = None


#: The lowest hierarchy level a plan may name (0 = highest): text plans, the service's bodies
#: and its answers share it, so that a translation can be sent back to /v1/check as it is.
MAX_PRIORITY = 16


@dataclass(frozen=True, slots=True)
class SymbolicConstraint:
    """An interpreted instruction: canonical ``action`` between the frames ``tool`` and ``object``.

    ``tool`` is a frame name such as ``spatula`` or ``spatula.blade``; ``object`` is the
    reference frame (``world`` for the gravity vector). ``name`` is the plan's name for it;
    ``hard``: the plan marked it ``(hard ...)`` (its position ranges are hard in QP mode).
    """

    action: str
    tool: str
    object: str
    mode: Mode
    name: str | None = None
    priority: int = 0
    text: str = field(default="", compare=False)
    span: Span = field(default=NO_SPAN, compare=False)
    hard: bool = field(default=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class ConstraintSource:
    """What produced (part of) a linkage constraint: the symbolic constraint and its rules."""

    constraint: SymbolicConstraint
    rules: tuple[AxisRule, ...]

    @property
    def label(self) -> str:
        """A short human name: the plan's name or the action triple."""
        c = self.constraint
        return c.name or f"({c.action!r}, {c.tool!r}, {c.object!r})"
