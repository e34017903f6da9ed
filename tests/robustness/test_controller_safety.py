"""Controller safety on random cases: no joint limit crossed, no velocity limit exceeded, no
NaN, no exception, every run inside its time bound.

The cases and checks are ``bench/controller_safety.py``'s (the ``safety`` fixture): random
constraint sets (unbounded, one-sided, narrow, contradictory on different chains, several
priorities, force ranges on the oven), random oven poses, starts at or near the joint limits and
random options. The bench runs 10,000 of them; this test runs the first 200 of its default
stream, with shorter timeouts.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from symbolink.controller import load_robot, load_scene
from symbolink.controller.solver import TaskLevel, solve, solve_rows

RUNS = 200
#: The bench's default seed, so that these are the first cases of its default run.
SEED = 20240601
MAX_CYCLES = 60


@pytest.fixture(scope="module")
def results(safety):
    robot, scene = load_robot(), load_scene()
    rng = np.random.default_rng(SEED)
    out = []
    for index in range(RUNS):
        case = safety.random_case(rng, index, robot, scene, safety.MODES)
        # shorter runs than the bench's 100-300 cycles keep the test to seconds; the time bound
        # is still checked (on the shortened timeout)
        options = case.options
        cycles = min(case.max_cycles, MAX_CYCLES)
        timeout = cycles * options.dt if cycles < case.max_cycles else options.step_timeout
        case = dataclasses.replace(case, options=dataclasses.replace(options, step_timeout=timeout))
        out.append((case, safety.run_case(case, robot, record=index % 4 == 0)))
    return robot, out


def test_no_limit_is_crossed_and_nothing_fails(results):
    _, runs = results
    messages = [m for _, result in runs for m in result.messages]
    assert not messages, messages[:5]
    for case, result in runs:
        assert result.nan == 0, case.index
        assert not +result.violations, (case.index, dict(result.violations))
        assert result.worst_speed <= 1 + 1e-9
        assert result.worst_excursion <= 1e-12


def test_the_cases_exercise_what_they_claim(results):
    """The limits were reached (some command at full speed), steps were reached, and every kind
    of case the bench describes occurred."""
    _, runs = results
    assert max(r.worst_speed for _, r in runs) == pytest.approx(1.0)
    assert sum(r.reached for _, r in runs) >= 5
    seen = set().union(*(case.features for case, _ in runs))
    for feature in (
        "force",
        "conflict-objects",
        "conflict-priorities",
        "priorities",
        "narrow",
        "one-sided",
        "unbounded",
        "tilted-oven",
        "no-damping",
        "fractional-timeout",
        "tools",
        "mode-dls",
        "mode-qp",
    ):
        assert feature in seen, feature


def test_every_start_is_inside_the_limits_and_most_are_near_one(results):
    robot, runs = results
    starts = np.array([case.q_start for case, _ in runs])
    assert (starts >= robot.q_lower).all() and (starts <= robot.q_upper).all()
    gap = np.minimum(starts - robot.q_lower, robot.q_upper - starts)
    assert (gap <= 1e-3).any(axis=1).mean() > 0.5  # most start with a joint within 1 mrad
    assert (gap == 0).any()  # and some exactly on a limit


def test_wall_time_per_run_is_recorded_and_bounded(results):
    _, runs = results
    walls = [r.wall_s for _, r in runs]
    assert all(w > 0 for w in walls)
    # MAX_CYCLES cycles at tens of microseconds each; 2 s is a generous bound for one run
    assert max(walls) < 2.0


# -- a numerically singular damped least-squares step --------------------------------------------
def levels_with_parallel_columns(scale: float) -> list[TaskLevel]:
    """Level 0 holds joint 2; level 1 asks for motion that joints 0 and 1 make identically,
    with Jacobian entries of size ``scale`` (near the RPY singularity the roll/yaw rows grow as
    1/cos(pitch), so ``scale`` 1e3 and far more occur in the cases above)."""
    return [
        TaskLevel(np.array([[0.0, 0.0, 1.0]]), np.array([0.1]), np.array([1.0])),
        TaskLevel(np.array([[scale, scale, 0.0]]), np.array([1.0]), np.array([1.0])),
    ]


@pytest.mark.parametrize(("scale", "damping"), [(1e3, 1e-6), (1e6, 1e-3)])
def test_solve_survives_a_numerically_singular_secondary_level(scale, damping):
    """BUG (controller/solver.py ``solve``, the lower-priority branch): ``hessian = RᵀR + λ²I``
    is solved with ``np.linalg.solve``; when λ² is below the rounding of RᵀR's entries the
    matrix is exactly singular in floating point and LinAlgError escapes — out of
    ``StepController.command`` and ``execute_step`` too (bench case 70 of seed 1: three chains
    on two priority levels, damping 1e-6, roll near -π/2, Jacobian entries ~1e3). The command
    should stay finite (e.g. fall back to least squares, as the λ = 0 branch does)."""
    qdot = solve(levels_with_parallel_columns(scale), 3, None, damping)
    assert np.isfinite(qdot).all()
    # joint 2 follows level 0; joints 0 and 1 share level 1's motion
    assert qdot[2] == pytest.approx(0.1, rel=1e-3)
    assert scale * (qdot[0] + qdot[1]) == pytest.approx(1.0, rel=1e-3)


def test_solve_rows_is_finite_where_solve_is():
    """BUG (controller/solver.py ``solve_rows``, the fast single-level path): two parallel rows
    with entries 1e3 and λ = 1e-6 make ``AAᵀ + λ²I`` exactly singular; the LAPACK call returns
    NaN (the executor then stops with "non-finite joint velocity") while ``solve`` on the same
    level — which its docstring says it equals — returns a finite q̇."""
    rows = np.array([[1e3, 1e3, 0.0], [1e3, 1e3, 0.0]])
    target = np.array([1.0, 1.0])
    reference = solve([TaskLevel(rows, target, np.ones(2))], 3, None, 1e-6)
    assert np.isfinite(reference).all()
    fast = solve_rows(rows, target, 1e-6)
    assert np.isfinite(fast).all()
    # both realise the task: A q̇ = b (within the damping)
    assert rows @ fast == pytest.approx(target, rel=1e-3)
