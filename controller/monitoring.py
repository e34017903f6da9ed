"""Move vs keep monitoring of a step's constraints (SPEC §3).

Every unmerged constraint of a step (``ConstraintSet.constraints``) is watched on its own
ranges while the step executes: did it hold at the start, at the end, and throughout?
``move`` constraints are expected to be violated at the start and to hold at the end; ``keep``
constraints to hold throughout. A mismatch is reported as a *hint* event — a sign that the
execution does not run as the plan expects — never as a failure.

A constraint holds when every important axis is inside its position range (± the linear
[m] / angular [rad] tolerance) and, where it has a bounded force range, the measured force is
inside it (± the force tolerance [N] / [N m]).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from symbolink.core import Linkage, LinkageConstraint, Mode

from .parameters import COMPLETION_ANGULAR, COMPLETION_FORCE, COMPLETION_LINEAR
from .range_control import range_spec
from .task import angular_mask

#: What identifies the values a constraint is measured on: (tool, object, linkage).
ChainKey = tuple[str, str, Linkage]


@dataclass(frozen=True, slots=True)
class MonitorEvent:
    """A hint: ``constraint`` (its label) of ``mode`` did not behave as its mode expects.

    ``kind`` is ``"hint"``; ``time`` [s] since the start of the step.
    """

    kind: str
    constraint: str
    mode: Mode | None
    time: float
    message: str


@dataclass(frozen=True, slots=True)
class ConstraintRecord:
    """How one constraint fared during a step (times in [s] since the step's start)."""

    label: str
    mode: Mode | None
    tool: str
    object: str
    held_at_start: bool
    held_at_end: bool
    held_throughout: bool
    first_violation: float | None


def constraint_label(constraint: LinkageConstraint) -> str:
    """A readable name: its sources' labels, or the chain when it has none."""
    if constraint.sources:
        return " + ".join(source.label for source in constraint.sources)
    return f"{constraint.tool}->{constraint.object} ({constraint.linkage.value})"


def constraint_mode(constraint: LinkageConstraint) -> Mode | None:
    """The mode of the constraint's source (``move`` wins if several disagree; None if none)."""
    modes = {source.constraint.mode for source in constraint.sources}
    if not modes:
        return None
    return Mode.MOVE if Mode.MOVE in modes else Mode.KEEP


class _Watch:
    """The running record of one constraint."""

    def __init__(
        self,
        constraint: LinkageConstraint,
        linear_tolerance: float,
        angular_tolerance: float,
        force_tolerance: float,
    ) -> None:
        self.constraint = constraint
        self.key: ChainKey = (constraint.tool, constraint.object, constraint.linkage)
        self.label = constraint_label(constraint)
        self.mode = constraint_mode(constraint)
        angular = angular_mask(constraint.linkage)
        important = constraint.weights > 0
        self.spec = range_spec(constraint.positions[:, 0], constraint.positions[:, 1], 0.0, angular)
        tolerance = np.where(angular, angular_tolerance, linear_tolerance)
        precisions = constraint.completion_precisions
        self.tolerance = np.where(np.isnan(precisions), tolerance, precisions)
        self.important = important
        bounded = np.isfinite(constraint.forces).any(axis=1) & important
        self.force_axes = bounded
        self.force_lo = constraint.forces[:, 0] - force_tolerance
        self.force_hi = constraint.forces[:, 1] + force_tolerance
        self.held_at_start: bool | None = None
        self.held_now = False
        self.first_violation: float | None = None

    def holds(self, values: np.ndarray, forces: np.ndarray | None) -> bool:
        y = self.spec.measure(values)
        inside = (y >= self.spec.lo - self.tolerance) & (y <= self.spec.hi + self.tolerance)
        if not bool((inside | ~self.important).all()):
            return False
        if self.force_axes.any():
            force = np.zeros(6) if forces is None else forces
            ok = (force >= self.force_lo) & (force <= self.force_hi)
            if not bool((ok | ~self.force_axes).all()):
                return False
        return True

    def observe(self, time: float, values: np.ndarray, forces: np.ndarray | None) -> None:
        held = self.holds(values, forces)
        if self.held_at_start is None:
            self.held_at_start = held
        if not held and self.first_violation is None:
            self.first_violation = time
        self.held_now = held


class StepMonitor:
    """Watches a step's constraints; feed it every control cycle with :meth:`observe`."""

    def __init__(
        self,
        constraints: Sequence[LinkageConstraint],
        linear_tolerance: float = COMPLETION_LINEAR,
        angular_tolerance: float = COMPLETION_ANGULAR,
        force_tolerance: float = COMPLETION_FORCE,
    ) -> None:
        self._watches = [
            _Watch(c, linear_tolerance, angular_tolerance, force_tolerance) for c in constraints
        ]

    @property
    def keys(self) -> tuple[ChainKey, ...]:
        """The (tool, object, linkage) triples whose values :meth:`observe` needs."""
        return tuple(dict.fromkeys(w.key for w in self._watches))

    def observe(
        self,
        time: float,
        values: Mapping[ChainKey, np.ndarray],
        forces: Mapping[ChainKey, np.ndarray] | None = None,
    ) -> None:
        """Record one cycle at ``time`` [s]: ``values`` (6,) per key, ``forces`` (6,) per key
        ([N] / [N m] on the virtual joints; a missing key = no force)."""
        for watch in self._watches:
            measured = None if forces is None else forces.get(watch.key)
            watch.observe(time, values[watch.key], measured)

    def finish(self) -> tuple[tuple[ConstraintRecord, ...], tuple[MonitorEvent, ...]]:
        """The records and the hint events (move held at start; keep violated)."""
        records = []
        events = []
        for watch in self._watches:
            started = bool(watch.held_at_start)
            record = ConstraintRecord(
                label=watch.label,
                mode=watch.mode,
                tool=watch.constraint.tool,
                object=watch.constraint.object,
                held_at_start=started,
                held_at_end=watch.held_now,
                held_throughout=watch.first_violation is None and watch.held_at_start is not None,
                first_violation=watch.first_violation,
            )
            records.append(record)
            if watch.mode is Mode.MOVE and started:
                events.append(
                    MonitorEvent(
                        "hint",
                        watch.label,
                        watch.mode,
                        0.0,
                        f"move constraint {watch.label} already held at the start of the step: "
                        "there was nothing to move",
                    )
                )
            if watch.mode is Mode.KEEP and watch.first_violation is not None:
                events.append(
                    MonitorEvent(
                        "hint",
                        watch.label,
                        watch.mode,
                        watch.first_violation,
                        f"keep constraint {watch.label} was violated "
                        + (
                            "at the start of the step"
                            if watch.first_violation == 0.0
                            else f"at t = {watch.first_violation:.3f} s"
                        ),
                    )
                )
        events.sort(key=lambda e: e.time)
        return tuple(records), tuple(events)
