"""Small numeric helpers of the controller's math: angle wrapping and input checks.

Angles are in [rad] and wrapped to the half-open interval (−π, π].
:class:`ControllerInputError` is what every function of the controller's math raises for an
input of the wrong shape or value (a :class:`~symbolink.controller.errors.ControllerError`, hence a
:class:`symbolink.core.SymbolinkError`).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ControllerError

TWO_PI = 2.0 * math.pi


class ControllerInputError(ControllerError):
    """An argument of the controller's math has the wrong shape, a NaN, or an invalid value."""

    title = "invalid controller input"


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """``angle`` [rad] wrapped to (−π, π] (elementwise; floats stay floats)."""
    if isinstance(angle, float | int):
        return math.pi - (math.pi - angle) % TWO_PI
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), TWO_PI)


def as_vector(name: str, value: object, size: int | None = None) -> np.ndarray:
    """``value`` as a float vector, checked: 1-D, length ``size`` (if given), no NaN.

    Raises :class:`ControllerInputError` naming the argument and the expected shape.
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ControllerInputError(f"{name} must be an array of numbers, got {value!r}") from error
    if array.ndim == 0 and size is not None:
        array = np.full(size, float(array))
    if array.ndim != 1 or (size is not None and array.shape[0] != size):
        expected = f"({size},)" if size is not None else "(n,)"
        raise ControllerInputError(
            f"{name} must have shape {expected}, got shape {array.shape}",
            argument=name,
            expected=expected,
            got=list(array.shape),
        )
    total = float(array.sum())
    if total != total and np.isnan(array).any():  # a NaN sum: a NaN, or inf − inf (allowed)
        raise ControllerInputError(f"{name} must not contain NaN, got {array.tolist()}")
    return array


def as_matrix(name: str, value: object, shape: tuple[int | None, int | None]) -> np.ndarray:
    """``value`` as a finite 2-D float array of ``shape`` (``None`` = any length)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ControllerInputError(f"{name} must be an array of numbers, got {value!r}") from error
    ok = array.ndim == 2 and all(
        want is None or got == want for got, want in zip(array.shape, shape, strict=True)
    )
    if not ok:
        expected = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise ControllerInputError(
            f"{name} must have shape {expected}, got shape {array.shape}",
            argument=name,
            expected=expected,
            got=list(array.shape),
        )
    if not np.isfinite(array).all():
        raise ControllerInputError(f"{name} must be finite (no NaN or inf)")
    return array
