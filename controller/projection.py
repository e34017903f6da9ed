"""The closed-form projection of a command onto the damper rows it violates, compiled.

:func:`closed_projection` is the arithmetic of :func:`.qp.project_fast` (see there for why its
KKT check certifies the projection); it gives up (``certified`` False) wherever daqp has to
solve the QP instead.
"""

from __future__ import annotations

import numpy as np

from .jit import kernel

#: [m/s] / [rad/s] rounding allowed when the closed-form projection's KKT conditions are checked
KKT_TOLERANCE = 1e-12


@kernel
def closed_projection(
    qdot: np.ndarray, G: np.ndarray, h: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, bool]:
    """``(x, certified)``: with A the rows of ``G q̇ <= h`` [m/s] that ``qdot`` [rad/s]
    violates by ``e = A q̇ − h_A > 0``, ``x = q̇ − Aᵀ μ`` with ``(A Aᵀ) μ = e``; certified when
    ``μ >= 0``, the rows of A hold with equality, and every row and the bounds ``lower <= x <=
    upper`` [rad/s] hold (within :data:`KKT_TOLERANCE`)."""
    excess = G @ qdot - h
    violated = np.flatnonzero(excess > 0.0)
    count = violated.shape[0]
    if count == 0:
        return qdot.copy(), False
    rows = G[violated]
    excess = excess[violated]
    if count == 1:  # the common case: one row, μ = e / ‖a‖² (> 0)
        row = rows[0]
        norm = row @ row
        if not norm > 0.0:
            return qdot.copy(), False
        x = qdot - (excess[0] / norm) * row
    else:
        try:
            multipliers = np.linalg.solve(rows @ rows.T, excess)
        except Exception:  # parallel rows: A Aᵀ singular
            return qdot.copy(), False
        if not multipliers.min() >= 0.0:
            return qdot.copy(), False
        x = qdot - multipliers @ rows
        # the solve lost the rows' equality (ill-conditioned)
        if not (np.abs(rows @ x - h[violated]) <= KKT_TOLERANCE * 1e3).all():
            return qdot.copy(), False
    certified = (G @ x <= h + KKT_TOLERANCE).all() and (x >= lower).all() and (x <= upper).all()
    return x, certified
