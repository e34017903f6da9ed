"""Probabilistic conflict test of two chains on different frames (SPEC Eq. 7, errata).

At sampled robot configurations (the caller samples) compute both chains' task Jacobians
``J1`` (m1, nq) and ``J2`` (m2, nq), keeping only their weighted rows. They conflict at a
sample when ``rank(J1) + rank(J2) > rank([J1; J2])`` (rows stacked): then some motion asked by
one chain cannot be done without disturbing the other, so they cannot both be solved
instantaneously and should be put in a hierarchy. Even without a conflict the chains
*interfere* unless their rows are mutually orthogonal (``J1 J2ᵀ = 0``), i.e. a motion for one
moves the other's values too.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .angles import ControllerInputError


class RankTestResult(NamedTuple):
    """Outcome of :func:`rank_conflict` over ``samples`` configurations.

    * ``conflict``: some sample had ``rank(J1) + rank(J2) > rank([J1; J2])``;
    * ``conflict_fraction``: the fraction of samples in conflict (0 … 1);
    * ``orthogonal``: at every sample every row of J1 is orthogonal to every row of J2
      (the chains do not interfere at all);
    * ``ranks``: (samples, 3) integers ``rank(J1), rank(J2), rank([J1; J2])`` per sample.
    """

    conflict: bool
    conflict_fraction: float
    orthogonal: bool
    samples: int
    ranks: np.ndarray


def _rank(matrix: np.ndarray, threshold: float) -> int:
    if matrix.shape[0] == 0:
        return 0
    return int(np.count_nonzero(np.linalg.svd(matrix, compute_uv=False) > threshold))


def _weighted_rows(name: str, index: int, jacobian: object, weights: object, nq: int | None):
    jacobian = np.asarray(jacobian, dtype=float)
    if jacobian.ndim != 2 or (nq is not None and jacobian.shape[1] != nq):
        want = f"(m, {nq})" if nq is not None else "(m, nq)"
        raise ControllerInputError(f"{name}[{index}] must have shape {want}, got {jacobian.shape}")
    if not np.isfinite(jacobian).all():
        raise ControllerInputError(f"{name}[{index}] must be finite")
    if weights is None:
        return jacobian
    weights = np.asarray(weights, dtype=float)
    if weights.shape != (jacobian.shape[0],):
        raise ControllerInputError(
            f"weights of {name} must have shape ({jacobian.shape[0]},), got {weights.shape}"
        )
    return jacobian[weights > 0]


def rank_conflict(
    jacobians_1: Sequence[np.ndarray],
    jacobians_2: Sequence[np.ndarray],
    tol: float = 1e-6,
    weights_1: np.ndarray | None = None,
    weights_2: np.ndarray | None = None,
) -> RankTestResult:
    """Eq. 7 over paired samples: ``jacobians_1[k]`` and ``jacobians_2[k]`` at configuration k.

    ``weights_1`` / ``weights_2`` (m1,) / (m2,): only rows with weight > 0 count (None = all
    rows count; or pass only the weighted rows). ``tol``: relative rank threshold — a singular
    value counts if it exceeds ``tol · max(1, σ_max([J1; J2]))``; the same threshold decides
    orthogonality (``|J1 J2ᵀ| ≤ tol · max(1, ‖J1‖ ‖J2‖)``).
    """
    if len(jacobians_1) != len(jacobians_2):
        raise ControllerInputError(
            f"need one Jacobian of each chain per sample, got {len(jacobians_1)} and "
            f"{len(jacobians_2)}"
        )
    if not jacobians_1:
        raise ControllerInputError("rank_conflict needs at least one sample")
    if not (tol > 0 and np.isfinite(tol)):
        raise ControllerInputError(f"tol must be finite and > 0, got {tol!r}")
    ranks = np.zeros((len(jacobians_1), 3), dtype=int)
    orthogonal = True
    nq = None
    for k, (first, second) in enumerate(zip(jacobians_1, jacobians_2, strict=True)):
        j1 = _weighted_rows("jacobians_1", k, first, weights_1, nq)
        nq = j1.shape[1]
        j2 = _weighted_rows("jacobians_2", k, second, weights_2, nq)
        stacked = np.vstack((j1, j2))
        scale = max(1.0, float(np.linalg.norm(stacked, 2))) if stacked.size else 1.0
        threshold = tol * scale
        ranks[k] = (_rank(j1, threshold), _rank(j2, threshold), _rank(stacked, threshold))
        if j1.size and j2.size:
            norms = max(1.0, float(np.linalg.norm(j1, 2) * np.linalg.norm(j2, 2)))
            if np.abs(j1 @ j2.T).max() > tol * norms:
                orthogonal = False
    in_conflict = ranks[:, 0] + ranks[:, 1] > ranks[:, 2]
    return RankTestResult(
        conflict=bool(in_conflict.any()),
        conflict_fraction=float(in_conflict.mean()),
        orthogonal=orthogonal,
        samples=len(jacobians_1),
        ranks=ranks,
    )
