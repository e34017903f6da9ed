"""The QP mode's solver: hard bounds and inequalities, strict priorities, safe fallback."""

from __future__ import annotations

import numpy as np
import pytest
from symbolink.controller.qp import HardConstraints, project, solve_lexicographic

NQ = 7


def _free(nq=NQ, bound=10.0):
    return HardConstraints(np.full(nq, -bound), np.full(nq, bound), np.zeros((0, nq)), np.zeros(0))


def test_a_lower_level_cannot_degrade_a_higher_one():
    rng = np.random.default_rng(3)
    for _ in range(50):
        high = (rng.normal(size=(3, NQ)), rng.normal(size=3))
        low = (rng.normal(size=(6, NQ)), rng.normal(size=6))  # conflicts with the high level
        alone = solve_lexicographic([high], _free(), 1e-3)
        both = solve_lexicographic([high, low], _free(), 1e-3)
        assert alone.feasible and both.feasible
        residual = np.linalg.norm(high[0] @ both.velocity - high[1])
        assert residual == pytest.approx(
            np.linalg.norm(high[0] @ alone.velocity - high[1]), abs=1e-6
        )
        # the low level did use the freedom left to it
        swapped = solve_lexicographic([low, high], _free(), 1e-3)
        assert np.linalg.norm(high[0] @ swapped.velocity - high[1]) > residual + 1e-3


def test_hard_inequalities_and_bounds_hold_and_the_task_uses_the_rest():
    rows = np.eye(NQ)[:2]
    target = np.array([1.0, 1.0])
    G = np.zeros((1, NQ))
    G[0, 0] = 1.0
    hard = HardConstraints(np.full(NQ, -0.5), np.full(NQ, 0.8), G, np.array([0.3]))
    result = solve_lexicographic([(rows, target)], hard, 1e-3)
    assert result.feasible
    assert result.velocity[0] == pytest.approx(0.3, abs=1e-6)  # the inequality
    assert result.velocity[1] == pytest.approx(0.8, abs=1e-6)  # the bound
    assert np.all(result.velocity <= 0.8 + 1e-9) and np.all(result.velocity >= -0.5 - 1e-9)


def test_an_infeasible_qp_falls_back_without_raising_or_nan():
    G = np.zeros((2, NQ))
    G[0, 0], G[1, 0] = 1.0, -1.0
    hard = HardConstraints(np.full(NQ, -1.0), np.full(NQ, 1.0), G, np.array([-0.5, -0.5]))
    result = solve_lexicographic([(np.eye(NQ), np.ones(NQ))], hard, 1e-3)
    assert not result.feasible and result.level == 0
    assert np.all(result.velocity == 0.0)
    projected = project(np.ones(NQ), hard)
    assert not projected.feasible and np.isfinite(projected.velocity).all()


def test_projection_keeps_a_safe_command_and_moves_an_unsafe_one():
    G = np.zeros((1, NQ))
    G[0, 2] = 1.0
    hard = HardConstraints(np.full(NQ, -1.0), np.full(NQ, 1.0), G, np.array([0.1]))
    command = np.full(NQ, 0.5)
    result = project(command, hard)
    assert result.feasible
    expected = command.copy()
    expected[2] = 0.1
    np.testing.assert_allclose(result.velocity, expected, atol=1e-7)


def test_bad_modes_and_damper_parameters_are_controller_errors():
    from symbolink.controller import ControllerError, DamperParameters, ExecutionOptions

    with pytest.raises(ControllerError, match="mode must be one of dls, qp"):
        ExecutionOptions(mode="pid")
    with pytest.raises(ControllerError, match="below the influence distance"):
        DamperParameters(safety_distance=0.2)
    with pytest.raises(ControllerError, match="gain must be a finite number > 0"):
        DamperParameters(gain=float("nan"))
    with pytest.raises(ControllerError, match="must be a DamperParameters"):
        ExecutionOptions(dampers={"gain": 1.0})


def test_the_compiled_active_set_projection_is_daqps_where_it_certifies():
    """projection.bounded_projection (where the closed form gives up: a bound or another row
    binds) gives daqp's projection wherever it certifies, and certifies most such problems."""
    from symbolink.controller.projection import bounded_projection, closed_projection

    rng = np.random.default_rng(3)
    certified = tried = 0
    for _ in range(400):
        n, k = 7, int(rng.integers(1, 5))
        qdot = rng.normal(0.0, 1.0, n)
        G = rng.normal(0.0, 1.0, (k, n))
        h = G @ qdot - rng.uniform(0.0, 1.0, k)  # every row violated by qdot
        lower, upper = -rng.uniform(0.05, 1.0, n), rng.uniform(0.05, 1.0, n)
        if closed_projection(qdot, G, h, lower, upper)[1]:
            continue
        expected = project(qdot, HardConstraints(lower, upper, G, h))
        x, ok = bounded_projection(qdot, G, h, lower, upper)
        if not expected.feasible:  # random rows and bounds often exclude each other
            assert not ok
            continue
        tried += 1
        if not ok:
            continue
        certified += 1
        assert (G @ x <= h + 1e-12).all() and (x >= lower).all() and (x <= upper).all()
        np.testing.assert_allclose(x, expected.velocity, atol=1e-7)
    assert tried > 100 and certified > 0.95 * tried
