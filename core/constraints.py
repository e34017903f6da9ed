"""Constraints at the two levels of the paper: virtual-linkage numbers (this module) and
symbolic triples (:mod:`.symbolic_constraints`, re-exported here)."""

from __future__ import annotations

import operator
from dataclasses import dataclass

import numpy as np

from .errors import ConstraintError
from .linkage import Linkage
from .ranges import INF, Range
from .symbolic_constraints import (
    MAX_PRIORITY,
    AxisRule,
    ConstraintSource,
    Mode,
    Relation,
    RuleKind,
    SymbolicConstraint,
)

__all__ = [
    "MAX_PRIORITY",
    "AxisConflict",
    "AxisRule",
    "ConstraintSource",
    "LinkageConstraint",
    "Mode",
    "Relation",
    "RuleKind",
    "SymbolicConstraint",
]


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


#: Six unstated per-axis options (read-only, shared): the controller's defaults everywhere.
_UNSTATED = _frozen(np.full(6, np.nan))
#: No hard axis (read-only, shared).
_ZEROS = _frozen(np.zeros(6))
_ZERO_ONE = frozenset({0.0, 1.0})


def _per_axis(name: str, values: object, *, positive: bool) -> np.ndarray:
    """Six optional numbers (NaN or None = the controller's default) as a read-only array;
    stated values must be finite and >= 0 (> 0 when ``positive``)."""
    if values is None:
        return _UNSTATED
    try:
        if isinstance(values, np.ndarray) and values.dtype.kind == "f":
            array = np.array(values, dtype=float)
        else:
            array = np.array([np.nan if v is None else v for v in values], dtype=float)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise ConstraintError(f"{name} must be six numbers or nulls, got {values!r}") from None
    if array.shape != (6,):
        raise ConstraintError(f"{name} must be six numbers or nulls, got {values!r}")
    stated = array[~np.isnan(array)]
    if stated.size == 0:
        return _UNSTATED
    if not np.isfinite(stated).all() or (stated < 0).any():
        raise ConstraintError(f"{name} must be six finite numbers >= 0 or nulls, got {values!r}")
    if positive and (stated == 0).any():
        raise ConstraintError(f"{name} must be > 0 where stated, got {values!r}")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class LinkageConstraint:
    """Eq. 1 of the paper on one tool/object chain: ``(positions, forces, weights)``.

    * ``positions``: shape (6, 2), ``[lo, hi]`` per axis in [m] or [rad]; ±inf = unbounded.
    * ``forces``: shape (6, 2), ``[lo, hi]`` per axis in [N] (linear) or [N m] (angular).
    * ``weights``: shape (6,), 1 where the axis matters now, 0 where it is free.
    * ``priority``: hierarchy level, 0 = highest.
    * ``hard``: shape (6,), 1 where the position range is a hard inequality in the controller's
      QP mode (the plan's ``(hard ...)``; only on weighted axes), else 0 (default: all 0).
    * ``completion_precisions``: shape (6,), per axis how far outside its position range the
      axis may be and still count as reached ([m] or [rad], from the rules'
      ``completion_precision``); NaN = the controller's default completion tolerance.
    * ``control_gains``: shape (6,), per axis K_p [1/s] of Eq. 2a (from the rules'
      ``control_gain``); NaN = the controller's default gain.

    Axis order is ``linkage.axes``. Arrays are read-only.
    """

    linkage: Linkage
    tool: str
    object: str
    positions: np.ndarray
    forces: np.ndarray
    weights: np.ndarray
    sources: tuple[ConstraintSource, ...] = ()
    priority: int = 0
    hard: np.ndarray | None = None
    completion_precisions: np.ndarray | None = None
    control_gains: np.ndarray | None = None

    def __post_init__(self) -> None:
        positions = _frozen(self.positions)
        forces = _frozen(self.forces)
        weights = _frozen(self.weights)
        hard = _ZEROS if self.hard is None else _frozen(self.hard)
        # six values each: Python sets and comparisons cost less than numpy's per-call overhead
        if hard.shape != (6,) or not _ZERO_ONE.issuperset(hard.tolist()):
            raise ConstraintError(f"hard must be six 0/1 values, got {hard.tolist()}")
        if weights.shape == (6,) and any(map(operator.gt, hard.tolist(), weights.tolist())):
            raise ConstraintError("hard axes must be weighted (weight 1)")
        object.__setattr__(self, "hard", hard)
        if positions.shape != (6, 2) or forces.shape != (6, 2):
            raise ConstraintError(
                f"positions and forces must have shape (6, 2), got {positions.shape} and "
                f"{forces.shape}"
            )
        if weights.shape != (6,) or not _ZERO_ONE.issuperset(weights.tolist()):
            raise ConstraintError(f"weights must be six 0/1 values, got {weights.tolist()}")
        if np.isnan(positions).any() or np.isnan(forces).any():
            raise ConstraintError("positions and forces must not contain NaN")
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "forces", forces)
        object.__setattr__(self, "weights", weights)
        object.__setattr__(
            self,
            "completion_precisions",
            _per_axis("completion_precisions", self.completion_precisions, positive=False),
        )
        object.__setattr__(
            self, "control_gains", _per_axis("control_gains", self.control_gains, positive=True)
        )

    # -- construction -------------------------------------------------------------------------
    def with_source(self, source: ConstraintSource, priority: int) -> LinkageConstraint:
        """The same ranges, weights and options with ``source`` as the only source and at
        ``priority``; the read-only arrays are shared (they were checked when made)."""
        copy = object.__new__(LinkageConstraint)
        fields = copy.__dict__
        fields.update(self.__dict__)
        fields["sources"], fields["priority"] = (source,), priority
        return copy

    @classmethod
    def free(cls, linkage: Linkage, tool: str, object: str, priority: int = 0) -> LinkageConstraint:
        """A constraint that constrains nothing (all axes free, weight 0)."""
        unbounded = np.tile([-INF, INF], (6, 1))
        return cls(linkage, tool, object, unbounded, unbounded, np.zeros(6), (), priority)

    # -- views --------------------------------------------------------------------------------
    @property
    def axes(self) -> tuple[str, ...]:
        return self.linkage.axes

    @property
    def chain(self) -> tuple[str, str]:
        """The pair of frames this constraint spans: ``(tool, object)``."""
        return (self.tool, self.object)

    def position_range(self, axis: int | str) -> Range:
        i = self._index(axis)
        return Range(float(self.positions[i, 0]), float(self.positions[i, 1]))

    def force_range(self, axis: int | str) -> Range:
        i = self._index(axis)
        return Range(float(self.forces[i, 0]), float(self.forces[i, 1]))

    def is_weighted(self, axis: int | str) -> bool:
        return bool(self.weights[self._index(axis)])

    @property
    def has_force(self) -> bool:
        """Whether any axis carries a bounded force range."""
        return bool(np.isfinite(self.forces).any())

    def _index(self, axis: int | str) -> int:
        if isinstance(axis, int):
            return axis
        try:
            return self.linkage.axes.index(axis)
        except ValueError:
            raise ConstraintError(
                f"axis {axis!r} is not on the {self.linkage.value} linkage; "
                f"its axes are {', '.join(self.linkage.axes)}"
            ) from None

    # -- reasoning (SPEC Eq. 6 and merge) -----------------------------------------------------
    def conflicts_with(self, other: LinkageConstraint) -> tuple[AxisConflict, ...]:
        """Axes where Eq. 6 fails: both weighted and their position (or force) ranges disjoint.

        Only meaningful on the same chain; constraints on different chains never conflict here
        (their interaction is the controller's rank test, SPEC Eq. 7).
        """
        if self.chain != other.chain or self.linkage is not other.linkage:
            return ()
        conflicts = []
        for i, axis in enumerate(self.axes):
            if not (self.weights[i] and other.weights[i]):
                continue
            for what, mine, theirs in (
                ("position", self.position_range(i), other.position_range(i)),
                ("force", self.force_range(i), other.force_range(i)),
            ):
                if mine.intersect(theirs).is_empty:
                    conflicts.append(
                        AxisConflict(axis, what, mine, theirs, self.sources, other.sources)
                    )
        return tuple(conflicts)

    def compatible_with(self, other: LinkageConstraint) -> bool:
        """SPEC Eq. 6 on every axis."""
        return not self.conflicts_with(other)

    def merged_with(self, other: LinkageConstraint) -> LinkageConstraint:
        """Intersect position and force ranges; an axis is important if either input's is.

        Raises :class:`ConstraintError` when the two are on different chains or conflict; call
        :meth:`conflicts_with` first to report conflicts instead.
        """
        if self.chain != other.chain or self.linkage is not other.linkage:
            raise ConstraintError(
                "cannot merge constraints on different chains: "
                f"{self.tool}->{self.object} ({self.linkage.value}) and "
                f"{other.tool}->{other.object} ({other.linkage.value})"
            )
        conflicts = self.conflicts_with(other)
        if conflicts:
            raise ConstraintError(
                "cannot merge conflicting constraints: " + "; ".join(str(c) for c in conflicts)
            )
        positions = np.column_stack(
            (
                np.maximum(self.positions[:, 0], other.positions[:, 0]),
                np.minimum(self.positions[:, 1], other.positions[:, 1]),
            )
        )
        forces = np.column_stack(
            (
                np.maximum(self.forces[:, 0], other.forces[:, 0]),
                np.minimum(self.forces[:, 1], other.forces[:, 1]),
            )
        )
        # A free (weight-0) axis contributes no range: keep the weighted side's bounds only.
        for i in range(6):
            if not self.weights[i]:
                positions[i] = other.positions[i]
                forces[i] = other.forces[i]
            elif not other.weights[i]:
                positions[i] = self.positions[i]
                forces[i] = self.forces[i]
        weights = np.maximum(self.weights, other.weights)
        # the stricter completion precision and the faster gain of the two (NaN: not stated)
        precisions = np.fmin(self.completion_precisions, other.completion_precisions)
        gains = np.fmax(self.control_gains, other.control_gains)
        return LinkageConstraint(
            self.linkage,
            self.tool,
            self.object,
            positions,
            forces,
            weights,
            self.sources + other.sources,
            min(self.priority, other.priority),
            np.maximum(self.hard, other.hard),
            completion_precisions=precisions,
            control_gains=gains,
        )

    def __repr__(self) -> str:
        ranges = ", ".join(
            f"{a}={self.position_range(i)}" for i, a in enumerate(self.axes) if self.weights[i]
        )
        return f"LinkageConstraint({self.linkage.value} {self.tool}->{self.object}: {ranges})"


@dataclass(frozen=True, slots=True)
class AxisConflict:
    """Eq. 6 failed on ``axis``: both constraints weight it and their ranges do not meet."""

    axis: str
    what: str  # "position" or "force"
    first: Range
    second: Range
    first_sources: tuple[ConstraintSource, ...]
    second_sources: tuple[ConstraintSource, ...]

    def __str__(self) -> str:
        a = ", ".join(s.label for s in self.first_sources) or "?"
        b = ", ".join(s.label for s in self.second_sources) or "?"
        return f"{self.what} of axis {self.axis!r}: {a} wants {self.first}, {b} wants {self.second}"
