"""The batched control cycle (ChainBatch + solve_rows) against the reference functions."""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
from symbolink.controller import ExecutionOptions, StepController
from symbolink.controller.batch import ChainBatch
from symbolink.controller.linkage import linkage_pose
from symbolink.controller.solver import TaskLevel, solve, solve_rows
from symbolink.controller.task import ChainTask
from symbolink.core import ConstraintSet, Linkage, Mode

CYL = Linkage.CYLINDRICAL
CART = Linkage.CARTESIAN
INF = math.inf


def _steps(chain) -> dict[str, ConstraintSet]:
    """Multi-chain steps exercising every branch of the batched cycle."""
    point = chain(CYL, "oven", {"pitch": (-0.2, 0.2)}, mode=Mode.KEEP)
    level = chain(CART, "world", {"roll": (-0.05, 0.05), "yaw": (-0.05, 0.05)}, mode=Mode.KEEP)
    near = chain(CYL, "pancake", {"height": (0.0, 0.01), "distance": (0.10, 0.12)})
    box = chain(CART, "oven", {"x": (-0.25, -0.2), "y": (-0.05, 0.05), "z": (0.15, INF)})
    flip = chain(CYL, "world", {"roll": (-0.15, 0.15), "yaw": (0.6 * math.pi - 0.1, 1.9)})
    # zero-width ranges (margin 0: weight 1 everywhere) on all six axes of one chain
    pinned = chain(
        CART,
        "oven",
        {
            "x": (-0.2, -0.2),
            "y": (0.0, 0.0),
            "z": (0.2, 0.2),
            "roll": (0.0, 0.0),
            "pitch": (0.1, 0.1),
            "yaw": (-3.0, -3.0),
        },
    )
    # a second tool frame (the spatula's grip) on another chain: two Jacobians per cycle
    grip = chain(CYL, "oven", {"height": (0.3, 0.4)}, tool="spatula.grip")
    press = chain(
        CYL,
        "oven",
        {"height": (0.02, 0.09), "distance": (0.0, 0.14)},
        forces={"height": (-12.0, -8.0)},
    )
    # the spherical linkage: distance and elevation from the oven's centre, heading at it
    dome = chain(
        Linkage.SPHERICAL,
        "oven",
        {"distance": (0.2, 0.25), "elevation": (0.5, 0.8), "pitch": (-0.2, 0.2)},
    )
    low = chain(CYL, "world", {"height": (0.05, 0.08)}, priority=0)
    high = chain(CYL, "oven", {"distance": (0.05, 0.1), "pitch": (-0.3, 0.3)}, priority=1)
    return {
        "approach": ConstraintSet.build("approach", [point, level, near]),
        "box": ConstraintSet.build("box", [box, level, flip]),
        "pinned": ConstraintSet.build("pinned", [pinned]),
        "pinned and more": ConstraintSet.build("pinned and more", [pinned, near, flip]),
        "two tools": ConstraintSet.build("two tools", [near, grip, level]),
        "priorities": ConstraintSet.build("priorities", [high, low]),
        "press": ConstraintSet.build("press", [press, level]),
        "spherical": ConstraintSet.build("spherical", [dome, level]),
    }


def _configurations(robot, rng, count):
    for _ in range(count):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        at_limit = rng.random(robot.nq)
        # some joints exactly at a limit, some just inside, some in the Eq. 4 bands
        q = np.where(at_limit < 0.1, robot.q_lower, q)
        q = np.where((at_limit >= 0.1) & (at_limit < 0.2), robot.q_upper - 1e-3, q)
        q = np.where((at_limit >= 0.2) & (at_limit < 0.3), robot.q_lower + 0.1, q)
        yield q


NAMES = [
    "approach",
    "box",
    "pinned",
    "pinned and more",
    "two tools",
    "priorities",
    "press",
    "spherical",
]


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("dt", [0.005, 0.1], ids=["200 Hz", "10 Hz"])
def test_batched_cycle_equals_the_reference_cycle(name, dt, make_chain, robot, scene):
    """Command, chain states and completion of the fused cycle equal the reference's at random
    configurations (joints at, near and away from their limits). At 10 Hz one cycle at full
    speed is longer than the Eq. 4 band, so the position clamp can act anywhere."""
    options = ExecutionOptions(dt=dt)
    step = _steps(make_chain)[name]
    fast = StepController(step, robot, scene, options)
    reference = StepController(step, robot, scene, options, fast=False)
    assert fast.fast and not reference.fast
    assert fast.cycle.clamp_always == (dt == 0.1)
    assert fast.rows.batch._compiled  # every kind here has a branch in the compiled dispatch
    # one level without force rows: rows and solve in one compiled call (batch_command)
    assert fast._fused == (name not in ("priorities", "press")) and not reference._fused
    assert len(set(fast.rows.batch._slots.tolist())) == (2 if name == "two tools" else 1)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    clamped = 0
    for q in _configurations(robot, rng, 60 if dt == 0.005 else 20):
        qdot = fast.command(q)
        expected = reference.command(q)
        # the two solve the same damped system by different factorisations (and the BLAS kernel
        # is picked per CPU). With λ = 1e-3 and a row singular value of 68.7 (the 'box' step)
        # its condition number (σ_max/λ)² reaches ~4.7e9, so two backward-stable solutions
        # agree to about cond·ε·|q̇| ≈ 4.7e9 · 1.1e-16 · 2.5 ≈ 1.3e-6, not to the last digit
        np.testing.assert_allclose(qdot, expected, rtol=1e-6, atol=2e-6)
        assert fast.complete == reference.complete
        for a, b in zip(fast.states, reference.states, strict=True):
            for field in a._fields:
                np.testing.assert_allclose(getattr(a, field), getattr(b, field), atol=1e-12)
        # the limits hold exactly: never beyond a velocity or position limit
        assert np.all(np.abs(qdot) <= robot.velocity_limit * (1 + 1e-12))
        step_end = q + qdot * dt
        assert np.all(step_end >= robot.q_lower - 1e-12)
        assert np.all(step_end <= robot.q_upper + 1e-12)
        clamped += int(np.any(qdot != 0) and np.any(np.abs(step_end - robot.q_upper) < 1e-12))
    if name == "approach" and dt == 0.005:
        assert clamped > 0  # the position clamp was exercised


def test_evaluate_and_values_match_after_a_fast_command(make_pancake_steps, robot, scene):
    step = make_pancake_steps()[0]
    fast = StepController(step, robot, scene)
    reference = StepController(step, robot, scene, fast=False)
    q = np.array(scene.q_start)
    fast.command(q)
    reference.evaluate(q)
    for index in range(len(fast.chains)):
        np.testing.assert_allclose(
            fast.chain_values(index), reference.chain_values(index), atol=1e-12
        )
    for key, values in fast.values_by_key().items():
        np.testing.assert_allclose(values, reference.values_by_key()[key], atol=1e-12)
    np.testing.assert_allclose(fast.evaluate(q)[2].jacobian, reference.states[2].jacobian)


def test_chain_batch_matches_chain_task_evaluate(make_chain):
    """The batch alone on free-flying tools: values, Jacobian and Eq. 2 rows per chain."""
    tasks = [
        ChainTask.from_constraint(
            make_chain(CYL, "oven", {"pitch": (-0.2, 0.2), "distance": (0.1, 0.2)})
        ),
        ChainTask.from_constraint(make_chain(CART, "world", {"yaw": (2.0, 2.0), "z": (0, 1)})),
    ]
    rng = np.random.default_rng(2)
    poses = []
    for _ in tasks:
        rotation, _ = linkage_pose(CART, [0, 0, 0, *rng.uniform(-1, 1, 3)])
        poses.append((rotation, rng.normal(size=3)))
    batch = ChainBatch(tasks, poses, [0, 0], 6)
    values = np.zeros(12)
    jacobian = np.zeros((12, 6))
    velocity, weights, satisfied = np.zeros(12), np.zeros(12), np.ones(12, dtype=bool)
    for _ in range(50):
        tool = np.eye(4)
        tool[:3, :3], tool[:3, 3] = linkage_pose(CART, rng.uniform(-1.5, 1.5, 6))
        tool_jacobian = rng.normal(size=(6, 6))
        batch.evaluate([tool], [tool_jacobian])
        batch.fill(values, jacobian, velocity, weights, satisfied)
        rows = []
        for c, (task, (rotation, position)) in enumerate(zip(tasks, poses, strict=True)):
            block = np.kron(np.eye(2), rotation.T)
            state = task.evaluate(
                rotation.T @ tool[:3, :3],
                rotation.T @ (tool[:3, 3] - position),
                block @ tool_jacobian,
            )
            sl = slice(6 * c, 6 * c + 6)
            np.testing.assert_allclose(values[sl], state.values, atol=1e-12)
            np.testing.assert_allclose(jacobian[sl], state.jacobian, atol=1e-10)
            np.testing.assert_allclose(velocity[sl], state.velocity, atol=1e-12)
            np.testing.assert_allclose(weights[sl], state.weights, atol=1e-12)
            np.testing.assert_array_equal(satisfied[sl], state.satisfied)
            important = task.importance != 0
            rows.append((state.weights[:, None] * state.jacobian)[important])
            assert batch.weights[: important.sum()] is not None
        np.testing.assert_allclose(batch.rows, np.vstack(rows), atol=1e-10)
        assert batch.complete == bool(satisfied.all())


def test_solve_rows_equals_solve():
    """The small-side damped solve and its projector equal the nq×nq ones of solve()."""
    rng = np.random.default_rng(4)
    for trial in range(400):
        nq = int(rng.integers(2, 9))
        m = int(rng.integers(1, 14))
        jacobian = rng.normal(size=(m, nq))
        velocity = rng.normal(size=m)
        weights = rng.uniform(0, 1, m)
        if trial % 3 == 0:  # weights in the projector's taper (σ between λ and 10λ) and zeros
            weights[rng.random(m) < 0.5] = rng.uniform(0, 0.02)
            weights[rng.random(m) < 0.2] = 0.0
        if trial % 5 == 0 and m > 1:
            jacobian[1] = jacobian[0]  # rank-deficient
        secondary = rng.normal(size=nq) if trial % 2 else None
        expected = solve([TaskLevel(jacobian, velocity, weights)], nq, secondary, 1e-3)
        got = solve_rows(weights[:, None] * jacobian, weights * velocity, 1e-3, secondary)
        np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-7 * (1 + abs(expected).max()))
    assert not solve_rows(np.zeros((0, 3)), np.zeros(0), 1e-3).any()
    np.testing.assert_array_equal(
        solve_rows(np.zeros((0, 3)), np.zeros(0), 1e-3, np.ones(3)), np.ones(3)
    )


def test_the_fast_path_is_used_for_one_level_with_damping(make_pancake_steps, robot, scene):
    step = make_pancake_steps()[0]
    assert not StepController(step, robot, scene).cycle.general
    undamped = StepController(step, robot, scene, ExecutionOptions(damping=0.0))
    assert undamped.cycle.general  # the general solver handles λ = 0
    q = np.array(scene.q_start)
    reference = StepController(step, robot, scene, ExecutionOptions(damping=0.0), fast=False)
    np.testing.assert_allclose(undamped.command(q), reference.command(q), atol=1e-9)


@pytest.mark.parametrize("name", ["approach", "two tools", "priorities", "spherical"])
def test_qp_mode_from_the_batch_rows_equals_the_qp_from_the_full_arrays(
    name, make_chain, robot, scene
):
    """QP mode takes the batch's rows of the important axes (fast) or the filled per-row arrays
    (reference, rows of weight 0 included): the same QPs, the same command."""
    options = ExecutionOptions(mode="qp")
    step = _steps(make_chain)[name]
    fast = StepController(step, robot, scene, options)
    reference = StepController(step, robot, scene, options, fast=False)
    rng = np.random.default_rng(zlib.crc32(name.encode()) + 1)
    for q in _configurations(robot, rng, 15):
        np.testing.assert_allclose(fast.command(q), reference.command(q), rtol=1e-6, atol=1e-7)
        assert fast.complete == reference.complete


def test_band_solve_paths_without_lapack():
    """With Eq. 4 in the null space, solve_rows' two small-side paths — the Cholesky one when
    every direction is blocked exactly, the Jacobi eigen-decomposition when some direction is in
    the taper — both equal solve(); and the Jacobi decomposition itself is exact to rounding."""
    from symbolink.controller.single_level import _blocked, _jacobi_eigen

    rng = np.random.default_rng(11)
    taken = {True: 0, False: 0}
    for trial in range(300):
        nq, m = 7, int(rng.integers(1, 8))
        jacobian = rng.normal(size=(m, nq))
        weights = np.ones(m)
        if trial % 2:  # one row's σ between λ and 10λ (λ = 1e-3): the taper
            weights[0] = rng.uniform(1e-3, 1e-2) / np.linalg.norm(jacobian[0])
        rows, target = weights[:, None] * jacobian, weights * rng.normal(size=m)
        secondary = rng.normal(size=nq)
        gram = rows @ rows.T
        taken[_blocked(rows, target, secondary, gram, 1e-6, 1e-4).shape[0] > 0] += 1
        expected = solve([TaskLevel(jacobian, target / weights, weights)], nq, secondary, 1e-3)
        got = solve_rows(rows, target, 1e-3, secondary)
        np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-7 * (1 + abs(expected).max()))
        values, vectors = _jacobi_eigen(gram)
        np.testing.assert_allclose(vectors.T @ vectors, np.eye(m), atol=1e-12)
        np.testing.assert_allclose(
            (vectors * values) @ vectors.T, gram, atol=1e-12 * np.abs(gram).max()
        )
        np.testing.assert_allclose(np.sort(values), np.linalg.eigvalsh(gram), atol=1e-12 * m)
    assert taken[True] > 50 and taken[False] > 50  # both paths exercised
