"""The prioritised weighted damped least-squares solver and the velocity/position limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from symbolink.controller.angles import ControllerInputError
from symbolink.controller.joint_limits import clamp_to_position_limits, scale_to_velocity_limits
from symbolink.controller.solver import (
    BLOCK_RATIO,
    RELATIVE_DAMPING,
    RELATIVE_TAPER,
    TaskLevel,
    solve,
    solve_rows,
    stack_levels,
)

NQ = 7


def random_level(rng, m, weights=None) -> TaskLevel:
    weights = np.ones(m) if weights is None else np.asarray(weights, dtype=float)
    return TaskLevel(rng.normal(size=(m, NQ)), rng.normal(size=m), weights)


def damped_reference(jacobian, velocity, weights, damping):
    """(W J)⁺ W ẏ with the damped pseudo-inverse written through the SVD: Σ σ/(σ²+λ²)."""
    u, s, vt = np.linalg.svd(weights[:, None] * jacobian, full_matrices=False)
    return vt.T @ ((s / (s**2 + damping**2)) * (u.T @ (weights * velocity)))


def test_level_zero_is_the_weighted_damped_least_squares_solution():
    rng = np.random.default_rng(1)
    for m in (3, 6, 9):
        level = random_level(rng, m, rng.uniform(0.2, 1.0, m))
        for damping in (1e-3, 0.1):
            qdot = solve([level], NQ, damping=damping)
            np.testing.assert_allclose(
                qdot, damped_reference(*level, damping), rtol=1e-7, atol=1e-10
            )
    # a feasible, well-conditioned task is met (almost) exactly
    level = random_level(rng, 5)
    np.testing.assert_allclose(level.jacobian @ solve([level], NQ), level.velocity, atol=1e-5)


def test_secondary_does_not_change_the_task_velocity():
    rng = np.random.default_rng(2)
    for _ in range(20):
        levels = [random_level(rng, 4), random_level(rng, 2, [1.0, 0.5])]
        secondary = rng.normal(size=NQ)
        with_secondary = solve(levels, NQ, secondary)
        without = solve(levels, NQ)
        projected = with_secondary - without
        assert np.linalg.norm(projected) > 1e-3  # something does reach the null space
        for level in levels:
            weighted = level.weights[:, None] * level.jacobian
            assert np.linalg.norm(weighted @ projected) < 1e-9


def test_secondary_passes_unchanged_without_tasks():
    secondary = np.arange(NQ, dtype=float)
    np.testing.assert_array_equal(solve([], NQ, secondary), secondary)


def test_lower_level_does_not_disturb_a_higher_one():
    rng = np.random.default_rng(3)
    for _ in range(20):
        high = random_level(rng, 4)
        low = random_level(rng, 5)  # 4 + 5 > 7: the low level cannot be met completely
        alone = solve([high], NQ)
        both = solve([high, low], NQ)
        np.testing.assert_allclose(high.jacobian @ both, high.jacobian @ alone, atol=1e-9)
        # and the low level still gets what the null space can give it: better than nothing
        assert np.linalg.norm(low.jacobian @ both - low.velocity) < np.linalg.norm(
            low.jacobian @ alone - low.velocity
        )


def test_compatible_levels_are_both_met():
    rng = np.random.default_rng(4)
    high, low = random_level(rng, 3), random_level(rng, 3)
    exact = solve([high, low], NQ, damping=0.0)
    np.testing.assert_allclose(high.jacobian @ exact, high.velocity, atol=1e-10)
    np.testing.assert_allclose(low.jacobian @ exact, low.velocity, atol=1e-10)
    # damping trades a little accuracy (λ²/σ² relative; here σ_min of J_low P is 0.055)
    damped = solve([high, low], NQ)
    np.testing.assert_allclose(high.jacobian @ damped, high.velocity, atol=1e-5)
    np.testing.assert_allclose(low.jacobian @ damped, low.velocity, atol=1e-3)


def test_three_levels_keep_their_priorities():
    rng = np.random.default_rng(5)
    levels = [random_level(rng, 3), random_level(rng, 3), random_level(rng, 3)]
    qdot = solve(levels, NQ, rng.normal(size=NQ))
    two = solve(levels[:2], NQ)
    np.testing.assert_allclose(levels[0].jacobian @ qdot, levels[0].velocity, atol=1e-5)
    np.testing.assert_allclose(levels[1].jacobian @ qdot, levels[1].jacobian @ two, atol=1e-8)


def test_zero_weight_rows_do_not_constrain():
    rng = np.random.default_rng(6)
    level = random_level(rng, 3)
    extra = TaskLevel(rng.normal(size=(3, NQ)), rng.normal(size=3) * 100, np.zeros(3))
    padded = stack_levels([level, extra])
    secondary = rng.normal(size=NQ)
    np.testing.assert_allclose(
        solve([padded], NQ, secondary), solve([level], NQ, secondary), atol=1e-12
    )
    # a whole level of zero weights is as good as no level
    np.testing.assert_allclose(
        solve([level, extra], NQ, secondary), solve([level], NQ, secondary), atol=1e-12
    )
    # nothing weighted at all: the secondary goal gets every joint
    np.testing.assert_allclose(solve([extra], NQ, secondary), secondary, atol=1e-12)


def test_singular_tasks_stay_bounded():
    rng = np.random.default_rng(7)
    row = rng.normal(size=(1, NQ))
    # duplicate rows asking opposite velocities
    fight = TaskLevel(np.vstack([row, row]), np.array([1.0, -1.0]), np.ones(2))
    qdot = solve([fight], NQ)
    assert np.linalg.norm(qdot) < 1e-6
    # duplicate rows asking the same: as if it were one row
    same = TaskLevel(np.vstack([row, row]), np.array([1.0, 1.0]), np.ones(2))
    assert (row @ solve([same], NQ))[0] == pytest.approx(1.0, abs=1e-5)
    # rank-deficient and tiny singular values: ‖q̇‖ <= ‖W ẏ‖ / (2 λ)
    basis = rng.normal(size=(6, 2))
    deficient = TaskLevel(basis @ rng.normal(size=(2, NQ)), rng.normal(size=6), np.ones(6))
    almost = TaskLevel(
        deficient.jacobian + 1e-7 * rng.normal(size=(6, NQ)), deficient.velocity, np.ones(6)
    )
    for damping in (1e-3, 1e-2):
        for level in (deficient, almost):
            qdot = solve([level], NQ, damping=damping)
            assert np.isfinite(qdot).all()
            assert np.linalg.norm(qdot) <= np.linalg.norm(level.velocity) / (2 * damping) + 1e-9


# -- the damping floor: λ below the rounding of the Gram matrix ----------------------------------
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


def largest_jump(weights, damping) -> float:
    """Largest change of q̇ between neighbouring weights of one row ramping in (7 rows, 7 DOF)."""
    rng = np.random.default_rng(8)
    high = random_level(rng, 4)
    jacobian, velocity = rng.normal(size=(3, NQ)), rng.normal(size=3)
    secondary = rng.normal(size=NQ)
    commands = [
        solve(
            [stack_levels([high, TaskLevel(jacobian, velocity, np.array([w, 1.0, 1.0]))])],
            NQ,
            secondary,
            damping=damping,
        )
        for w in weights
    ]
    return float(np.abs(np.diff(np.array(commands), axis=0)).max())


def test_command_is_continuous_in_the_weights():
    # The weight ramps in from 0 (Eq. 2b). The row takes over the last free direction: the
    # null-space taper and the damping make that continuous — refining the sampling of the
    # weights shrinks the largest jump proportionally.
    coarse = largest_jump(np.linspace(0.0, 0.05, 101), damping=1e-3)
    fine = largest_jump(np.linspace(0.0, 0.05, 1001), damping=1e-3)
    assert fine < 0.2 * coarse
    # ... whereas the undamped, exactly cut solver jumps as soon as the weight leaves 0
    coarse = largest_jump(np.linspace(0.0, 0.05, 101), damping=0.0)
    fine = largest_jump(np.linspace(0.0, 0.05, 1001), damping=0.0)
    assert fine > 0.5 * coarse > 0.1


def test_exact_solution_without_damping():
    rng = np.random.default_rng(9)
    level = random_level(rng, 4)
    qdot = solve([level], NQ, damping=0.0)
    np.testing.assert_allclose(level.jacobian @ qdot, level.velocity, atol=1e-10)
    np.testing.assert_allclose(qdot, np.linalg.pinv(level.jacobian) @ level.velocity)


def test_bad_levels_are_reported():
    rng = np.random.default_rng(10)
    level = random_level(rng, 3)
    with pytest.raises(ControllerInputError, match="levels\\[0\\]"):
        solve([TaskLevel(level.jacobian[:, :5], level.velocity, level.weights)], NQ)
    with pytest.raises(ControllerInputError, match="weights"):
        solve([TaskLevel(level.jacobian, level.velocity, np.array([2.0, 0, 0]))], NQ)
    with pytest.raises(ControllerInputError, match="TaskLevel"):
        solve([(level.jacobian, level.velocity, level.weights)], NQ)
    with pytest.raises(ControllerInputError, match="nq"):
        solve([level], 0)
    with pytest.raises(ControllerInputError, match="damping"):
        solve([level], NQ, damping=-1.0)
    with pytest.raises(ControllerInputError, match="secondary"):
        solve([level], NQ, np.zeros(3))


def test_velocity_scaling_keeps_the_direction():
    qdot = np.array([2.0, -1.0, 0.5, 0.0])
    v_max = np.array([1.0, 1.0, 1.0, 1.0])
    scaled = scale_to_velocity_limits(qdot, v_max)
    np.testing.assert_allclose(scaled, qdot / 2.0)
    assert (np.abs(scaled) <= v_max + 1e-15).all()
    np.testing.assert_array_equal(scale_to_velocity_limits(qdot / 4, v_max), qdot / 4)
    per_joint = scale_to_velocity_limits(qdot, [4.0, 0.5, 4.0, 4.0])
    np.testing.assert_allclose(per_joint, qdot / 2.0)  # joint 1 at |−1| / 0.5 = 2 decides
    with pytest.raises(ControllerInputError, match="v_max"):
        scale_to_velocity_limits(qdot, [1.0, 0.0, 1.0, 1.0])


def test_position_clamp_never_crosses_a_limit():
    rng = np.random.default_rng(11)
    lower, upper, dt = -np.ones(NQ), np.ones(NQ), 0.01
    for _ in range(200):
        q = rng.uniform(-1.2, 1.2, NQ)
        qdot = rng.normal(scale=50.0, size=NQ)
        clamped = clamp_to_position_limits(q, qdot, lower, upper, dt)
        after = q + clamped * dt
        inside = (q >= lower) & (q <= upper)
        assert (after[inside] >= lower[inside] - 1e-12).all()
        assert (after[inside] <= upper[inside] + 1e-12).all()
        # outside joints may only come back
        assert (clamped[q < lower] >= 0).all() and (clamped[q > upper] <= 0).all()
        # a joint whose step stays inside keeps its velocity
        free = inside & (q + qdot * dt >= lower) & (q + qdot * dt <= upper)
        np.testing.assert_array_equal(clamped[free], qdot[free])
