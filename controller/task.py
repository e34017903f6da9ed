"""One virtual-linkage chain as a controller task: values, Jacobian, desired velocity, weights.

A :class:`ChainTask` is built once per chain from a :class:`symbolink.core.LinkageConstraint`
and evaluated at every control step::

    task = ChainTask.from_constraint(chain, gain=4.0)
    R_O_T, p_O_T = relative_pose(R_W_O, p_W_O, R_W_T, p_W_T)
    J_rel = relative_jacobian(R_W_O, p_W_O, J_O, p_W_T, J_T)      # (6, nq), .relative_motion
    state = task.evaluate(R_O_T, p_O_T, J_rel, measured_force=phi)  # phi: see force section
    level = state.level                                            # a solver.TaskLevel

``relative_jacobian`` (:mod:`.relative_motion`) maps q̇ to the twist of the tool frame T
relative to the object frame O, expressed in O.

Force (Eq. 3)
    On an axis with a bounded force range the controller offsets the position:
    ``Δy = K_F (F_desired − F_measured)``, see :func:`force_offset`. ``F_desired`` is the point
    nearest to the measurement of the force range *shrunk by a force margin* ``m_F`` (1 N or
    1 N m by default, at most half the range's width), so a force outside the range is driven
    to a point ``m_F`` inside it — it enters the range in finite time instead of creeping up to
    its end — and Δy = 0 once the force is within ``m_F`` of the range's inside. The measured
    generalised force on the virtual joints is what the tool exerts on its environment along
    each axis (positive = pushing towards larger values of the axis); get it from a wrench with
    :func:`symbolink.controller.linkage.linkage_forces`.

    The position range has priority (SPEC §6): while y is inside its *allowed* range
    ``[lo, hi]`` — not only the dead zone — :meth:`ChainTask.evaluate` replaces Eq. 2a on the
    axis by ``ẏ = K_p · Δy_c``, with ``Δy_c`` the offset clipped so that ``y + Δy_c`` stays in
    ``[lo, hi]``. The offset therefore acts until the force is reached or the range's border
    is reached, where the axis stops; outside the range only Eq. 2a acts (back into the dead
    zone). Inside the range with the force reached (Δy = 0) the axis holds its position. While
    an offset acts the axis' weight rises (ramping to 1 when ``|Δy_c| ≥ m``), so the null space
    cannot absorb the pressing motion. With no measurement (``measured_force=None``) the tool
    is taken to exert no force (free motion).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from symbolink.core import LINEAR_AXES, Linkage, LinkageConstraint

from .angles import ControllerInputError, as_matrix, as_vector
from .linkage import linkage_values_and_jacobian
from .parameters import COMPLETION_FORCE, GAIN, MARGIN_ANGULAR, MARGIN_LINEAR
from .parameters import FORCE_MARGIN as DEFAULT_FORCE_MARGIN
from .range_control import ANGULAR_TOLERANCE, LINEAR_TOLERANCE, RangeSpec, range_spec
from .solver import TaskLevel
from .task_force import force_offset as force_offset  # re-exported (Eq. 3)
from .task_force import force_targets, force_terms

#: [N] (linear axes) or [N m] (angular axes): how far outside its force range a measured force
#: may be and still count as satisfied.
FORCE_TOLERANCE = COMPLETION_FORCE
#: [N] / [N m]: how far inside its force range Eq. 3 aims (at most half the range's width).
FORCE_MARGIN = DEFAULT_FORCE_MARGIN


class ChainState(NamedTuple):
    """One evaluation of a chain (all arrays over the six axes of ``linkage.axes``).

    * ``values`` y [m]/[rad]; ``jacobian`` dy/dq (6, nq);
    * ``velocity`` desired ẏ [m/s]/[rad/s] (Eq. 2a, plus the force offset term);
    * ``weights`` in [0, 1] (Eq. 2b, raised on active force axes, times importance);
    * ``satisfied`` bool: position within range (± tolerance) and force within range
      (± :data:`FORCE_TOLERANCE`); always True on an axis of importance 0;
    * ``offset`` Δy of Eq. 3 actually applied (clipped to the position range), 0 where no force
      acts.
    """

    values: np.ndarray
    jacobian: np.ndarray
    velocity: np.ndarray
    weights: np.ndarray
    satisfied: np.ndarray
    offset: np.ndarray

    @property
    def complete(self) -> bool:
        """Whether every important axis is satisfied (the step's completion test)."""
        return bool(self.satisfied.all())

    @property
    def level(self) -> TaskLevel:
        """This chain's rows as a :class:`~symbolink.controller.solver.TaskLevel`."""
        return TaskLevel(self.jacobian, self.velocity, self.weights)


def angular_mask(linkage: Linkage) -> np.ndarray:
    """Boolean (6,): which axes of ``linkage`` are angles [rad] (the rest are lengths [m])."""
    return np.array([axis not in LINEAR_AXES for axis in Linkage(linkage).axes])


@dataclass(frozen=True, eq=False)
class ChainTask:
    """A chain's ranges and gains, ready to be evaluated every control step.

    ``gain`` K_p [1/s] (6,), ``margin`` [m]/[rad] (6,), ``gain_force`` K_F (6,) [m/N] or
    [rad/(N m)]; ``importance`` the constraint's 0/1 weights; ``force_margin`` m_F [N]/[N m] of
    Eq. 3 (module docstring). Build with :meth:`from_constraint`.
    """

    linkage: Linkage
    spec: RangeSpec
    importance: np.ndarray
    force_lo: np.ndarray
    force_hi: np.ndarray
    gain: np.ndarray
    gain_force: np.ndarray
    linear_tolerance: float = LINEAR_TOLERANCE
    angular_tolerance: float = ANGULAR_TOLERANCE
    force_tolerance: float = FORCE_TOLERANCE
    force_margin: float = FORCE_MARGIN
    #: (6,) per-axis completion precisions [m]/[rad] that replace the linear/angular
    #: tolerance where stated (NaN or None: not stated), see :attr:`completion_tolerance`
    precisions: np.ndarray | None = None
    # precomputed for the control loop
    completion_tolerance: np.ndarray = field(init=False, repr=False)
    _satisfied_lo: np.ndarray = field(init=False, repr=False)
    _satisfied_hi: np.ndarray = field(init=False, repr=False)
    _unimportant: np.ndarray = field(init=False, repr=False)
    _force_active: bool = field(init=False, repr=False)
    force_ignored: np.ndarray = field(init=False, repr=False)
    force_target_lo: np.ndarray = field(init=False, repr=False)
    force_target_hi: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        spec = self.spec
        tolerance = np.where(spec.angular, self.angular_tolerance, self.linear_tolerance)
        if self.precisions is not None:
            tolerance = np.where(np.isnan(self.precisions), tolerance, self.precisions)
        object.__setattr__(self, "completion_tolerance", tolerance)
        bounded = np.isfinite(self.force_lo) | np.isfinite(self.force_hi)
        ignored = ~bounded | (self.gain_force <= 0) | (self.importance <= 0)
        object.__setattr__(self, "_satisfied_lo", spec.lo - tolerance)
        object.__setattr__(self, "_satisfied_hi", spec.hi + tolerance)
        object.__setattr__(self, "_unimportant", self.importance <= 0)
        object.__setattr__(self, "_force_active", not bool(ignored.all()))
        object.__setattr__(self, "force_ignored", ignored)
        target_lo, target_hi = force_targets(self.force_lo, self.force_hi, self.force_margin)
        object.__setattr__(self, "force_target_lo", target_lo)
        object.__setattr__(self, "force_target_hi", target_hi)

    @classmethod
    def from_constraint(
        cls,
        constraint: LinkageConstraint,
        gain: np.ndarray | float = GAIN,
        margin_linear: float = MARGIN_LINEAR,
        margin_angular: float = MARGIN_ANGULAR,
        gain_force: np.ndarray | float = 0.0,
        linear_tolerance: float = LINEAR_TOLERANCE,
        angular_tolerance: float = ANGULAR_TOLERANCE,
        force_tolerance: float = FORCE_TOLERANCE,
        force_margin: float = FORCE_MARGIN,
    ) -> ChainTask:
        """The task of ``constraint``; ``gain`` K_p [1/s], margins [m] and [rad] (Eq. 2a/2b).

        ``gain_force`` K_F (Eq. 3) defaults to 0 (force ranges ignored); ``force_margin`` m_F
        [N]/[N m] is how far inside its force range Eq. 3 aims; tolerances are those of the
        completion test ([m], [rad], and [N] or [N m]). Where the constraint states a
        ``control_gains`` or ``completion_precisions`` value for an axis (its rules' ontology
        values), it replaces ``gain`` or the tolerance on that axis.
        """
        if not isinstance(constraint, LinkageConstraint):
            raise ControllerInputError(
                f"constraint must be a LinkageConstraint, got {type(constraint).__name__}"
            )
        angular = angular_mask(constraint.linkage)
        if margin_linear < 0 or margin_angular < 0:
            raise ControllerInputError(
                f"margins must be >= 0, got {margin_linear} [m] and {margin_angular} [rad]"
            )
        margin = np.where(angular, margin_angular, margin_linear)
        spec = range_spec(constraint.positions[:, 0], constraint.positions[:, 1], margin, angular)
        gain = as_vector("gain", gain, 6)
        stated_gains = constraint.control_gains
        gain = np.where(np.isnan(stated_gains), gain, stated_gains)
        gain_force = as_vector("gain_force", gain_force, 6)
        _check_gains_and_tolerances(
            gain, gain_force, (linear_tolerance, angular_tolerance, force_tolerance), force_margin
        )
        return cls(
            linkage=constraint.linkage,
            spec=spec,
            importance=np.array(constraint.weights, dtype=float),
            force_lo=np.array(constraint.forces[:, 0]),
            force_hi=np.array(constraint.forces[:, 1]),
            gain=gain,
            gain_force=gain_force,
            linear_tolerance=float(linear_tolerance),
            angular_tolerance=float(angular_tolerance),
            force_tolerance=float(force_tolerance),
            force_margin=float(force_margin),
            precisions=np.array(constraint.completion_precisions),
        )

    @property
    def has_force(self) -> bool:
        """Whether some important axis has a bounded force range and a force gain."""
        return self._force_active

    def evaluate(
        self,
        rotation: np.ndarray,
        translation: np.ndarray,
        relative_jacobian: np.ndarray,
        measured_force: np.ndarray | None = None,
    ) -> ChainState:
        """The chain's state at ``R_O_T`` (3, 3), ``p_O_T`` [m] (3,) and ``J_rel`` (6, nq).

        ``relative_jacobian`` maps q̇ to the twist of T relative to O expressed in O (module
        docstring). ``measured_force`` (6,) along the virtual joints; None = no contact.
        """
        values, linkage_jac = linkage_values_and_jacobian(self.linkage, rotation, translation)
        if not (
            isinstance(relative_jacobian, np.ndarray)
            and relative_jacobian.ndim == 2
            and relative_jacobian.shape[0] == 6
        ):
            relative_jacobian = as_matrix("relative_jacobian", relative_jacobian, (6, None))
        spec = self.spec
        measured = spec.measure(values)
        velocity = spec.velocity(measured, self.gain)
        weights = spec.weight(measured)
        satisfied = (measured >= self._satisfied_lo) & (measured <= self._satisfied_hi)
        offset = np.zeros(6)
        if self._force_active:
            velocity, weights, satisfied, offset = force_terms(
                self, measured, velocity, weights, satisfied, measured_force
            )
        return ChainState(
            values=values,
            jacobian=linkage_jac @ relative_jacobian,
            velocity=velocity * self.importance,
            weights=weights * self.importance,
            satisfied=satisfied | self._unimportant,
            offset=offset,
        )


def _check_gains_and_tolerances(
    gain: np.ndarray, gain_force: np.ndarray, tolerances: tuple[float, ...], force_margin: float
) -> None:
    """Refuse a negative or non-finite gain K_p [1/s] or K_F, a negative completion tolerance
    or a force margin [N] / [N m] that is negative or not finite."""
    if (gain < 0).any() or not np.isfinite(gain).all():
        raise ControllerInputError(f"gain must be finite and >= 0 [1/s], got {gain.tolist()}")
    if (gain_force < 0).any() or not np.isfinite(gain_force).all():
        raise ControllerInputError(f"gain_force must be finite and >= 0, got {gain_force.tolist()}")
    if min(tolerances) < 0:
        raise ControllerInputError("tolerances must be >= 0")
    if not (force_margin >= 0 and np.isfinite(force_margin)):
        raise ControllerInputError(
            f"force_margin must be finite and >= 0 [N] / [N m], got {force_margin!r}"
        )
