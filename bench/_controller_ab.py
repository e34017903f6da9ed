"""A/B of the controller cycle: this checkout's ``StepController.command`` against another
checkout's (``--baseline DIR``, e.g. the main branch's work tree), in the same process.
Not one of ``make bench``'s figures (the leading underscore: it needs a second checkout);
run it as ``.venv/bin/python bench/_controller_ab.py --baseline ../main``.

The same step, model and configurations as ``bench/controller.py`` (its harness: the visited
configurations, warm-up, the interleaved timing with the garbage collector frozen), for the
DLS mode with collisions, the QP mode with collisions and the DLS mode without collision
geometry. The baseline's package is imported under another name (``symbolink_baseline``) from
``DIR``; its absolute imports of ``symbolink.core`` use this checkout's core. The two series of
a mode alternate block by block, so that a shared machine's load falls on both alike. Prints a
table and, last, a JSON line: per series wall-time median, p99 and p99.9 [µs] (``us``), the
same of the thread's CPU time (``cpu_us``), and per mode ``ratio`` = this checkout's wall
median / the baseline's.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
from _timing import percentiles
from symbolink.controller import ExecutionOptions, StepController, load_robot, load_scene

from controller import SAMPLES, WARMUP, approach_step, interleaved, visited_configurations

MODES = {"dls": {}, "qp": {"mode": "qp"}, "no_collisions": {"collisions": False}}


def load_baseline(directory: Path):
    """The package at ``directory`` (a symbolink checkout) imported as ``symbolink_baseline``."""
    init = directory / "__init__.py"
    if not init.is_file():
        raise SystemExit(f"--baseline {directory}: no __init__.py there (not a checkout)")
    spec = importlib.util.spec_from_file_location(
        "symbolink_baseline", init, submodule_search_locations=[str(directory)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["symbolink_baseline"] = module
    spec.loader.exec_module(module)
    return importlib.import_module("symbolink_baseline.controller")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", type=Path, required=True, help="another checkout's root")
    args = parser.parse_args()
    baseline = load_baseline(args.baseline.resolve())
    robot, scene, step = load_robot(), load_scene(), approach_step()
    start = np.array(scene.q_start)
    controller = StepController(step, robot, scene, ExecutionOptions())
    configurations = visited_configurations(controller, robot, start, WARMUP + SAMPLES)
    warm, timed = configurations[:WARMUP], configurations[WARMUP:]
    base_robot, base_scene = baseline.load_robot(), baseline.load_scene()
    functions = {}
    for mode, options in MODES.items():
        functions[f"new_{mode}"] = StepController(
            step, robot, scene, ExecutionOptions(**options)
        ).command
        functions[f"baseline_{mode}"] = baseline.StepController(
            step, base_robot, base_scene, baseline.ExecutionOptions(**options)
        ).command
    for fn in functions.values():
        for q in warm:
            fn(q)
    series, cpu = interleaved(functions, timed, previous=warm[-1])
    stats = {name: percentiles(values) for name, values in series.items()}
    cpu_stats = {name: percentiles(values) for name, values in cpu.items()}
    print(f"A/B against {args.baseline}: {SAMPLES} configurations, median / p99 / p99.9 µs")
    for name, figures in stats.items():
        print(f"{name:24} {figures['median']:9.1f} {figures['p99']:9.1f} {figures['p999']:9.1f}")
    ratios = {
        mode: round(stats[f"new_{mode}"]["median"] / stats[f"baseline_{mode}"]["median"], 3)
        for mode in MODES
    }
    print("new / baseline median: " + ", ".join(f"{m} {r:.3f}" for m, r in ratios.items()))
    print("thread CPU time (time.thread_time_ns, without preemption), median / p99 / p99.9 µs")
    for name, figures in cpu_stats.items():
        print(f"{name:24} {figures['median']:9.1f} {figures['p99']:9.1f} {figures['p999']:9.1f}")
    print(json.dumps({"name": "controller_ab", "us": stats, "ratio": ratios, "cpu_us": cpu_stats}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
