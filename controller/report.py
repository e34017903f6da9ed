"""What an execution reports: per step, reached or why not, final values, hints, rank tests.

All are frozen dataclasses; the service's models (``service/report_answers.py``) serialise them
(the wire format). Times in [s], linear values in [m], angles in [rad],
forces in [N] / [N m], joint values in [rad] (or [m] for prismatic joints).
"""

from __future__ import annotations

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


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Samples of a step: ``times`` (n,) [s], ``q`` (n, nq), ``values`` one (n, 6) per chain."""

    times: np.ndarray
    q: np.ndarray
    values: tuple[np.ndarray, ...]
    chains: tuple[str, ...]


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


@dataclass(frozen=True, slots=True)
class PenetrationReport:
    """Shape ``first`` was inside ``second`` by up to ``depth`` [m], from ``time`` [s]."""

    first: str
    second: str
    depth: float
    time: float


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
