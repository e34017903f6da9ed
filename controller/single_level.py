"""One damped priority level through the smaller Gram matrix: the control loop's solve.

:func:`solve_rows` gives the same joint velocity as :func:`.solver.solve` for a single level
with damping λ > 0, with the same damping floor (:mod:`.spectral`), from the weighted rows
directly and without input checks. Its arithmetic is one compiled kernel
(:func:`single_level`, :mod:`.jit`), which the dead-zone cycle's kernel
(:mod:`.dls_kernel`) calls as well.

With a secondary term (Eq. 4 while some joint is inside its band) and m <= nq rows, the usual
case has every direction blocked exactly (every eigenvalue of A Aᵀ above (10 λ_t)², so the
projector is ``I − Aᵀ (A Aᵀ)⁻¹ A``); that case is solved by three small Cholesky
factorisations (:func:`_blocked`; the first is the test), and only a level with some direction
in the taper takes an eigen-decomposition, by Jacobi rotations (:func:`_jacobi_eigen`). Neither
calls LAPACK: the band cycles used to call ``syevd`` every time, whose code a control cycle
that has run Pinocchio, coal and the other kernels in between no longer finds in cache (about
7 µs more per band cycle than in a tight loop, and tens of µs in the first after a run of cycles
without one). The results equal the eigen-decomposition's to rounding (tests/controller/
test_batch.py, test_solver.py compare them with :func:`.solver.solve`).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import kernel
from .spectral import (
    BLOCK_RATIO,
    RELATIVE_DAMPING_SQ,
    RELATIVE_TAPER,
    cholesky,
    cholesky_solve,
    keep,
)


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
def _jacobi_eigen(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (n,) (unordered) and orthonormal eigenvectors (columns of (n, n)) of the
    symmetric ``matrix`` by cyclic Jacobi rotations, until the off-diagonal part is below
    rounding (``1e-32`` of the squared Frobenius norm): a few sweeps of small, branch-light code
    for the few-row Gram matrices of the control cycle (LAPACK's ``syevd`` is fast when its
    code is in cache, but the cycle that needs it rarely finds it there)."""
    n = matrix.shape[0]
    a = matrix.copy()
    v = np.eye(n)
    total = 0.0
    for i in range(n):
        for j in range(n):
            total += a[i, j] * a[i, j]
    for _ in range(64):
        off = 0.0
        for i in range(n):
            for j in range(i + 1, n):
                off += a[i, j] * a[i, j]
        if not off > 1e-32 * total:
            break
        for p in range(n - 1):
            for r in range(p + 1, n):
                apr = a[p, r]
                if apr == 0.0:
                    continue
                theta = (a[r, r] - a[p, p]) / (2.0 * apr)
                t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(n):  # columns p, r of A, then rows p, r: A ← Jᵀ A J
                    akp, akr = a[k, p], a[k, r]
                    a[k, p], a[k, r] = c * akp - s * akr, s * akp + c * akr
                for k in range(n):
                    apk, ark = a[p, k], a[r, k]
                    a[p, k], a[r, k] = c * apk - s * ark, s * apk + c * ark
                for k in range(n):
                    vkp, vkr = v[k, p], v[k, r]
                    v[k, p], v[k, r] = c * vkp - s * vkr, s * vkp + c * vkr
    eigenvalues = np.empty(n)
    for i in range(n):
        eigenvalues[i] = a[i, i]
    return eigenvalues, v


@kernel
def _blocked(
    rows: np.ndarray,
    target: np.ndarray,
    secondary: np.ndarray,
    gram: np.ndarray,
    solve_sq: float,
    blocked_sq: float,
) -> np.ndarray:
    """The small case's q̇ (nq,) when every direction is blocked exactly (every eigenvalue of
    ``gram`` = A Aᵀ (m, m) above ``blocked_sq`` = (10 λ_t)², so ``keep`` is 0 and the projector
    is the exact ``I − Aᵀ (A Aᵀ)⁻¹ A``): ``q̇ = Aᵀ ((A Aᵀ + λ_eff² I)⁻¹ b − (A Aᵀ)⁻¹ A q̇_a) + q̇_a``
    by three Cholesky factorisations (the first, of ``A Aᵀ − blocked_sq I``, is the test: it
    succeeds only if every eigenvalue exceeds ``blocked_sq``), without an eigen-decomposition.
    Empty (0,) where the test fails (some direction in the taper, or near it)."""
    m, nq = rows.shape
    factor = np.zeros((m, m))
    if not cholesky(gram, -blocked_sq, factor):
        return np.zeros(0)
    moved = np.zeros(m)  # A q̇_a
    for i in range(m):
        for j in range(nq):
            moved[i] += rows[i, j] * secondary[j]
    cholesky(gram, 0.0, factor)
    projected = cholesky_solve(factor, moved)
    cholesky(gram, solve_sq, factor)
    coordinates = cholesky_solve(factor, target)
    out = secondary.copy()
    for i in range(m):
        weight = coordinates[i] - projected[i]
        for j in range(nq):
            out[j] += weight * rows[i, j]
    return out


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
    if small:
        out = _blocked(rows, target, secondary, gram, solve_sq, (BLOCK_RATIO * taper) ** 2)
        if out.shape[0]:
            return out
    else:
        eigenvalues, vectors = np.linalg.eigh(gram)
        kept = keep(eigenvalues, taper)
        coordinates = ((target @ rows) @ vectors) / (eigenvalues + solve_sq)
        coordinates += kept * (secondary @ vectors)
        return vectors @ coordinates
    eigenvalues, vectors = _jacobi_eigen(gram)  # some direction in the taper (or near it)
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
    taper ``keep``). Without ``secondary`` there is no eigen-decomposition, only one solve;
    with one and every direction blocked exactly (the usual case), none either (module
    docstring).

    The damped systems use the same floor ``λ_eff`` as :func:`solve` (module docstring, "Damping
    floor"), so a λ below the rounding of the Gram matrix gives a finite q̇, not NaN.

    The control loop's fast path: nothing is checked, and rows of weight 0 should be left out
    (they change nothing but the cost). Float64 arrays.
    """
    if secondary is None:
        return single_level(rows, target, float(damping), np.zeros(rows.shape[1]), False)
    return single_level(rows, target, float(damping), secondary, True)
