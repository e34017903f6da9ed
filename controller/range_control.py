"""Range control of the virtual joints: desired velocity and weight per axis (SPEC Eq. 2a/2b).

Every function takes arrays of shape (n,): the current values ``y``, the allowed ranges
``[lo, hi]`` (±inf for an unbounded end) and the ``margin`` (scalar or (n,)), in the axis'
unit ([m] or [rad]). ``angular`` is a boolean mask of the axes that are angles: those are
measured relative to the range the shortest way round the circle (a value of −3.1 rad against
the range 0.5π ± 0.1 is 1.33 rad *below* the range, not 4.95 rad above it).

Eq. 2a (dead zone ``[lo + m, hi − m]``)::

    ẏ = K (hi − m − y)   if y > hi − m
        K (lo + m − y)   if y < lo + m
        0                otherwise

Eq. 2b (errata version, continuous)::

    w = clip(max(lo + m − y, y − hi + m) / m, 0, 1)

i.e. 0 inside the dead zone, ramping linearly to 1 at the range border, 1 outside. When the
range is narrower than 2m the margin is shrunk to half its width, so the target is the midpoint
(and the dead zone a point); a range of zero width (m = 0) has weight 1 everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .angles import TWO_PI, ControllerInputError, as_vector
from .jit import kernel
from .parameters import COMPLETION_ANGULAR, COMPLETION_LINEAR

_INV_TWO_PI = 1.0 / TWO_PI

#: [m] how far outside its range a linear axis may be and still count as satisfied (the
#: completion tolerance, :mod:`.parameters`).
LINEAR_TOLERANCE = COMPLETION_LINEAR
#: [rad] the same for angular axes.
ANGULAR_TOLERANCE = COMPLETION_ANGULAR


@kernel
def range_terms(
    y: float, lower: float, upper: float, inverse_margin: float, point: bool, gain: float
) -> tuple[float, float]:
    """Eq. 2a and 2b for one axis: ``(ẏ, w)`` at the measured value ``y``.

    ``lower``, ``upper`` the dead zone's ends (``lo + m``, ``hi − m``), ``inverse_margin`` 1/m,
    ``point`` whether m = 0 (weight 1 on and outside the point), ``gain`` K [1/s]. The one copy
    of Eq. 2a/2b: :class:`RangeSpec` and the batched cycle (:mod:`.batch`) call it. Unchecked.
    """
    if y < lower:
        velocity = gain * (lower - y)
        weight = 1.0 if point else (lower - y) * inverse_margin
    elif y > upper:
        velocity = gain * (upper - y)
        weight = 1.0 if point else (y - upper) * inverse_margin
    else:  # the dead zone (a point range's dead zone is the point: weight 1 there)
        return 0.0, (1.0 if point else 0.0)
    return velocity, (1.0 if weight > 1.0 else weight)


@dataclass(frozen=True, eq=False)
class RangeSpec:
    """Checked, precomputed ranges of n axes (build with :func:`range_spec`).

    ``lo``, ``hi`` in the axis' unit; ``margin`` the effective margin (shrunk to half the width
    of narrow ranges); ``lower``, ``upper`` the dead zone's ends; ``angular`` the mask. The
    methods are the control loop's fast path: they do not check their arguments.
    """

    lo: np.ndarray
    hi: np.ndarray
    margin: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    angular: np.ndarray
    _inverse_margin: np.ndarray
    _point: np.ndarray  # axes of margin 0: weight 1 on and outside the border
    _any_point: bool
    _any_wrap: bool
    _wrap_mask: np.ndarray  # 1.0 on angular axes with a finite bound, else 0.0
    _wrap_reference: np.ndarray  # the angle they unwrap near (0 elsewhere)

    def measure(self, y: np.ndarray) -> np.ndarray:
        """``y`` with the angular axes unwrapped to within ±π of the range (a new array).

        The reference is the range's midpoint, or its only finite end.
        """
        if not self._any_wrap:
            return np.array(y, dtype=float)
        # y + 2π k with k = floor((ref + π − y) / 2π) lies in (ref − π, ref + π]
        turns = np.floor((self._wrap_reference + np.pi - y) * _INV_TWO_PI)
        return y + (TWO_PI * self._wrap_mask) * turns

    def terms(self, measured: np.ndarray, gain: np.ndarray | float) -> np.ndarray:
        """Eq. 2a and 2b (:func:`range_terms`) for already :meth:`measure`-d values: an (n, 2)
        array of ``(ẏ, w)``; ``gain`` K [1/s], scalar or (n,)."""
        n = self.lo.shape[0]
        gains = np.broadcast_to(np.asarray(gain, dtype=float), (n,))
        return np.array(
            [
                range_terms(*axis)
                for axis in zip(
                    np.asarray(measured, dtype=float).tolist(),
                    self.lower.tolist(),
                    self.upper.tolist(),
                    self._inverse_margin.tolist(),
                    self._point.tolist(),
                    gains.tolist(),
                    strict=True,
                )
            ]
        ).reshape(n, 2)

    def velocity(self, measured: np.ndarray, gain: np.ndarray | float) -> np.ndarray:
        """Eq. 2a for already :meth:`measure`-d values."""
        return self.terms(measured, gain)[:, 0]

    def weight(self, measured: np.ndarray) -> np.ndarray:
        """Eq. 2b (errata) for already :meth:`measure`-d values."""
        return self.terms(measured, 0.0)[:, 1]


def range_spec(
    lo: np.ndarray,
    hi: np.ndarray,
    margin: np.ndarray | float,
    angular: np.ndarray | None = None,
) -> RangeSpec:
    """Check and precompute ranges; raises :class:`ControllerInputError` on bad input."""
    lo = as_vector("lo", lo)
    n = lo.shape[0]
    hi = as_vector("hi", hi, n)
    margin = as_vector("margin", margin, n)
    if (margin < 0).any() or not np.isfinite(margin).all():
        raise ControllerInputError(f"margin must be finite and >= 0, got {margin.tolist()}")
    if (lo > hi).any():
        bad = [i for i in range(n) if lo[i] > hi[i]]
        raise ControllerInputError(
            f"empty range on axes {bad}: lo must be <= hi, got lo={lo.tolist()} hi={hi.tolist()}"
        )
    if (lo == np.inf).any() or (hi == -np.inf).any():
        raise ControllerInputError("a range may not start at +inf or end at -inf")
    if angular is None:
        angular = np.zeros(n, dtype=bool)
    else:
        angular = np.asarray(angular, dtype=bool)
        if angular.shape != (n,):
            raise ControllerInputError(
                f"angular must be a boolean mask of shape ({n},), got shape {angular.shape}"
            )
    effective = np.minimum(margin, 0.5 * (hi - lo))
    point = effective == 0.0
    inverse = 1.0 / np.where(point, 1.0, effective)
    lo_finite, hi_finite = np.isfinite(lo), np.isfinite(hi)
    reference = np.where(
        lo_finite & hi_finite,
        0.5 * (np.where(lo_finite, lo, 0.0) + np.where(hi_finite, hi, 0.0)),
        np.where(lo_finite, lo, np.where(hi_finite, hi, np.nan)),
    )
    wrap = angular & np.isfinite(reference)
    return RangeSpec(
        lo=lo,
        hi=hi,
        margin=effective,
        lower=lo + effective,
        upper=hi - effective,
        angular=angular,
        _inverse_margin=inverse,
        _point=point,
        _any_point=bool(point.any()),
        _any_wrap=bool(wrap.any()),
        _wrap_mask=wrap.astype(float),
        _wrap_reference=np.where(wrap, reference, 0.0),
    )


def _checked_values(spec: RangeSpec, y: object) -> np.ndarray:
    y = as_vector("y", y, spec.lo.shape[0])
    if not np.isfinite(y).all():
        raise ControllerInputError(f"y must be finite, got {y.tolist()}")
    return spec.measure(y)


def range_velocity(
    y: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    margin: np.ndarray | float,
    gain: np.ndarray | float,
    angular: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 2a: desired velocity ẏ [unit/s] pushing each axis into its dead zone.

    ``gain`` K [1/s] (scalar or (n,)). 0 inside ``[lo + m, hi − m]``; otherwise proportional
    to the distance to the dead zone's nearest end.
    """
    spec = range_spec(lo, hi, margin, angular)
    gain = as_vector("gain", gain, spec.lo.shape[0])
    return spec.velocity(_checked_values(spec, y), gain)


def range_weight(
    y: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    margin: np.ndarray | float,
    angular: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 2b (errata): weight in [0, 1] — 0 in the dead zone, 1 at the border and outside."""
    spec = range_spec(lo, hi, margin, angular)
    return spec.weight(_checked_values(spec, y))


def axis_satisfied(
    y: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    linear_tolerance: float = LINEAR_TOLERANCE,
    angular_tolerance: float = ANGULAR_TOLERANCE,
    angular: np.ndarray | None = None,
) -> np.ndarray:
    """Per axis, whether ``y`` lies in ``[lo − tol, hi + tol]`` (bool (n,)).

    ``linear_tolerance`` [m], ``angular_tolerance`` [rad]; this is a step's completion test.
    """
    if linear_tolerance < 0 or angular_tolerance < 0:
        raise ControllerInputError(
            f"tolerances must be >= 0, got {linear_tolerance} [m] and {angular_tolerance} [rad]"
        )
    spec = range_spec(lo, hi, 0.0, angular)
    measured = _checked_values(spec, y)
    tolerance = np.where(spec.angular, angular_tolerance, linear_tolerance)
    return (measured >= spec.lo - tolerance) & (measured <= spec.hi + tolerance)
