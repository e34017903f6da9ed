"""What the slowest 1 % and 0.1 % of the DLS cycles of ``bench/controller.py`` are.

Not one of ``make bench``'s figures (the leading underscore): an analysis. The same step, model
and configurations as ``bench/controller.py``. Two passes over the 4,000 timed configurations,
each time with a fresh controller warmed on the same 500 configurations (so that the broad
phase's state, and therefore the work of every cycle, is the same in every pass):

1. **classification**, the controller instrumented: per cycle whether some joint is in an
   Eq. 4 band, how many pair distances coal computed in the broad phase, whether the dampers'
   screen flagged a row, the projection's outcome (unchanged, closed form, daqp), how many
   pairs the one-cycle look-ahead queried and how many halvings it took;
2. **timing**, ``--repeats`` times, not instrumented: wall time (``perf_counter_ns``) and the
   thread's CPU time (``thread_time_ns``) of every cycle, the garbage collector frozen (as
   ``bench/controller.py`` does). ``--interleave`` also runs the bench's other series (QP, no
   geometry, Pink, mink) in blocks of 100 between ours, as ``bench/controller.py`` does.

Per configuration the median over the repeats of its CPU time is its deterministic cost; a
sample's wall time above its configuration's median CPU time by more than ``--preempt`` µs
counts as preempted. Prints the classes of the top 1 % / 0.1 % (of all samples, and of the
per-configuration costs) and, last, a JSON line.

``--baseline DIR`` (another checkout, imported as ``bench/_controller_ab.py`` does) instead
compares the per-configuration costs of the two controllers: ``--repeats`` passes of each over
the same configurations, not interleaved with other series, the two alternating pass by pass
(fresh controllers warmed the same way); prints the cost percentiles of both, the median cost
of each class (this checkout's classification) in both and, last, a JSON line.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np
from _timing import percentiles
from symbolink.controller import ExecutionOptions, StepController, load_robot, load_scene

from controller import (
    BLOCK,
    SAMPLES,
    WARMUP,
    approach_step,
    time_calls,
    visited_configurations,
)


def instrumented(controller: StepController, record: dict) -> None:
    """Wrap the damper calls of ``controller`` so that each cycle's work lands in ``record``
    (the caller clears it before each cycle)."""
    safety, dampers = controller.safety, controller.safety.dampers
    measure, screen, damped = dampers.measure, dampers.screen, dampers.damped
    trial, projected = dampers.trial_fraction, safety._projected

    def measure_(data, q=None):
        before = dampers.queries
        out = measure(data, q)
        record["measured"] = dampers.queries - before
        record["active"] = dampers.active_count
        return out

    def screen_(*args):
        needed, near = screen(*args)
        record["needed"] = needed
        return needed, near

    def damped_(*args):
        x, outcome, near = damped(*args)
        record["outcome"] = ("unchanged", "closed", "daqp")[outcome]
        return x, outcome, near

    def trial_(q, qdot, dt, count):
        before = dampers.queries
        alpha = trial(q, qdot, dt, count)
        record["lookahead_pairs"] = count
        record["lookahead_queries"] = dampers.queries - before
        record["alpha"] = alpha
        return alpha

    def projected_(*args):
        record["daqp_calls"] = record.get("daqp_calls", 0) + 1
        return projected(*args)

    dampers.measure, dampers.screen, dampers.damped = measure_, screen_, damped_
    dampers.trial_fraction, safety._projected = trial_, projected_


def warmed(step, robot, scene, warm, **options) -> StepController:
    controller = StepController(step, robot, scene, ExecutionOptions(**options))
    for q in warm:
        controller.command(q)
    return controller


def classify(step, robot, scene, warm, timed) -> list[dict]:
    """Per timed configuration, what its cycle did (module docstring, pass 1)."""
    controller = warmed(step, robot, scene, warm)
    distance = controller.options.joint_limit_distance
    record: dict = {}
    instrumented(controller, record)
    out = []
    for q in timed:
        record.clear()
        controller.command(q)
        band = bool(((q < robot.q_lower + distance) | (q > robot.q_upper - distance)).any())
        out.append({"band": band, **record})
    return out


def label(record: dict) -> str:
    """A cycle's class: band or not, the projection's outcome, the look-ahead's queries."""
    parts = ["band" if record["band"] else "free"]
    parts.append(f"m{min(record.get('measured', 0), 9)}")
    outcome = record.get("outcome")
    if outcome:
        parts.append(outcome)
    elif record.get("needed"):
        parts.append("needed?")
    queries = record.get("lookahead_queries", 0)
    if queries:
        parts.append(f"look{queries}")
    return "/".join(parts)


def timing(step, robot, scene, warm, timed, repeats: int, interleave: bool, settle: bool):
    """Wall and CPU time [µs] (repeats, configurations) of the DLS cycle, fresh controller
    each repeat; with ``interleave`` the bench's other series run in blocks between ours."""
    from _ik_baselines import mink_step, pink_step

    n = len(timed)
    wall, cpu = np.empty((repeats, n)), np.empty((repeats, n))
    faults = np.zeros((repeats, n))
    dt = ExecutionOptions().dt
    for r in range(repeats):
        ours = warmed(step, robot, scene, warm).command
        others = {}
        if interleave:
            others = {
                "qp": warmed(step, robot, scene, warm, mode="qp").command,
                "free": warmed(step, robot, scene, warm, collisions=False).command,
                "pink": pink_step(robot, timed[-1], dt)[0],
                "mink": mink_step(robot, timed[-1], dt)[0],
            }
        block = BLOCK if interleave else n
        for start in range(0, n, block):
            chunk = timed[start : start + block]
            stop = start + len(chunk)
            again = (timed[start - 1] if start else warm[-1]) if settle else None
            wall[r, start:stop] = time_calls(
                ours,
                chunk,
                cpu[r, start:stop],
                None if again is None else (ours, again),
                faults[r, start:stop],
            )
            for fn in others.values():
                time_calls(fn, chunk, np.empty(len(chunk)), None if again is None else (fn, again))
    return wall, cpu, faults


def summary(records, wall, cpu, faults, preempt: float) -> dict:
    """The classes of the slowest cycles, by sample and by configuration."""
    labels = np.array([label(r) for r in records])
    cost = np.median(cpu, axis=0)  # per configuration: its deterministic cost [µs]
    out: dict = {"classes": {}, "top": {}}
    for name in sorted(set(labels)):
        mask = labels == name
        out["classes"][name] = {
            "share": round(float(mask.mean()), 4),
            "cpu_median_us": round(float(np.median(cost[mask])), 1),
            "cpu_max_us": round(float(cost[mask].max()), 1),
        }
    flat_wall, flat_cpu = wall.ravel(), cpu.ravel()
    flat_labels = np.tile(labels, wall.shape[0])
    flat_cost = np.tile(cost, wall.shape[0])
    preempted = flat_wall - flat_cost > preempt
    flat_faults = faults.ravel()
    first = np.zeros(wall.shape[1], dtype=bool)
    first[::BLOCK] = True
    flat_first = np.tile(first, wall.shape[0])
    for fraction, key in ((0.01, "p99"), (0.001, "p999")):
        for name, values in (("wall", flat_wall), ("cpu", flat_cpu)):
            limit = np.quantile(values, 1 - fraction)
            top = values >= limit
            classes = Counter(flat_labels[top].tolist()).most_common(6)
            out["top"][f"{name}_{key}"] = {
                "threshold_us": round(float(limit), 1),
                "preempted_share": round(float(preempted[top].mean()), 3),
                "jitter_share": round(float((flat_cpu[top] - flat_cost[top] > preempt).mean()), 3),
                "faulted_share": round(float((flat_faults[top] > 0).mean()), 3),
                "first_in_block_share": round(float(flat_first[top].mean()), 3),
                "classes": {k: round(v / top.sum(), 3) for k, v in classes},
            }
        limit = np.quantile(cost, 1 - fraction)
        classes = Counter(labels[cost >= limit].tolist()).most_common(6)
        out["top"][f"cost_{key}"] = {
            "threshold_us": round(float(limit), 1),
            "classes": {k: v for k, v in classes},
        }
    slowest = np.argsort(-cost)[:10]  # the ten most expensive configurations
    out["slowest"] = [
        {"index": int(i), "class": str(labels[i]), "cpu_us": round(float(cost[i]), 1)}
        for i in slowest
    ]
    # median CPU time [µs] by position in the bench's blocks (--interleave: after the others)
    out["cpu_by_position_us"] = {
        str(p): round(float(np.median(cpu[:, p::BLOCK])), 1) for p in (0, 1, 2, 5, 10, 20, 50)
    }
    out["wall_us"], out["cpu_us"] = percentiles(flat_wall), percentiles(flat_cpu)
    out["cost_us"] = percentiles(cost)
    out["preempted_share"] = round(float(preempted.mean()), 4)
    out["faulted_share"] = round(float((flat_faults > 0).mean()), 4)
    out["cpu_with_fault_us"] = percentiles(flat_cpu[flat_faults > 0]) if flat_faults.any() else {}
    out["cpu_without_fault_us"] = percentiles(flat_cpu[flat_faults == 0])
    return out


def cost_ab(step, robot, scene, warm, timed, labels, baseline_dir, repeats: int) -> dict:
    """Per-configuration CPU cost [µs] of this checkout's DLS cycle and the baseline's
    (module docstring, ``--baseline``), overall and per class."""
    from _controller_ab import load_baseline

    baseline = load_baseline(baseline_dir)
    base_robot, base_scene = baseline.load_robot(), baseline.load_scene()

    def fresh(new: bool):
        if new:
            return warmed(step, robot, scene, warm).command
        controller = baseline.StepController(
            step, base_robot, base_scene, baseline.ExecutionOptions()
        )
        for q in warm:
            controller.command(q)
        return controller.command

    cpu = {True: np.empty((repeats, len(timed))), False: np.empty((repeats, len(timed)))}
    for r in range(repeats):
        for new in (True, False) if r % 2 == 0 else (False, True):
            fn = fresh(new)
            time_calls(fn, timed, cpu[new][r], (fn, warm[-1]))
    cost = {"new": np.median(cpu[True], axis=0), "baseline": np.median(cpu[False], axis=0)}
    out: dict = {name: percentiles(values) for name, values in cost.items()}
    out["classes"] = {}
    for name in sorted(set(labels), key=lambda n: -(labels == n).sum()):
        mask = labels == name
        out["classes"][name] = {
            "share": round(float(mask.mean()), 4),
            "new_us": round(float(np.median(cost["new"][mask])), 1),
            "baseline_us": round(float(np.median(cost["baseline"][mask])), 1),
        }
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--preempt", type=float, default=20.0, help="µs of wall above CPU")
    parser.add_argument("--interleave", action="store_true")
    parser.add_argument(
        "--no-settle", action="store_true", help="no untimed repeat before each block (old)"
    )
    parser.add_argument("--baseline", type=Path, help="compare costs with another checkout")
    args = parser.parse_args()
    robot, scene, step = load_robot(), load_scene(), approach_step()
    controller = StepController(step, robot, scene, ExecutionOptions())
    configurations = visited_configurations(
        controller, robot, np.array(scene.q_start), WARMUP + SAMPLES
    )
    warm, timed = configurations[:WARMUP], configurations[WARMUP:]
    records = classify(step, robot, scene, warm, timed)
    if args.baseline is not None:
        labels = np.array([label(r) for r in records])
        result = cost_ab(
            step, robot, scene, warm, timed, labels, args.baseline.resolve(), args.repeats
        )
        print(f"per-configuration CPU cost µs: new {result['new']}, baseline {result['baseline']}")
        for name, figures in list(result["classes"].items())[:16]:
            print(f"{name:32} {figures}")
        print(json.dumps({"name": "controller_cost_ab", **result}))
        return 0
    wall, cpu, faults = timing(
        step, robot, scene, warm, timed, args.repeats, args.interleave, not args.no_settle
    )
    result = summary(records, wall, cpu, faults, args.preempt)
    for name, figures in result["classes"].items():
        print(f"{name:32} {figures}")
    for name, figures in result["top"].items():
        print(f"{name:10} {figures}")
    print("slowest configurations:", result["slowest"])
    print(f"cost (per-configuration median CPU) µs: {result['cost_us']}")
    print(f"median CPU by position in a block µs: {result['cpu_by_position_us']}")
    print(json.dumps({"name": "controller_tail", **result}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
