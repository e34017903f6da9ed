"""What an execution reports: per step, reached or why not, final values, hints, rank tests.

All are frozen dataclasses with ``to_wire()`` returning JSON-able dicts (unbounded range ends
and non-finite numbers become ``null``). Times in [s], linear values in [m], angles in [rad],
forces in [N] / [N m], joint values in [rad] (or [m] for prismatic joints).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from symbolink.core import AxisConflict, Range
from symbolink.core.errors import find_named

from .monitoring import ConstraintRecord, MonitorEvent


class FailureReason(StrEnum):
    """Why a step was not reached."""

    TIMEOUT = "timeout"
    INCOMPATIBLE = "incompatible"


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _vector(values: np.ndarray) -> list[float | None]:
    return [_number(float(v)) for v in values]


@dataclass(frozen=True, slots=True)
class AxisReport:
    """One important axis of a chain at the end of its step.

    ``force`` / ``force_range`` are set only on axes with a bounded force range.
    """

    axis: str
    value: float
    range: Range
    satisfied: bool
    force: float | None = None
    force_range: Range | None = None

    def to_wire(self) -> dict[str, object]:
        wire: dict[str, object] = {
            "axis": self.axis,
            "value": _number(self.value),
            "range": self.range.to_wire(),
            "satisfied": self.satisfied,
        }
        if self.force_range is not None:
            wire["force"] = None if self.force is None else _number(self.force)
            wire["force_range"] = self.force_range.to_wire()
        return wire


@dataclass(frozen=True, slots=True)
class ChainReport:
    """A chain of a step (``tool`` → ``object`` on ``linkage`` at ``priority``) at its end."""

    label: str
    tool: str
    object: str
    linkage: str
    priority: int
    axes: tuple[AxisReport, ...]

    @property
    def satisfied(self) -> bool:
        return all(a.satisfied for a in self.axes)

    def to_wire(self) -> dict[str, object]:
        return {
            "label": self.label,
            "tool": self.tool,
            "object": self.object,
            "linkage": self.linkage,
            "priority": self.priority,
            "satisfied": self.satisfied,
            "axes": [a.to_wire() for a in self.axes],
        }


@dataclass(frozen=True, slots=True)
class RankFinding:
    """Eq. 7 between two chains on different reference objects, over ``samples`` configurations.

    ``conflict``: at some sample the rows could not be solved together (put them in a
    hierarchy); ``orthogonal``: they never interfere.
    """

    first: str
    second: str
    conflict: bool
    conflict_fraction: float
    orthogonal: bool
    samples: int

    def to_wire(self) -> dict[str, object]:
        return {
            "chains": [self.first, self.second],
            "conflict": self.conflict,
            "conflict_fraction": self.conflict_fraction,
            "orthogonal": self.orthogonal,
            "samples": self.samples,
        }


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Samples of a step: ``times`` (n,) [s], ``q`` (n, nq), ``values`` one (n, 6) per chain."""

    times: np.ndarray
    q: np.ndarray
    values: tuple[np.ndarray, ...]
    chains: tuple[str, ...]

    def to_wire(self) -> dict[str, object]:
        return {
            "times": _vector(self.times),
            "q": [_vector(row) for row in self.q],
            "chains": [
                {"label": label, "values": [_vector(row) for row in values]}
                for label, values in zip(self.chains, self.values, strict=True)
            ],
        }


@dataclass(frozen=True, slots=True)
class PairDistance:
    """The smallest signed distance [m] a checked pair had during a step (negative: inside).

    ``kind`` ``"object"`` (robot against a scene object) or ``"self"``; ``safety_distance``
    [m] the damper's d_s for the pair (smaller where the step intends contact).
    """

    first: str
    second: str
    kind: str
    distance: float
    safety_distance: float

    @property
    def pair(self) -> tuple[str, str]:
        return (self.first, self.second)

    def to_wire(self) -> dict[str, object]:
        return {
            "pair": [self.first, self.second],
            "kind": self.kind,
            "distance": _number(self.distance),
            "safety_distance": self.safety_distance,
        }


@dataclass(frozen=True, slots=True)
class PenetrationReport:
    """Shape ``first`` was inside ``second`` by up to ``depth`` [m], from ``time`` [s]."""

    first: str
    second: str
    depth: float
    time: float

    def to_wire(self) -> dict[str, object]:
        return {"pair": [self.first, self.second], "depth": self.depth, "time": self.time}


@dataclass(frozen=True, eq=False)
class StepReport:
    """The outcome of one step (a :class:`symbolink.core.ConstraintSet`).

    ``time`` [s] simulated until completion or failure; ``reason`` is None when ``reached``.
    """

    name: str
    reached: bool
    time: float
    reason: FailureReason | None
    cycles: int
    chains: tuple[ChainReport, ...]
    monitors: tuple[ConstraintRecord, ...]
    events: tuple[MonitorEvent, ...]
    rank_findings: tuple[RankFinding, ...]
    conflicts: tuple[AxisConflict, ...]
    q_start: np.ndarray
    q_end: np.ndarray
    trajectory: Trajectory | None = None
    mode: str = "dls"
    min_distances: tuple[PairDistance, ...] = ()
    penetrations: tuple[PenetrationReport, ...] = ()

    @property
    def min_distance(self) -> float | None:
        """The smallest distance [m] of any checked pair (None: no pair checked)."""
        return min((d.distance for d in self.min_distances), default=None)

    @property
    def rank_conflicts(self) -> tuple[RankFinding, ...]:
        """The chain pairs the rank test found in conflict."""
        return tuple(f for f in self.rank_findings if f.conflict)

    def to_wire(self) -> dict[str, object]:
        wire: dict[str, object] = {
            "name": self.name,
            "reached": self.reached,
            "time": self.time,
            "reason": None if self.reason is None else self.reason.value,
            "cycles": self.cycles,
            "chains": [c.to_wire() for c in self.chains],
            "monitoring": [m.to_wire() for m in self.monitors],
            "events": [e.to_wire() for e in self.events],
            "rank_test": [f.to_wire() for f in self.rank_findings],
            "conflicts": [c.to_wire() for c in self.conflicts],
            "q_start": _vector(self.q_start),
            "q_end": _vector(self.q_end),
            "controller": self.mode,
            "min_distance": None if self.min_distance is None else _number(self.min_distance),
            "min_distances": [d.to_wire() for d in self.min_distances],
            "penetrations": [p.to_wire() for p in self.penetrations],
        }
        if self.trajectory is not None:
            wire["trajectory"] = self.trajectory.to_wire()
        return wire


@dataclass(frozen=True, eq=False)
class ExecutionReport:
    """The outcome of a sequence of steps on ``robot`` in ``scene``; ``q_final`` [rad]."""

    robot: str
    scene: str
    dt: float
    steps: tuple[StepReport, ...]
    q_final: np.ndarray
    mode: str = "dls"

    @property
    def penetrations(self) -> tuple[PenetrationReport, ...]:
        """Every step's penetrations, in order."""
        return tuple(p for s in self.steps for p in s.penetrations)

    @property
    def reached(self) -> bool:
        """Whether every step was reached."""
        return all(s.reached for s in self.steps)

    def step(self, name: str) -> StepReport:
        return find_named(self.steps, name, "step")

    def to_wire(self) -> dict[str, object]:
        return {
            "robot": self.robot,
            "scene": self.scene,
            "dt": self.dt,
            "controller": self.mode,
            "reached": self.reached,
            "penetrations": len(self.penetrations),
            "steps": [s.to_wire() for s in self.steps],
            "q_final": _vector(self.q_final),
        }
