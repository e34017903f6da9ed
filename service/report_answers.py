"""The answer of ``/v1/execute``: the controller's execution report as pydantic models, which
are its serialisers (as :mod:`.answers` for constraint sets; the same rules).

Validated from the attributes of :mod:`symbolink.controller.report`'s dataclasses (imported by
no module here: the controller loads Pinocchio). Times in [s], linear values in [m], angles in
[rad], forces in [N] / [N m], joint values in [rad] (or [m] for prismatic joints). A non-finite
number is written as ``null`` by :func:`symbolink.service.pipeline.encode`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BeforeValidator, ConfigDict, Field

from . import examples
from .answers import ConflictOut, IgnoredOut, MappedOut, ModeName, Out, RangeOut
from .check_answers import RankOut


def _vector(value: Any) -> Any:
    """An array (or sequence) of numbers as a list of floats."""
    return value if isinstance(value, list) else np.asarray(value, dtype=float).tolist()


def _count(value: Any) -> Any:
    return value if isinstance(value, int) else len(value)


Vector = Annotated[list[float | None], BeforeValidator(_vector)]
Pair = Annotated[list[str], Field(min_length=2, max_length=2)]


class AxisReportOut(Out):
    """An important axis of a chain at the end of its step; ``force`` and ``force_range``
    only on an axis with a bounded force range."""

    axis: str
    value: float | None
    range: RangeOut
    satisfied: bool
    force: float | None = None
    force_range: RangeOut | None = None


class ChainReportOut(Out):
    """A chain of a step (``tool`` → ``object`` on ``linkage`` at ``priority``) at its end."""

    label: str
    tool: str
    object: str
    linkage: str
    priority: int
    satisfied: bool
    axes: list[AxisReportOut]


class ConstraintRecordOut(Out):
    """How one constraint fared during its step (move vs keep monitoring)."""

    constraint: str = Field(validation_alias="label")
    mode: ModeName | None
    tool: str
    object: str
    held_at_start: bool
    held_at_end: bool
    held_throughout: bool
    first_violation: float | None = Field(description="[s] since the step's start.")


class MonitorEventOut(Out):
    """A hint: a constraint did not behave as its move/keep mode expects."""

    kind: str
    constraint: str
    mode: ModeName | None
    time: float = Field(description="[s] since the step's start.")
    message: str


class PairDistanceOut(Out):
    """The smallest signed distance [m] a checked pair had in a step (negative: inside)."""

    pair: Pair
    kind: Literal["object", "self"]
    distance: float | None
    safety_distance: float


class PenetrationOut(MappedOut):
    """Shape ``pair[0]`` was inside ``pair[1]`` by up to ``depth`` [m] from ``time`` [s]."""

    pair: Pair
    depth: float
    time: float

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        return {"pair": [value.first, value.second], "depth": value.depth, "time": value.time}


class ChainSamplesOut(Out):
    label: str
    values: list[Vector] = Field(description="Per sample, the chain's six axis values.")


class TrajectoryOut(MappedOut):
    """Samples of a step: ``times`` [s], ``q`` one row of joint values per sample."""

    times: Vector
    q: list[Vector]
    chains: list[ChainSamplesOut]

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        return {
            "times": value.times,
            "q": list(value.q),
            "chains": [
                {"label": label, "values": list(values)}
                for label, values in zip(value.chains, value.values, strict=True)
            ],
        }


class StepReportOut(Out):
    """The outcome of one step; ``reason`` null when reached."""

    name: str
    reached: bool
    time: float = Field(description="[s] simulated until completion or failure.")
    reason: Literal["timeout", "incompatible"] | None
    cycles: int
    chains: list[ChainReportOut]
    monitoring: list[ConstraintRecordOut] = Field(validation_alias="monitors")
    events: list[MonitorEventOut]
    rank_test: list[RankOut] = Field(validation_alias="rank_findings")
    conflicts: list[ConflictOut]
    q_start: Vector
    q_end: Vector
    controller: Literal["dls", "qp"] = Field(validation_alias="mode")
    min_distance: float | None
    min_distances: list[PairDistanceOut]
    penetrations: list[PenetrationOut]
    trajectory: TrajectoryOut | None = None


class ExecutionReportOut(Out):
    """The outcome of the steps on ``robot`` in ``scene``; ``penetrations`` counts them all."""

    robot: str
    scene: str
    dt: float = Field(description="[s] control period.")
    controller: Literal["dls", "qp"] = Field(validation_alias="mode")
    reached: bool
    penetrations: Annotated[int, BeforeValidator(_count)]
    steps: list[StepReportOut]
    q_final: Vector


class ExecuteOut(Out):
    """The controller's execution report, with the translation's ignored instructions."""

    model_config = ConfigDict(json_schema_extra={"examples": [examples.EXECUTE_ANSWER]})

    ignored: list[IgnoredOut]
    report: ExecutionReportOut
