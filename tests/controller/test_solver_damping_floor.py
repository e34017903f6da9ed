"""The solver's damping floor: a damping λ below the rounding of the Gram matrix is raised
relative to the rows, only where it is below the floor, and keeps the levels and the secondary
term finite and in their order."""

from __future__ import annotations

import math

import numpy as np
import pytest
from solver_helpers import NQ, damped_reference
from symbolink.controller.solver import (
    BLOCK_RATIO,
    RELATIVE_DAMPING,
    RELATIVE_TAPER,
    TaskLevel,
    solve,
    solve_rows,
)


def deficient_rows(rng, m, rank, scale) -> np.ndarray:
    """(m, NQ) rows of rank ``rank`` and entries of size ``scale``."""
    return scale * rng.normal(size=(m, rank)) @ rng.normal(size=(rank, NQ))


@pytest.mark.parametrize("scale", [1e3, 1e6])
@pytest.mark.parametrize("damping", [1e-9, 1e-6])
@pytest.mark.parametrize(("m", "rank"), [(3, 2), (5, 3), (9, 4)])  # m×m and nq×nq Gram paths
def test_a_damping_below_rounding_is_floored_relative_to_the_rows(m, rank, scale, damping):
    """With λ² far below the rounding of AᵀA (~ m eps ‖A‖_F²) a rank-deficient level made the
    damped matrix exactly singular (LinAlgError, or NaN from solve_rows). Both solvers now give
    the damped least-squares solution with λ_eff = 1e-6 ‖A‖_F, computed independently here
    through the SVD (no Gram matrix). The damped Gram matrices then have a condition number of
    up to 1e12, so the Gram-based q̇ may differ from the SVD's by ~1e12 eps ≈ 2e-4 (relative to
    its norm)."""
    rng = np.random.default_rng(int(m * 100 + rank))
    rows, target = deficient_rows(rng, m, rank, scale), rng.normal(size=m)
    level = TaskLevel(rows, target, np.ones(m))
    floor = RELATIVE_DAMPING * np.linalg.norm(rows)
    assert floor > damping  # the case the floor is for
    expected = damped_reference(rows, target, np.ones(m), floor)
    for qdot in (solve([level], NQ, damping=damping), solve_rows(rows, target, damping)):
        assert np.isfinite(qdot).all()
        assert np.linalg.norm(qdot - expected) <= 1e-3 * np.linalg.norm(expected)
        assert np.linalg.norm(qdot) <= np.linalg.norm(target) / (2 * floor) * (1 + 1e-6)
    # the secondary term: the same projection in both, into the rows' null space
    secondary = rng.normal(size=NQ)
    projected = []
    for qdot, without in (
        (solve([level], NQ, secondary, damping), solve([level], NQ, damping=damping)),
        (solve_rows(rows, target, damping, secondary), solve_rows(rows, target, damping)),
    ):
        assert np.isfinite(qdot).all()
        assert np.linalg.norm(rows @ (qdot - without)) < 1e-7 * np.linalg.norm(rows)
        projected.append(qdot - without)
    np.testing.assert_allclose(projected[0], projected[1], atol=1e-6)
    # the null space is nq − rank dimensional: the projection keeps that much of a secondary
    assert np.linalg.norm(projected[0]) > 1e-3


def test_the_floor_sets_the_damping_only_where_lambda_is_below_it():
    """Rows of size 1e5 with one weak direction (σ = 1): with λ = 1e-3 < 1e-6 ‖A‖_F the weak
    direction is damped by λ_eff = 1e-6 ‖A‖_F (a 2 % effect, far above the solvers' rounding),
    and with rows of size 1e2 (1e-6 ‖A‖_F < λ) by λ itself."""
    rng = np.random.default_rng(21)
    u, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    v, _ = np.linalg.qr(rng.normal(size=(NQ, NQ)))
    target = np.array([0.3, -0.2, 0.5])
    for strong, expect_floor in ((1e5, True), (1e2, False)):
        rows = u @ np.diag([strong, strong, 1.0]) @ v[:, :3].T
        floor = RELATIVE_DAMPING * np.linalg.norm(rows)
        damping = 1e-3
        assert (floor > damping) == expect_floor
        effective = max(floor, damping)
        expected = damped_reference(rows, target, np.ones(3), effective)
        level = TaskLevel(rows, target, np.ones(3))
        plain = damped_reference(rows, target, np.ones(3), damping)
        # the weak direction dominates q̇; the floor damps it by 1 / (1 + λ_eff²) ≈ 1 − 0.02
        assert (np.linalg.norm(expected - plain) > 1e-2 * np.linalg.norm(plain)) == expect_floor
        for qdot in (solve([level], NQ, damping=damping), solve_rows(rows, target, damping)):
            # the Gram matrices have a condition number of up to 1e10 here
            assert np.linalg.norm(qdot - expected) < 1e-3 * np.linalg.norm(expected)


def parallel_levels(scale: float) -> list[TaskLevel]:
    """Level 0 holds joint 2 (σ = 1); level 1 asks for a motion joints 0 and 1 make
    identically, with entries of size ``scale`` (its Gram matrix is singular)."""
    return [
        TaskLevel(np.array([[0.0, 0.0, 1.0]]), np.array([0.1]), np.ones(1)),
        TaskLevel(np.array([[scale, scale, 0.0]]), np.array([1.0]), np.ones(1)),
    ]


@pytest.mark.parametrize(
    ("scale", "damping"), [(1e3, 1e-6), (1e5, 1e-3), (1e6, 1e-3), (1e3, 1e-12), (1e3, 0.0)]
)
def test_a_singular_lower_level_stays_finite_and_keeps_the_higher_one(scale, damping):
    """λ² below the rounding of level 1's Gram matrix (damping 0: the least-squares branch):
    finite; level 0 met up to its own damping λ (σ = 1 is far above the floor), level 1 met
    through its one direction."""
    qdot = solve(parallel_levels(scale), 3, None, damping)
    assert np.isfinite(qdot).all()
    assert qdot[2] == pytest.approx(0.1, rel=2 * damping**2 + 1e-12)
    assert scale * (qdot[0] + qdot[1]) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize(("scale", "damping"), [(1e3, 1e-6), (1e5, 1e-3), (1e3, 1e-12)])
def test_the_secondary_term_keeps_off_both_levels_under_the_floor(scale, damping):
    """The secondary velocity moves only along joints 0 − 1, the null space of both levels:
    level 0's direction (σ = 1) is at least 10 · 1e-7 ‖A‖_F, so it stays blocked exactly."""
    assert BLOCK_RATIO * RELATIVE_TAPER * math.hypot(1.0, scale, scale) < 1.0
    secondary = np.array([0.4, -0.1, 0.3])
    moved = solve(parallel_levels(scale), 3, secondary, damping) - solve(
        parallel_levels(scale), 3, None, damping
    )
    np.testing.assert_allclose(moved, [0.25, -0.25, 0.0], atol=1e-9)
