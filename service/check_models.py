"""The request of ``/v1/check``: constraint sets in the wire format (docs/wire-format.md).

Strict as every request model (``models._Strict``); each wire model turns itself into its core
type (``to_core``), so this and ``models.py`` are the only places requests become core types.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, model_validator
from symbolink.core import (
    MAX_PRIORITY,
    AxisRule,
    ConstraintSource,
    Linkage,
    LinkageConstraint,
    Range,
    SymbolicConstraint,
)
from symbolink.core import Mode as CoreMode
from symbolink.core import Relation as CoreRelation
from symbolink.core import RuleKind as CoreRuleKind
from symbolink.core.designator import NO_SPAN, Span

from . import examples
from .models import (
    Bound,
    InlineScene,
    LinkageName,
    Name,
    SixOptional,
    SixRanges,
    Weight,
    _Strict,
)


class RuleWire(_Strict):
    axis: Name
    relation: Literal["<", ">", "="]
    offset: float = Field(description="[m], [rad] or [N].")
    tolerance: float = Field(ge=0, description="[m], [rad] or [N].")
    kind: Literal["position", "force"] = "position"
    completion_precision: float | None = Field(
        default=None, ge=0, description="[m] or [rad]; null: the controller's default."
    )
    control_gain: float | None = Field(
        default=None,
        gt=0,
        description="K_p [1/s], the range control gain; null: the controller's default.",
    )

    def to_core(self) -> AxisRule:
        return AxisRule(
            self.axis,
            CoreRelation(self.relation),
            self.offset,
            self.tolerance,
            CoreRuleKind(self.kind),
            self.completion_precision,
            self.control_gain,
        )


class SourceWire(_Strict):
    action: Name
    tool: Name
    object: Name
    mode: Literal["move", "keep"]
    rules: list[RuleWire] = Field(default_factory=list, max_length=64)
    name: Name | None = None
    line: int | None = Field(default=None, ge=0)

    def to_core(self) -> ConstraintSource:
        span = Span(self.line, 0, self.line, 0) if self.line else NO_SPAN
        constraint = SymbolicConstraint(
            self.action, self.tool, self.object, CoreMode(self.mode), name=self.name, span=span
        )
        return ConstraintSource(constraint, tuple(r.to_core() for r in self.rules))


class ChainWire(_Strict):
    """The constraints on one tool/object chain: per axis of the virtual linkage, a position
    range [lo, hi] (null = unbounded), a force range and a weight (0 = free), as in the
    wire format (docs/wire-format.md)."""

    linkage: LinkageName
    tool: Name
    object: Name
    axes: list[str] | None = Field(
        default=None, description="If given, must be the linkage's axes in order."
    )
    positions: SixRanges = Field(description="[lo, hi] per axis, [m] or [rad].")
    forces: SixRanges | None = Field(
        default=None, description="[lo, hi] per axis, [N] or [N m]; default: all free."
    )
    weights: Annotated[list[Weight], Field(min_length=6, max_length=6)]
    priority: int = Field(default=0, ge=0, le=MAX_PRIORITY)
    hard: Annotated[list[Weight], Field(min_length=6, max_length=6)] | None = Field(
        default=None,
        description="1 where the position range is a hard inequality in QP mode (a weighted "
        "axis only); default: none.",
    )
    sources: list[SourceWire] = Field(default_factory=list, max_length=256)
    completion_precisions: SixOptional | None = Field(
        default=None,
        description="Per axis, how far outside its range it counts as reached, [m] or [rad]; "
        "null: the controller's default.",
    )
    control_gains: SixOptional | None = Field(
        default=None,
        description="Per axis K_p [1/s], the range control gain; null: the controller's default.",
    )

    @model_validator(mode="after")
    def _consistent(self) -> ChainWire:
        axes = Linkage(self.linkage).axes
        if self.axes is not None and tuple(self.axes) != axes:
            raise ValueError(f"axes of a {self.linkage} linkage are {list(axes)}")
        for what, ranges in (("positions", self.positions), ("forces", self.forces)):
            for axis, (lo, hi) in zip(axes, ranges or (), strict=False):
                if lo is not None and hi is not None and lo > hi:
                    raise ValueError(f"{what} of axis {axis!r}: lo {lo} > hi {hi}")
        for axis, hard, weight in zip(axes, self.hard or (), self.weights, strict=False):
            if hard and not weight:
                raise ValueError(f"hard axis {axis!r} has weight 0; a hard range must be weighted")
        return self

    def to_core(self) -> LinkageConstraint:
        free = [[None, None]] * 6
        return LinkageConstraint(
            Linkage(self.linkage),
            self.tool,
            self.object,
            [_range(pair) for pair in self.positions],
            [_range(pair) for pair in (self.forces or free)],
            list(self.weights),
            tuple(s.to_core() for s in self.sources),
            self.priority,
            self.hard,
            completion_precisions=self.completion_precisions,
            control_gains=self.control_gains,
        )


def _range(pair: list[Bound]) -> list[float]:
    r = Range.from_wire(pair)
    return [r.lo, r.hi]


class CheckStepIn(_Strict):
    """A step's constraints. ``compatible``/``conflicts`` (as /v1/translate answers them) are
    accepted and ignored: they are recomputed."""

    name: Name
    chains: list[ChainWire] = Field(min_length=1, max_length=256)
    compatible: bool | None = None
    conflicts: list[dict[str, Any]] | None = None
    conflict_count: int | None = None


class CheckRequest(_Strict):
    """Constraint sets to check: on each axis the ranges of one chain must meet, and
    optionally the rank test (chains on different objects must be independently reachable)."""

    model_config = ConfigDict(json_schema_extra={"examples": examples.CHECK_REQUESTS})

    steps: list[CheckStepIn] = Field(min_length=1, max_length=64)
    ignored: list[dict[str, Any]] | None = Field(
        default=None, description="Accepted (a /v1/translate answer can be sent as is); unused."
    )
    rank_test: bool = Field(
        default=False,
        description="Run the rank test (the stacked task Jacobians of chains on different "
        "reference objects must have full rank) with the bundled robot and "
        "scene unless `robot`/`scene` are given (either implies the test).",
    )
    robot: Name | None = Field(default=None, description="URDF file in the robots folder.")
    scene: InlineScene | None = Field(default=None, description="An inline scene.")
    samples: int = Field(default=32, ge=1, description="Sampled robot configurations.")
    seed: int = Field(default=0, ge=0, description="Seed of the configuration sampler.")

    @property
    def wants_rank_test(self) -> bool:
        return self.rank_test or self.robot is not None or self.scene is not None
