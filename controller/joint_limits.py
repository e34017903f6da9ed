"""Joint-limit avoidance: a repelling joint velocity near the limits (SPEC Eq. 4, errata).

With activation distance ``d`` [rad] and maximum repelling velocity ``h`` [rad/s]::

    q̇_a = + h/d² (q_lo + d − q)²   if q < q_lo + d
          − h/d² (q − q_hi + d)²   if q > q_hi − d
          0                        otherwise

continuous and differentiable over the whole range, 0 up to the activation distance and ``h``
at the limit. Beyond a limit the distance is clamped, so the velocity stays ``h`` (it never
grows without bound). If ``d`` exceeds half the range both terms add up (they cancel at the
middle). An infinite limit (a continuous joint) never activates. The result is meant to be
projected into the task's null space (Eq. 5, :func:`symbolink.controller.solver.solve`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .angles import ControllerInputError, as_vector
from .jit import kernel


@kernel
def joint_limit_term(value: float, lower: float, upper: float, d: float, scale: float) -> float:
    """Eq. 4 for one joint: q̇_a [rad/s] at ``value`` [rad], limits ``lower``, ``upper`` [rad]
    (±inf allowed), activation distance ``d`` [rad] and ``scale`` = h/d² [1/(rad s)].

    The one copy of Eq. 4: :func:`joint_limit_velocity`, :class:`JointLimitAvoidance` and the
    executor's fast path all call it. Unchecked.
    """
    below = lower + d - value  # penetration into the lower band, clamped to [0, d]
    below = 0.0 if below < 0.0 else (d if below > d else below)
    above = value - upper + d
    above = 0.0 if above < 0.0 else (d if above > d else above)
    return scale * (below * below - above * above)


def _terms(q, q_lower, q_upper, d, scale) -> np.ndarray:
    return np.array(
        [
            joint_limit_term(*joint)
            for joint in zip(
                q.tolist(),
                q_lower.tolist(),
                q_upper.tolist(),
                d.tolist(),
                scale.tolist(),
                strict=True,
            )
        ]
    )


def joint_limit_velocity(
    q: np.ndarray,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    activation_distance: np.ndarray | float,
    max_velocity: np.ndarray | float,
) -> np.ndarray:
    """Eq. 4: the repelling velocity q̇_a [rad/s] (nq,) for positions ``q`` [rad] (nq,).

    ``q_lower``, ``q_upper`` [rad] (nq,), ±inf for unlimited joints; ``activation_distance``
    d > 0 [rad] and ``max_velocity`` h >= 0 [rad/s], scalars or (nq,).
    """
    q = as_vector("q", q)
    nq = q.shape[0]
    q_lower = as_vector("q_lower", q_lower, nq)
    q_upper = as_vector("q_upper", q_upper, nq)
    d = as_vector("activation_distance", activation_distance, nq)
    h = as_vector("max_velocity", max_velocity, nq)
    # one test for the common case; the specific message only when something is wrong
    if not (
        math.isfinite(float(q.sum()) + float(d.sum()) + float(h.sum()))
        and d.min() > 0.0
        and h.min() >= 0.0
        and not (q_lower > q_upper).any()
    ):
        _explain(q, q_lower, q_upper, d, h)
    return _terms(q, q_lower, q_upper, d, h / (d * d))


def _explain(q, q_lower, q_upper, d, h) -> None:
    if not np.isfinite(q).all():
        raise ControllerInputError(f"q must be finite, got {q.tolist()}")
    if (d <= 0).any() or not np.isfinite(d).all():
        raise ControllerInputError(
            f"activation_distance must be finite and > 0 [rad], got {d.tolist()}"
        )
    if (h < 0).any() or not np.isfinite(h).all():
        raise ControllerInputError(
            f"max_velocity must be finite and >= 0 [rad/s], got {h.tolist()}"
        )
    raise ControllerInputError(
        f"q_lower must be <= q_upper, got {q_lower.tolist()} and {q_upper.tolist()}"
    )


@dataclass(frozen=True, eq=False)
class JointLimitAvoidance:
    """Eq. 4 with its limits and parameters checked once: the control loop's fast path.

    ``JointLimitAvoidance(q_lower, q_upper, d, h)(q)`` equals
    ``joint_limit_velocity(q, q_lower, q_upper, d, h)`` ([rad], [rad/s]) but only checks ``q``'s
    shape; build it once per robot.
    """

    q_lower: np.ndarray
    q_upper: np.ndarray
    activation_distance: np.ndarray
    max_velocity: np.ndarray
    #: h/d² [1/(rad s)] per joint
    scale: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        q_lower = as_vector("q_lower", self.q_lower)
        nq = q_lower.shape[0]
        # validate everything through the checked function once (at the middle of the range)
        middle = np.where(np.isfinite(q_lower), q_lower, 0.0)
        joint_limit_velocity(middle, q_lower, self.q_upper, self.activation_distance, 0.0)
        joint_limit_velocity(middle, q_lower, self.q_upper, 1.0, self.max_velocity)
        d = as_vector("activation_distance", self.activation_distance, nq)
        h = as_vector("max_velocity", self.max_velocity, nq)
        object.__setattr__(self, "q_lower", q_lower)
        object.__setattr__(self, "q_upper", as_vector("q_upper", self.q_upper, nq))
        object.__setattr__(self, "activation_distance", d)
        object.__setattr__(self, "max_velocity", h)
        object.__setattr__(self, "scale", h / (d * d))

    def __call__(self, q: np.ndarray) -> np.ndarray:
        """q̇_a [rad/s] (nq,) at ``q`` [rad] (nq,)."""
        q = np.asarray(q, dtype=float)
        if q.shape != self.q_lower.shape:
            raise ControllerInputError(
                f"q must have shape {self.q_lower.shape}, got shape {q.shape}"
            )
        return _terms(q, self.q_lower, self.q_upper, self.activation_distance, self.scale)


def scale_to_velocity_limits(qdot: np.ndarray, v_max: np.ndarray | float) -> np.ndarray:
    """``qdot`` [rad/s] scaled as a whole so that no ``|q̇_i|`` exceeds ``v_max_i`` (> 0).

    The direction is kept; a ``qdot`` already within the limits is returned unchanged (a copy).
    """
    qdot = as_vector("qdot", qdot)
    v_max = as_vector("v_max", v_max, qdot.shape[0])
    if not qdot.size:
        return qdot.copy()
    if not v_max.min() > 0:
        raise ControllerInputError(f"v_max must be > 0 [rad/s], got {v_max.tolist()}")
    if not np.isfinite(qdot).all():
        raise ControllerInputError(f"qdot must be finite, got {qdot.tolist()}")
    return scaled_into_velocity_limits(qdot.copy(), 1.0 / v_max)


def clamp_to_position_limits(
    q: np.ndarray,
    qdot: np.ndarray,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    dt: float,
) -> np.ndarray:
    """``qdot`` [rad/s] clipped per joint so that ``q + q̇ dt`` stays in ``[q_lower, q_upper]``.

    A joint never crosses a limit: it may reach it exactly, and a joint already outside may only
    move back towards the range (its outward velocity is set to 0). ``dt`` [s] > 0. Joints away
    from their limits keep their velocity (so the task direction changes only when a limit is
    about to be hit).
    """
    q = as_vector("q", q)
    nq = q.shape[0]
    qdot = as_vector("qdot", qdot, nq)
    q_lower = as_vector("q_lower", q_lower, nq)
    q_upper = as_vector("q_upper", q_upper, nq)
    if not (dt > 0 and math.isfinite(dt)):
        raise ControllerInputError(f"dt must be finite and > 0 [s], got {dt!r}")
    if not math.isfinite(float(q.sum()) + float(qdot.sum())):
        raise ControllerInputError("q and qdot must be finite")
    if (q_lower > q_upper).any():
        raise ControllerInputError("q_lower must be <= q_upper on every joint")
    return clamped_into_position_limits(q, qdot.copy(), q_lower, q_upper, 1.0 / dt)


@kernel
def scaled_into_velocity_limits(qdot: np.ndarray, inverse_v_max: np.ndarray) -> np.ndarray:
    """``qdot`` [rad/s] scaled as a whole (in place; returned) so that no ``|q̇_i|`` exceeds
    1/``inverse_v_max_i``: the one copy of the scaling, unchecked (the compiled cycle's)."""
    ratio = 0.0
    for j in range(qdot.shape[0]):
        ratio = max(ratio, abs(qdot[j]) * inverse_v_max[j])
    if ratio > 1.0:
        qdot /= ratio
    return qdot


@kernel
def clamped_into_position_limits(
    q: np.ndarray, qdot: np.ndarray, q_lower: np.ndarray, q_upper: np.ndarray, inverse_dt: float
) -> np.ndarray:
    """``qdot`` [rad/s] clipped per joint (in place; returned) so that ``q + q̇ / inverse_dt``
    stays within [``q_lower``, ``q_upper``] [rad], outward motion of a joint already outside
    set to 0: the one copy of the clamp, unchecked (the compiled cycle's)."""
    for j in range(q.shape[0]):
        lowest = min((q_lower[j] - q[j]) * inverse_dt, 0.0)
        highest = max((q_upper[j] - q[j]) * inverse_dt, 0.0)
        qdot[j] = min(max(qdot[j], lowest), highest)
    return qdot
