"""The prioritised weighted damped least-squares solver and the velocity/position limits (the
damping floor: test_solver_damping_floor.py)."""

from __future__ import annotations

import numpy as np
import pytest
from solver_helpers import NQ, damped_reference, random_level
from symbolink.controller.angles import ControllerInputError
from symbolink.controller.joint_limits import clamp_to_position_limits, scale_to_velocity_limits
from symbolink.controller.solver import (
    TaskLevel,
    solve,
    stack_levels,
)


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
