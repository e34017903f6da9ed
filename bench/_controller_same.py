"""Whether this checkout's controller commands are bit-identical to another checkout's.

Not one of ``make bench``'s figures (the leading underscore: it needs a second checkout); run
it as ``.venv/bin/python bench/_controller_same.py --baseline ../main``. The baseline is
imported as ``bench/_controller_ab.py`` does (``symbolink_baseline``, in the same process).

On the configurations of ``bench/controller.py`` (warm-up and timed, 4,500: the ones this
checkout's controller visits; the baseline's visits are compared too), one controller per
checkout and mode (DLS and QP, collisions on) commands every configuration in order, as the
benchmark's warm-up and timing do; the two commands [rad/s] of each configuration are compared
bit for bit (their float64 bit patterns), and so are the pair distances [m] after the last.
Prints per mode how many commands differ and by how much at most and, last, a JSON line.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from _controller_ab import load_baseline
from symbolink.controller import ExecutionOptions, StepController, load_robot, load_scene

from controller import SAMPLES, WARMUP, approach_step, visited_configurations


def differences(a: np.ndarray, b: np.ndarray) -> dict:
    """How many rows of ``a`` and ``b`` (same shape) differ in some bit, and the largest
    absolute difference."""
    differ = (a.view(np.uint64) != b.view(np.uint64)).reshape(len(a), -1).any(axis=1)
    return {"differ": int(differ.sum()), "max_abs": float(np.abs(a - b).max(initial=0.0))}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", type=Path, required=True, help="another checkout's root")
    args = parser.parse_args()
    baseline = load_baseline(args.baseline.resolve())
    step = approach_step()
    checkouts = {
        "new": (StepController, ExecutionOptions, load_robot(), load_scene()),
        "baseline": (
            baseline.StepController,
            baseline.ExecutionOptions,
            baseline.load_robot(),
            baseline.load_scene(),
        ),
    }
    visited = {}
    for name, (controller, options, robot, scene) in checkouts.items():
        visited[name] = np.array(
            visited_configurations(
                controller(step, robot, scene, options()), robot, np.array(scene.q_start),
                WARMUP + SAMPLES,
            )
        )  # fmt: skip
    result = {"configurations": differences(visited["new"], visited["baseline"])}
    for mode in ("dls", "qp"):
        commands, distances = {}, {}
        for name, (controller, options, robot, scene) in checkouts.items():
            cycle = controller(step, robot, scene, options(mode=mode))
            commands[name] = np.array([cycle.command(q) for q in visited["new"]])
            distances[name] = np.array([cycle.safety.distances])
        result[mode] = differences(commands["new"], commands["baseline"])
        result[f"{mode}_distances"] = differences(distances["new"], distances["baseline"])
    print(f"against {args.baseline}: {WARMUP + SAMPLES} configurations")
    for name, figures in result.items():
        print(f"{name:16} {figures['differ']} differ (largest difference {figures['max_abs']:.3g})")
    print(json.dumps({"name": "controller_same", **result}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
