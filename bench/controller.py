"""Controller figures: time per control cycle of ``StepController.command`` against Pink.

The step is the pancake approach (SPEC §8) with hand-written numbers: three chains on the
bundled 7-DOF LWR4+ — ``pitch`` on the oven's cylindrical chain, ``roll`` + ``yaw`` on the
world chain, ``height`` + ``distance`` on the pancake chain. The configurations timed are the
ones the controller itself visits while executing the step from several starts (a realistic
mix: far from and close to the ranges, joint-limit term on and off).

The table also splits ours by whether some joint is within the joint-limit activation
distance (Eq. 4 active: the null-space projection needs one eigen-decomposition more).

On the same model and the same configurations, one step of Pink (``pin-pink`` with
``solver="daqp"``): ``configuration.update(q)`` (its kinematics, as ours includes them) and
``pink.solve_ik`` with one ``FrameTask`` on the same tool frame (a six-row task; our three
chains weight five rows), its default configuration and velocity limits, damping 1e-6.
``pink_solve_only`` is ``solve_ik`` without the kinematics update.

Timing: ``time.perf_counter_ns`` per call, after warm-up, with the garbage collector frozen
and disabled during sampling (as a real-time loop would), on the machine ``make bench`` runs
on. Both of ours check collisions (the default): every cycle coal's distances of all checked
pairs (``collision_pairs``), dampers where a pair is close. ``qp_us``: the QP mode
(lexicographic QP through qpsolvers/daqp, hard bounds and dampers) on the same configurations.
``mink_us`` is null: mink is not installed here (it needs MuJoCo and an MJCF model).
Targets: ours (DLS) <= 0.35x Pink's median, p99 <= 2x median, p99.9 <= 100 µs;
``ratio_qp_pink`` <= 1.0. Last line: JSON.
"""

from __future__ import annotations

import gc
import json
import math
import sys
import time

import numpy as np
from _timing import percentiles
from symbolink.controller import ExecutionOptions, StepController, load_robot, load_scene
from symbolink.core import (
    ConstraintSet,
    ConstraintSource,
    Linkage,
    LinkageConstraint,
    Mode,
    SymbolicConstraint,
)

SAMPLES = 4000
WARMUP = 500
TOOL = "spatula.blade"
#: Pink's Tikhonov damping. Its default (1e-12) leaves daqp without a solution at about one
#: configuration in ten (the Hessian of a 6-row task on 7 joints is singular); 1e-6 never fails.
PINK_DAMPING = 1e-6


def _chain(obj: str, ranges: dict[str, tuple[float, float]], action: str, mode: Mode):
    linkage = Linkage.CYLINDRICAL
    positions = np.tile([-math.inf, math.inf], (6, 1))
    weights = np.zeros(6)
    for axis, bounds in ranges.items():
        positions[linkage.axes.index(axis)] = bounds
        weights[linkage.axes.index(axis)] = 1
    source = ConstraintSource(SymbolicConstraint(action, TOOL, obj, mode), ())
    free = np.tile([-math.inf, math.inf], (6, 1))
    return LinkageConstraint(linkage, TOOL, obj, positions, free, weights, (source,))


def approach_step() -> ConstraintSet:
    return ConstraintSet.build(
        "approach",
        [
            _chain("oven", {"pitch": (-0.2, 0.2)}, "point towards", Mode.KEEP),
            _chain(
                "world", {"roll": (-0.05, 0.05), "yaw": (-0.05, 0.05)}, "keep horizontal", Mode.KEEP
            ),
            _chain(
                "pancake",
                {"height": (0.0, 0.01), "distance": (0.10, 0.12)},
                "move next to",
                Mode.MOVE,
            ),
        ],
    )


def visited_configurations(controller: StepController, robot, q_start, count: int):
    """Configurations of closed-loop executions from perturbed starts, until ``count``."""
    rng = np.random.default_rng(0)
    dt = controller.options.dt
    out: list[np.ndarray] = []
    while len(out) < count:
        q = np.clip(q_start + rng.normal(0.0, 0.15, robot.nq), robot.q_lower, robot.q_upper)
        for _ in range(400):
            out.append(q.copy())
            qdot = controller.command(q)
            if controller.complete:
                break
            q = np.clip(q + qdot * dt, robot.q_lower, robot.q_upper)
    return out[:count]


def time_calls(fn, arguments) -> np.ndarray:
    clock = time.perf_counter_ns
    out = np.empty(len(arguments))
    gc.collect()
    gc.freeze()
    gc.disable()
    try:
        for i, argument in enumerate(arguments):
            start = clock()
            fn(argument)
            out[i] = (clock() - start) / 1000.0
    finally:
        gc.enable()
        gc.unfreeze()
    return out


def main() -> int:
    import pink
    from pink.exceptions import NoSolutionFound
    from pink.tasks import FrameTask

    robot = load_robot()
    scene = load_scene()
    step = approach_step()
    controller = StepController(step, robot, scene, ExecutionOptions())
    q_start = np.array(scene.q_start)
    configurations = visited_configurations(controller, robot, q_start, WARMUP + SAMPLES)

    # Pink on the same model: a 6-D frame task towards a pose that satisfies the step
    final = configurations[-1]
    configuration = pink.Configuration(robot.model, robot.model.createData(), final)
    task = FrameTask(TOOL, position_cost=1.0, orientation_cost=1.0)
    task.set_target(configuration.get_transform_frame_to_world(TOOL).copy())
    dt = controller.options.dt

    failures = [0]

    def pink_solve(q):
        try:
            return pink.solve_ik(
                configuration, [task], dt, solver="daqp", damping=PINK_DAMPING, safety_break=False
            )
        except NoSolutionFound:  # daqp gives up at some configurations on a joint limit
            failures[0] += 1
            return None

    def pink_step(q):
        configuration.update(q)
        return pink_solve(q)

    warm, timed = configurations[:WARMUP], configurations[WARMUP:]
    for q in warm:
        controller.command(q)
        pink_step(q)
    ours = time_calls(controller.command, timed)
    # the QP mode on the same step and configurations, collision pairs included
    qp_controller = StepController(step, robot, scene, ExecutionOptions(mode="qp"))
    for q in warm:
        qp_controller.command(q)
    qp = time_calls(qp_controller.command, timed)
    dampers = controller.safety.dampers
    collision_pairs = 0 if dampers is None else dampers.size
    failures[0] = 0
    theirs = time_calls(pink_step, timed)
    pink_failures = failures[0]
    configuration.update(final)
    solve_only = time_calls(pink_solve, timed)

    # ours split by whether some joint is inside an Eq. 4 band (joint-limit term in the null
    # space: one eigen-decomposition more) — the two modes of its distribution
    distance = controller.options.joint_limit_distance
    in_band = np.array(
        [
            bool(((q < robot.q_lower + distance) | (q > robot.q_upper - distance)).any())
            for q in timed
        ]
    )
    stats = {
        "ours (StepController.command)": percentiles(ours),
        f"  no joint in a band ({(~in_band).mean():.0%})": percentiles(ours[~in_band]),
        f"  some joint in a band ({in_band.mean():.0%})": percentiles(ours[in_band]),
        "ours, QP mode (lexicographic, daqp)": percentiles(qp),
        "pink update + solve_ik (daqp)": percentiles(theirs),
        "pink solve_ik only": percentiles(solve_only),
    }
    print(
        f"controller cycle, {len(timed)} samples after {WARMUP} warm-up, 7-DOF LWR4+, "
        "pancake approach (3 chains)"
    )
    print(f"{'':34} {'median µs':>10} {'p99 µs':>10} {'p99.9 µs':>10}")
    for name, figures in stats.items():
        print(f"{name:34} {figures['median']:10.1f} {figures['p99']:10.1f} {figures['p999']:10.1f}")
    ours_stats, pink_stats = (
        stats["ours (StepController.command)"],
        stats["pink update + solve_ik (daqp)"],
    )
    ratio = ours_stats["median"] / pink_stats["median"]
    print(f"pink found no solution at {pink_failures} of {len(timed)} configurations (timed too)")
    print(f"ratio ours/pink (median): {ratio:.2f}   (target <= 0.5)")
    print(f"ours p99/median: {ours_stats['p99'] / ours_stats['median']:.2f}   (target <= 2)")
    print(f"ours p99.9: {ours_stats['p999']:.1f} µs   (target <= 100)")
    qp_stats = stats["ours, QP mode (lexicographic, daqp)"]
    ratio_qp = qp_stats["median"] / pink_stats["median"]
    print(f"ratio qp/pink (median): {ratio_qp:.2f}   (target <= 1.0; {collision_pairs} pairs)")
    print("mink: not measured (not installed here: it needs MuJoCo and an MJCF model)")
    print(
        json.dumps(
            {
                "name": "controller",
                "ours_us": ours_stats,
                "pink_us": pink_stats,
                "pink_solve_only_us": stats["pink solve_ik only"],
                "qp_us": qp_stats,
                "mink_us": None,
                "collision_pairs": collision_pairs,
                "ratio_qp_pink": round(ratio_qp, 3),
                "ratio_median": round(ratio, 3),
                "pink_failures": pink_failures,
                "joint_limit_band_fraction": round(float(in_band.mean()), 3),
                "baseline": "pink+daqp",
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
