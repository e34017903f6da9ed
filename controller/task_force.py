"""Eq. 3, the force term of a chain task: offsets of the position from the measured force.

See :mod:`.task` ("Force (Eq. 3)") for the convention and the priority of the position range.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from symbolink.core import LinkageConstraint

from .angles import ControllerInputError, as_vector
from .parameters import FORCE_MARGIN

if TYPE_CHECKING:
    from .task import ChainTask


def force_offset_raw(
    measured: np.ndarray, lo: np.ndarray, hi: np.ndarray, gain: np.ndarray
) -> np.ndarray:
    """``K_F (F_desired − F_measured)`` [m]/[rad] (6,), ``F_desired`` the measurement clipped to
    ``[lo, hi]`` [N]/[N m] (the shrunk force range), unchecked."""
    desired = np.minimum(np.maximum(measured, lo), hi)
    return gain * (desired - measured)


def force_targets(
    lo: np.ndarray, hi: np.ndarray, margin: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray]:
    """The force range ``[lo, hi]`` shrunk by ``margin`` at its finite ends (to its midpoint at
    most): the range Eq. 3 aims into."""
    margin = np.minimum(
        margin, np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (hi - lo), np.inf)
    )
    return lo + margin, hi - margin


def force_offset(
    measured_force: np.ndarray,
    constraint: LinkageConstraint,
    gain_force: np.ndarray | float,
    force_margin: np.ndarray | float = FORCE_MARGIN,
) -> np.ndarray:
    """Eq. 3: ``Δy = K_F (F_desired − F_measured)`` (6,) [m] or [rad].

    ``measured_force`` (6,) [N]/[N m] along the virtual joints (see the module docstring for the
    sign); ``F_desired`` is the point nearest to the measurement of each axis' force range
    shrunk by ``force_margin`` m_F >= 0 [N]/[N m] (at most to the range's midpoint), so Δy = 0
    within m_F of the range's inside and on axes with an unbounded force range. ``gain_force``
    K_F >= 0 [m/N] on linear, [rad/(N m)] on angular axes (scalar or (6,)). Axes of importance 0
    get 0.
    """
    if not isinstance(constraint, LinkageConstraint):
        raise ControllerInputError(
            f"constraint must be a LinkageConstraint, got {type(constraint).__name__}"
        )
    measured = as_vector("measured_force", measured_force, 6)
    gain = as_vector("gain_force", gain_force, 6)
    if (gain < 0).any() or not np.isfinite(gain).all():
        raise ControllerInputError(f"gain_force must be finite and >= 0, got {gain.tolist()}")
    if not np.isfinite(measured).all():
        raise ControllerInputError("measured_force must be finite")
    margin = as_vector("force_margin", force_margin, 6)
    if (margin < 0).any() or not np.isfinite(margin).all():
        raise ControllerInputError(f"force_margin must be finite and >= 0, got {margin.tolist()}")
    lo, hi = force_targets(constraint.forces[:, 0], constraint.forces[:, 1], margin)
    return force_offset_raw(measured, lo, hi, gain) * constraint.weights


def force_terms(
    task: ChainTask,
    measured: np.ndarray,
    velocity: np.ndarray,
    weights: np.ndarray,
    satisfied: np.ndarray,
    measured_force: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 3 on the force axes of ``task``: ``(velocity, weights, satisfied, offset)`` with the
    force offset applied where y is inside its allowed range, and the force completion test."""
    offset = np.zeros(6)
    if measured_force is None:
        force = offset.copy()
    else:
        force = as_vector("measured_force", measured_force, 6)
        if not np.isfinite(force).all():
            raise ControllerInputError("measured_force must be finite")
    raw = force_offset_raw(force, task.force_target_lo, task.force_target_hi, task.gain_force)
    # Eq. 3 rules the force axes while they are inside their allowed position range
    # (not only the dead zone): the offset, clipped to the range, replaces Eq. 2a there
    spec = task.spec
    lo, hi = spec.lo, spec.hi
    inside = (measured >= lo) & (measured <= hi) & ~task.force_ignored
    if inside.any():
        offset = np.where(inside, np.minimum(np.maximum(measured + raw, lo), hi) - measured, 0.0)
        velocity = np.where(inside, task.gain * offset, velocity)
        margin = spec.margin
        ramp = np.where(
            margin > 0,
            np.abs(offset) / np.where(margin > 0, margin, 1.0),
            (offset != 0).astype(float),
        )
        weights = np.maximum(weights, np.minimum(ramp, 1.0))
    force_ok = (force >= task.force_lo - task.force_tolerance) & (
        force <= task.force_hi + task.force_tolerance
    )
    return velocity, weights, satisfied & (force_ok | task.force_ignored), offset
