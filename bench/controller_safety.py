"""Controller safety over many random runs: joint limits, velocity limits, NaN.

``RUNS`` random steps (one to three chains with random, often unreachable ranges on the
scene's objects, random priorities and gains) from random starts (a third of the joints at or
within a hair of a limit) on the bundled LWR4+, ``CYCLES`` control cycles each, integrated as
the executor does. Counted: commands above a velocity limit, integrated configurations beyond a
position limit (before the executor's final clip, tolerance 1e-12 rad), non-finite commands.
All three must be 0. Figures, not pass/fail; the test suite runs a smaller version
(``tests/controller/test_safety.py``). Last line: JSON.
"""

from __future__ import annotations

import json
import math
import sys
import time

import numpy as np
from symbolink.controller import ExecutionOptions, StepController, load_robot, load_scene
from symbolink.core import (
    ConstraintSet,
    ConstraintSource,
    Linkage,
    LinkageConstraint,
    Mode,
    SymbolicConstraint,
)

RUNS = 1500
CYCLES = 100
OBJECTS = ("oven", "pancake", "world")


def random_constraint(rng, linkage: Linkage, obj: str, k: int) -> LinkageConstraint:
    positions = np.tile([-math.inf, math.inf], (6, 1))
    weights = np.zeros(6)
    for axis in rng.choice(linkage.axes, size=rng.integers(1, 5), replace=False):
        i = linkage.axes.index(str(axis))
        if axis == "distance":
            lo = rng.uniform(0.0, 1.2)
        elif axis in ("x", "y", "z", "height"):
            lo = rng.uniform(-1.0, 1.0)
        else:
            lo = rng.uniform(-math.pi, math.pi)
        positions[i] = (lo, lo + rng.uniform(0.0, 0.3))
        weights[i] = 1
    priority = int(rng.integers(0, 2))
    source = ConstraintSource(
        SymbolicConstraint(f"c{k}", "spatula.blade", obj, Mode.MOVE, None, priority), ()
    )
    free = np.tile([-math.inf, math.inf], (6, 1))
    return LinkageConstraint(
        linkage, "spatula.blade", obj, positions, free, weights, (source,), priority
    )


def random_step(rng) -> ConstraintSet:
    linkages = {
        obj: Linkage.CYLINDRICAL if rng.random() < 0.6 else Linkage.CARTESIAN for obj in OBJECTS
    }
    constraints = []
    for k in range(rng.integers(1, 4)):
        obj = OBJECTS[rng.integers(len(OBJECTS))]
        constraints.append(random_constraint(rng, linkages[obj], obj, k))
    return ConstraintSet.build("random", constraints)


def random_start(robot, rng) -> np.ndarray:
    q = rng.uniform(robot.q_lower, robot.q_upper)
    for i in np.flatnonzero(rng.random(robot.nq) < 0.33):
        inside = rng.choice([0.0, 1e-9, 1e-3])
        q[i] = robot.q_lower[i] + inside if rng.random() < 0.5 else robot.q_upper[i] - inside
    return q


def main() -> int:
    robot = load_robot()
    scene = load_scene()
    rng = np.random.default_rng(20240601)
    lower, upper, v_max = robot.q_lower, robot.q_upper, robot.velocity_limit
    over_speed = over_limit = not_finite = runs = cycles = 0
    worst_speed = worst_excursion = 0.0
    started = time.perf_counter()
    while runs < RUNS:
        step = random_step(rng)
        if not step.compatible:
            continue
        gain = float(rng.choice([1.0, 4.0, 50.0]))
        options = ExecutionOptions(gain=gain)
        controller = StepController(step, robot, scene, options)
        q = random_start(robot, rng)
        runs += 1
        for _ in range(CYCLES):
            qdot = controller.command(q)
            cycles += 1
            if not np.isfinite(qdot).all():
                not_finite += 1
                break
            speed = float(np.max(np.abs(qdot) / v_max))
            worst_speed = max(worst_speed, speed)
            over_speed += speed > 1 + 1e-12
            q_next = q + qdot * options.dt
            excursion = float(max(np.max(lower - q_next), np.max(q_next - upper), 0.0))
            worst_excursion = max(worst_excursion, excursion)
            over_limit += excursion > 1e-12
            q = np.clip(q_next, lower, upper)
    elapsed = time.perf_counter() - started
    print(f"{runs} random runs x {CYCLES} cycles = {cycles} cycles in {elapsed:.1f} s")
    print(f"{'commands above a velocity limit':40} {over_speed:8d}")
    print(f"{'configurations beyond a position limit':40} {over_limit:8d}")
    print(f"{'non-finite commands':40} {not_finite:8d}")
    print(f"{'worst |qdot| / v_max':40} {worst_speed:8.4f}")
    print(f"{'worst excursion beyond a limit [rad]':40} {worst_excursion:8.2e}")
    print(
        json.dumps(
            {
                "name": "controller_safety",
                "runs": runs,
                "cycles": cycles,
                "velocity_violations": over_speed,
                "position_violations": over_limit,
                "non_finite": not_finite,
                "worst_speed_ratio": round(worst_speed, 6),
                "worst_excursion_rad": worst_excursion,
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
