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
on; the five series are interleaved in blocks of 100 configurations (each in order), so that
a shared machine's load falls on all of them alike, and before its block each series repeats
its last configuration once, untimed (so that no timed call is the first after the other
series' 400 calls: a control loop runs its cycle cycle after cycle; ``interleaved``).
Both of ours check collisions (the default): coal's distances of the pairs the broad phase
flags among ``collision_pairs``, dampers where a pair is close, the look-ahead near a shape.
``qp_us``: the QP mode (lexicographic QP through daqp, hard bounds and dampers) on the same
configurations; ``ours_no_collisions_us``: the DLS mode with ``collisions=False``
(the kernel alone).
``mink_us``: one step of mink (``mink==1.3.0``, ``solver="daqp"``, the same damping) on the
same arm compiled by MuJoCo's URDF importer from the bundled URDF (its forward kinematics equal
Pinocchio's; visuals discarded, fixed links kept as bodies): ``configuration.update(q)`` and
``mink.solve_ik`` with one ``FrameTask`` on the blade body and its configuration and velocity
limits, no collision avoidance. Targets: ours (DLS) <= 0.35x Pink's median, p99 <= 2x median,
p99.9 <= 100 µs; ``ratio_qp_pink`` <= 1.0. The machine may be shared while it runs (the figures
in docs/ say so where it was). The targets are judged on the wall times above; ``cpu_us`` adds,
per series, the calling thread's CPU time of each call (``time.thread_time_ns``), which leaves
out the time the thread was preempted, to tell a loaded machine's tail from our own.
``ours_in_a_row_us`` (information, not a target's figure): ours again, a fresh controller
warmed the same way, timed on all configurations in a row with no other series between its
cycles (the harness before the series were interleaved): what the interleaved figures add to
it is the cold caches of each block's first cycles after the other series' calls.
``ours_same_configuration_us`` (information): the five series interleaved as above once more,
each on one configuration in every call (the one of ours' median time in the judged pass):
identical work, so its spread
is the machine's (interrupts, other tenants, cold caches after the other series' blocks), not
the controller's.
``bench/_controller_ab.py --baseline DIR`` times this cycle against another checkout's.
Last line: JSON.
"""

from __future__ import annotations

import gc
import json
import math
import resource
import sys
import time

import numpy as np
from _controller_report import report
from _ik_baselines import TOOL, mink_step, pink_step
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
#: configurations per block of the interleaved timing
BLOCK = 100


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


def time_calls(
    fn, arguments, cpu: np.ndarray | None = None, settle=None, faults: np.ndarray | None = None
) -> np.ndarray:
    """Wall time [µs] of ``fn`` on each argument; ``cpu`` (same length), if given, receives the
    calling thread's CPU time [µs] of each call (``time.thread_time_ns``, read outside the wall
    clock's window, so that it adds nothing to the wall figure). ``settle`` ``(call,
    argument)``: one untimed call after the collector's pass, before the timed ones.
    ``faults`` (same length), if given, receives each call's minor page faults (the thread's
    ``getrusage``, also read outside the wall clock's window)."""
    clock, thread_clock = time.perf_counter_ns, time.thread_time_ns
    out = np.empty(len(arguments))
    gc.collect()
    gc.freeze()
    gc.disable()
    try:
        if settle is not None:
            settle[0](settle[1])
        for i, argument in enumerate(arguments):
            if faults is not None:
                faults_before = resource.getrusage(resource.RUSAGE_THREAD).ru_minflt
            if cpu is not None:
                cpu_start = thread_clock()
            start = clock()
            fn(argument)
            out[i] = (clock() - start) / 1000.0
            if cpu is not None:
                cpu[i] = (thread_clock() - cpu_start) / 1000.0
            if faults is not None:
                faults[i] = resource.getrusage(resource.RUSAGE_THREAD).ru_minflt - faults_before
    finally:
        gc.enable()
        gc.unfreeze()
    return out


def interleaved(
    functions: dict, arguments, block: int = BLOCK, previous=None, settle: dict | None = None
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Each function timed on every argument, in blocks of ``block`` arguments taken in turn
    (function A on block 1, B on block 1, …, A on block 2, …), so that a shared machine's load
    falls on all of them alike; each function still sees the arguments in order. Wall times
    and thread CPU times [µs] per function.

    Before its block (after :func:`time_calls`' collector pass), each function is called once
    more, untimed, on the argument it saw last (``previous`` before the first block: the last
    warm-up argument), through ``settle[name]`` where given (the same function, its side
    counters kept): without it, the first timed call of every block came right after the
    collector's pass over every object and the other functions' 4 × ``block`` calls, with cold
    caches, and those 1 % of the samples made most of the p99 (bench/_controller_tail.py: 65 %
    of the slowest 1 % of ours by CPU time were such first calls). A control loop calls its
    controller cycle after cycle; the call repeats the controller's last state (the same
    configuration again)."""
    out = {name: np.empty(len(arguments)) for name in functions}
    cpu = {name: np.empty(len(arguments)) for name in functions}
    settle = settle or {}
    for start in range(0, len(arguments), block):
        chunk = arguments[start : start + block]
        stop = start + len(chunk)
        last = arguments[start - 1] if start else previous
        for name, fn in functions.items():
            again = None if last is None else (settle.get(name, fn), last)
            out[name][start:stop] = time_calls(fn, chunk, cpu[name][start:stop], again)
    return out, cpu


def _uncounted(fn, failures: list[int]):
    """``fn`` without adding to its ``failures`` counter (an untimed call)."""

    def call(q):
        count = failures[0]
        fn(q)
        failures[0] = count

    return call


def measure(robot, scene, step, timed, warm):
    """Every timed series on the same configurations: ours (DLS, QP), Pink, mink."""
    dt = ExecutionOptions().dt
    ours = {
        mode: StepController(step, robot, scene, ExecutionOptions(mode=mode))
        for mode in ("dls", "qp")
    }
    free = StepController(step, robot, scene, ExecutionOptions(collisions=False))
    dampers = ours["dls"].safety.dampers
    counts = {"collision_pairs": 0 if dampers is None else dampers.size}
    final = timed[-1]
    pink, pink_solve_only, configuration, pink_failures = pink_step(robot, final, dt)
    mink, mink_failures = mink_step(robot, final, dt)
    functions = {
        "dls": ours["dls"].command,
        "qp": ours["qp"].command,
        "dls_free": free.command,
        "pink": pink,
        "mink": mink,
    }
    for fn in functions.values():
        for q in warm:
            fn(q)
    pink_failures[0] = mink_failures[0] = 0
    settle = {"pink": _uncounted(pink, pink_failures), "mink": _uncounted(mink, mink_failures)}
    series, cpu = interleaved(functions, timed, previous=warm[-1], settle=settle)
    counts["cpu"] = cpu
    counts["pink_failures"], counts["mink_failures"] = pink_failures[0], mink_failures[0]
    configuration.update(final)
    series["pink_solve_only"] = time_calls(pink_solve_only, timed)
    in_a_row = StepController(step, robot, scene, ExecutionOptions())
    for q in warm:
        in_a_row.command(q)
    series["dls_in_a_row"] = time_calls(in_a_row.command, timed)
    # the machine's share of the spread: identical work in every call, the same protocol
    middle = timed[int(np.argsort(series["dls"])[len(timed) // 2])]  # a median-cost one
    same, _ = interleaved(functions, [middle] * len(timed), previous=middle, settle=settle)
    series["dls_same_configuration"] = same["dls"]
    return series, counts


def main() -> int:
    robot = load_robot()
    scene = load_scene()
    step = approach_step()
    controller = StepController(step, robot, scene, ExecutionOptions())
    configurations = visited_configurations(
        controller, robot, np.array(scene.q_start), WARMUP + SAMPLES
    )
    warm, timed = configurations[:WARMUP], configurations[WARMUP:]
    series, counts = measure(robot, scene, step, timed, warm)
    # ours split by whether some joint is inside an Eq. 4 band (joint-limit term in the null
    # space: one eigen-decomposition more) — the two modes of its distribution
    distance = controller.options.joint_limit_distance
    in_band = np.array(
        [
            bool(((q < robot.q_lower + distance) | (q > robot.q_upper - distance)).any())
            for q in timed
        ]
    )
    print(json.dumps(report(series, counts, in_band, len(timed), WARMUP)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
