"""One damped priority level through the smaller Gram matrix: the control loop's solve.

:func:`solve_rows` gives the same joint velocity as :func:`.solver.solve` for a single level
with damping λ > 0, with the same damping floor (:mod:`.spectral`), from the weighted rows
directly and without input checks. Its arithmetic is one compiled kernel
(:func:`single_level`, :mod:`.jit`), which the dead-zone cycle's kernel
(:mod:`.dls_kernel`) calls as well.
"""

from __future__ import annotations

import math

import numpy as np

from .jit import kernel
from .spectral import BLOCK_RATIO, RELATIVE_DAMPING_SQ, RELATIVE_TAPER, keep


@kernel
def _row_products(a: np.ndarray) -> np.ndarray:
    """``A Aᵀ`` (n, n) of ``a`` A (n, k), symmetric by construction."""
    n, k = a.shape
    gram = np.empty((n, n))
    for i in range(n):
        for j in range(i + 1):
            total = 0.0
            for c in range(k):
                total += a[i, c] * a[j, c]
            gram[i, j] = gram[j, i] = total
    return gram


@kernel
def _gram(rows: np.ndarray, small: bool) -> np.ndarray:
    """``A Aᵀ`` (m, m) if ``small`` else ``Aᵀ A`` (nq, nq) of ``rows`` A (m, nq)."""
    return _row_products(rows) if small else _row_products(rows.T)


@kernel
def single_level(
    rows: np.ndarray,
    target: np.ndarray,
    damping: float,
    secondary: np.ndarray,
    with_secondary: bool,
) -> np.ndarray:
    """:func:`solve_rows` compiled: ``secondary`` is used only when ``with_secondary``."""
    m, nq = rows.shape
    if m == 0:
        return secondary.copy() if with_secondary else np.zeros(nq)
    damping_sq = damping * damping
    small = m <= nq
    gram = _gram(rows, small)
    size = gram.shape[0]
    # the floors (module docstring of .solver, "Damping floor"): ‖A‖_F² is either Gram's trace
    squared_norm = 0.0
    for i in range(size):
        squared_norm += gram[i, i]
    floor_sq = RELATIVE_DAMPING_SQ * squared_norm
    solve_sq = floor_sq if floor_sq > damping_sq else damping_sq
    if not with_secondary:
        for i in range(size):
            gram[i, i] += solve_sq
        if small:
            return np.linalg.solve(gram, target) @ rows
        return np.linalg.solve(gram, target @ rows)
    taper_sq = RELATIVE_TAPER * RELATIVE_TAPER * squared_norm
    taper = math.sqrt(taper_sq) if taper_sq > damping_sq else damping
    eigenvalues, vectors = np.linalg.eigh(gram)
    if not small:
        kept = keep(eigenvalues, taper)
        coordinates = ((target @ rows) @ vectors) / (eigenvalues + solve_sq)
        coordinates += kept * (secondary @ vectors)
        return vectors @ coordinates
    if eigenvalues[0] >= (BLOCK_RATIO * taper) ** 2:  # every direction blocked exactly
        release = 1.0 / eigenvalues
    else:
        release = (1.0 - keep(eigenvalues, taper)) / np.maximum(eigenvalues, taper * taper)
    rotated = vectors.T @ rows  # Uᵀ A
    coordinates = (target @ vectors) / (eigenvalues + solve_sq)
    coordinates -= release * (rotated @ secondary)
    return coordinates @ rotated + secondary


def solve_rows(
    rows: np.ndarray,
    target: np.ndarray,
    damping: float,
    secondary: np.ndarray | None = None,
) -> np.ndarray:
    """One damped level from its weighted rows ``A = W J`` (m, nq) and targets ``b = W ẏ`` (m,).

    The same q̇ [rad/s] (nq,) as ``solve([TaskLevel(J, ẏ, w)], nq, secondary, damping)`` for
    ``damping`` λ > 0, computed through the smaller of the two Gram matrices: with m <= nq,
    ``q̇ = Aᵀ (AAᵀ + λ²I)⁻¹ b`` (the same vector as ``(AᵀA + λ²I)⁻¹ Aᵀ b``), and the null-space
    projection of ``secondary`` (Eq. 5) from the m×m eigen-decomposition ``AAᵀ = U E Uᵀ``:
    ``P = I − Aᵀ U diag((1 − keep(E)) / E) Uᵀ A``, the projector :func:`solve` builds from the
    nq×nq Gram matrix (its directions of σ = 0 are kept whole; see the module docstring for the
    taper ``keep``). Without ``secondary`` there is no eigen-decomposition, only one solve.

    The damped systems use the same floor ``λ_eff`` as :func:`solve` (module docstring, "Damping
    floor"), so a λ below the rounding of the Gram matrix gives a finite q̇, not NaN.

    The control loop's fast path: nothing is checked, and rows of weight 0 should be left out
    (they change nothing but the cost). Float64 arrays.
    """
    if secondary is None:
        return single_level(rows, target, float(damping), np.zeros(rows.shape[1]), False)
    return single_level(rows, target, float(damping), secondary, True)
