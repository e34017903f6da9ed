"""Safety over many random runs: joint limits never crossed, velocity limits never exceeded,
no NaN — whatever the start and the constraint. ``bench/controller_safety.py`` runs more."""

from __future__ import annotations

import math

import numpy as np
import pytest
from symbolink.controller import ExecutionOptions, StepController, load_panda
from symbolink.core import ConstraintSet, Linkage

RUNS = 200
CYCLES = 40  # 0.2 s each at 200 Hz


def random_step(make_chain, rng: np.random.Generator) -> ConstraintSet:
    """One to three chains with random (often unreachable) ranges on random objects."""
    constraints = []
    # one linkage per object, as the knowledge base chooses it (ConstraintSet.build groups
    # chains by tool, object and priority only)
    linkages = {
        obj: Linkage.CYLINDRICAL if rng.random() < 0.6 else Linkage.CARTESIAN
        for obj in ("oven", "pancake", "world")
    }
    for k in range(rng.integers(1, 4)):
        obj = ["oven", "pancake", "world"][rng.integers(3)]
        linkage = linkages[obj]
        ranges = {}
        for axis in rng.choice(linkage.axes, size=rng.integers(1, 5), replace=False):
            if axis in ("distance",):
                lo = rng.uniform(0.0, 1.2)
            elif axis in ("x", "y", "z", "height"):
                lo = rng.uniform(-1.0, 1.0)
            else:
                lo = rng.uniform(-math.pi, math.pi)
            ranges[str(axis)] = (lo, lo + rng.uniform(0.0, 0.3))
        constraints.append(
            make_chain(linkage, obj, ranges, priority=int(rng.integers(0, 2)), action=f"c{k}")
        )
    step = ConstraintSet.build("random", constraints)
    return step


def random_start(robot, rng: np.random.Generator) -> np.ndarray:
    q = rng.uniform(robot.q_lower, robot.q_upper)
    # a third of the joints start at, or within a hair of, a limit
    for i in np.flatnonzero(rng.random(robot.nq) < 0.33):
        inside = rng.choice([0.0, 1e-9, 1e-3])
        q[i] = robot.q_lower[i] + inside if rng.random() < 0.5 else robot.q_upper[i] - inside
    return q


def check_runs(robot, scene, make_chain, runs: int, cycles: int, seed: int) -> dict[str, float]:
    """Run ``runs`` random steps ``cycles`` cycles each, asserting the safety invariants."""
    rng = np.random.default_rng(seed)
    options = ExecutionOptions(gain=float(rng.choice([1.0, 4.0, 50.0])))
    dt = options.dt
    lower, upper, v_max = robot.q_lower, robot.q_upper, robot.velocity_limit
    worst_speed = 0.0
    done = 0
    while done < runs:
        step = random_step(make_chain, rng)
        if not step.compatible:
            continue
        done += 1
        controller = StepController(step, robot, scene, options)
        q = random_start(robot, rng)
        for _ in range(cycles):
            qdot = controller.command(q)
            assert np.isfinite(qdot).all()
            assert np.all(np.abs(qdot) <= v_max * (1 + 1e-12))
            q_next = q + qdot * dt
            # clamping keeps the integrated configuration inside the limits (up to rounding)
            assert np.all(q_next >= lower - 1e-12) and np.all(q_next <= upper + 1e-12)
            q = np.clip(q_next, lower, upper)  # what the executor integrates
            worst_speed = max(worst_speed, float(np.max(np.abs(qdot) / v_max)))
    return {"worst_speed_ratio": worst_speed}


def test_random_runs_respect_the_limits(robot, scene, make_chain):
    summary = check_runs(robot, scene, make_chain, RUNS, CYCLES, seed=2024)
    # the limits were actually exercised: some run went at full speed
    assert summary["worst_speed_ratio"] == pytest.approx(1.0)


def test_random_runs_on_the_panda(scene, make_chain):
    panda = load_panda()
    panda_scene = scene.with_robot(
        q_start=panda.neutral, tool_frames={"spatula.blade": "panda_hand_tcp"}
    )
    check_runs(panda, panda_scene, make_chain, RUNS // 4, CYCLES, seed=7)


def test_the_executor_never_leaves_the_limits(robot, scene, make_chain):
    """Through ``execute``: a trajectory recorded every cycle stays inside the limits."""
    from symbolink.controller import execute

    rng = np.random.default_rng(99)
    options = ExecutionOptions(step_timeout=0.3, record_every=0.0, gain=20.0)
    for _ in range(10):
        step = random_step(make_chain, rng)
        if not step.compatible:
            continue
        report = execute([step], robot, scene, options, q_start=random_start(robot, rng))
        q = report.steps[0].trajectory.q
        assert np.all(q >= robot.q_lower) and np.all(q <= robot.q_upper)
        speed = np.abs(np.diff(q, axis=0)) / options.dt
        assert np.all(speed <= robot.velocity_limit * (1 + 1e-9))
