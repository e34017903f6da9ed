"""Controller safety over many random cases: joint limits, velocity limits, NaN, time bounds.

Usage: ``python bench/controller_safety.py [--runs 1500] [--seed S] [--record-every K]
[--mode dls|qp|both]``.

``--mode both`` (the default) alternates the controller mode case by case (even cases ``dls``,
odd cases ``qp``); collision checking is on in both, and every cycle's distances are checked:
a pair that was apart may never come closer than ``-1e-6`` m (a penetration), and a pair that
starts inside (a random start can put the arm into the moved oven) may not go deeper.

Every case is drawn from one seeded ``numpy`` generator, on the bundled LWR4+ with its spatula:

* a **scene**: the bundled one with the oven (and the pancake and ``world`` frame on it) at a
  random pose — shifted up to 0.3 m, any yaw, sometimes tilted;
* a **step** of one to four chains on random tools (``spatula``, ``spatula.blade``,
  ``spatula.grip``), objects (``oven``, ``pancake``, ``world``) and linkages, each weighting one
  to six axes with random ranges: bounded, one-sided, unbounded-but-weighted, narrow (zero
  width or 0.1 mm), beyond ±π for angles, often unreachable; random priorities 0–2; sometimes a
  pair of chains that contradict each other on *different* chains (oven vs. pancake, or the
  same chain at two priorities — the step stays "compatible", the robot cannot satisfy both);
  sometimes a **force range** on an oven chain, felt through the scene's springy oven top;
* a **start** configuration with about a third of the joints at a limit or within a hair
  (0, 1e-12, 1e-9, 1e-3 rad, half the activation distance) of one;
* **options**: random gain, damping (0 included: the general solver), joint-limit distance and
  velocity, control period; a timeout of 100–300 cycles (sometimes not a whole number of them).

Each case is run twice. (1) Cycle by cycle through ``StepController.command``, integrated as the
executor does (``q ← clip(q + q̇ dt)``), checking the *raw* command before any clip:
``|q̇| <= v_max (1 + 1e-9)``, ``q + q̇ dt`` within the position limits (to 1e-12 rad), finite.
(2) Through ``execute_step``: it must return (a non-finite command surfaces as ControllerError
and counts as NaN) within its bound — simulated time at most the timeout rounded up to a
whole cycle, cycles at most ``ceil(timeout / dt)`` — with a finite final configuration inside
the limits; every ``K``-th run records its trajectory every cycle and checks each applied step
against the velocity limits. Wall time per ``execute_step`` run is recorded.

Figures, not pass/fail (every count under "violations" and "nan" must be 0); the test suite
runs 200 of the same cases (``tests/robustness/test_controller_safety.py``). Last line: JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from _safety_cases import random_case
from _safety_checks import run_case
from symbolink.controller import load_robot, load_scene

__all__ = ["MODES", "random_case", "run", "run_case"]

RUNS = 1500
#: The controller modes a default run alternates.
MODES = ("dls", "qp")


# -- the whole run ----------------------------------------------------------------------------
def _percentiles(samples: list[float]) -> dict[str, float]:
    if not samples:
        return {"median": 0.0, "p99": 0.0, "max": 0.0}
    p50, p99 = np.percentile(samples, [50, 99])
    return {
        "median": round(float(p50), 5),
        "p99": round(float(p99), 5),
        "max": round(float(max(samples)), 5),
    }


@dataclass
class _Tally:
    """What the cases run so far found."""

    violations: Counter[str] = field(default_factory=Counter)
    features: Counter[str] = field(default_factory=Counter)
    nan: int = 0
    cycles: int = 0
    reached: int = 0
    worst_speed: float = 0.0
    worst_excursion: float = 0.0
    walls: list[float] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)

    def add(self, case, result, log) -> None:
        """Count one case's ``result``; its first messages (up to 10 in all) logged now."""
        self.violations.update(result.violations)
        self.features.update(case.features)
        self.nan += result.nan
        self.cycles += result.cycles
        self.reached += result.reached
        self.worst_speed = max(self.worst_speed, result.worst_speed)
        self.worst_excursion = max(self.worst_excursion, result.worst_excursion)
        self.walls.append(result.wall_s)
        new = result.messages[: max(0, 10 - len(self.messages))]
        for message in new:
            log(f"  {message[:200]}", flush=True)  # as they happen: a long run is watched
        self.messages += new


def run(
    runs: int,
    seed: int,
    record_every: int = 10,
    log=print,
    modes: tuple[str, ...] = MODES,
    skip: int = 0,
) -> dict[str, object]:
    """``runs`` random cases from ``seed``; returns the summary the last line prints."""
    robot = load_robot()
    scene = load_scene()
    rng = np.random.default_rng(seed)
    tally = _Tally()
    started = time.perf_counter()
    for index in range(skip):  # drawn (the stream stays the same) but not run
        random_case(rng, index, robot, scene, modes)
    for index in range(skip, runs):
        case = random_case(rng, index, robot, scene, modes)
        result = run_case(case, robot, record=record_every > 0 and index % record_every == 0)
        tally.add(case, result, log)
        if (index + 1) % 500 == 0:
            log(
                f"  ... {index + 1} cases, violations {dict(+tally.violations) or 0}, "
                f"nan {tally.nan}, {time.perf_counter() - started:.0f} s",
                flush=True,
            )
    summary = {
        "name": "controller_safety",
        "runs": runs - skip,
        "skipped": skip,
        "seed": seed,
        "cycles": tally.cycles,
        "violations": {
            key: tally.violations[key]
            for key in ("position", "velocity", "collision", "time-bound", "exception")
        },
        "modes": list(modes),
        "nan": tally.nan,
        "reached": tally.reached,
        "worst_speed_ratio": round(tally.worst_speed, 9),
        "worst_excursion_rad": tally.worst_excursion,
        "wall_s": _percentiles(tally.walls),
        "features": dict(sorted(tally.features.items())),
        "elapsed_s": round(time.perf_counter() - started, 1),
    }
    _log_summary(summary, log)
    return summary


def _log_summary(summary: dict, log) -> None:
    """The run's figures, one per line (``summary`` as :func:`run` returns it)."""
    runs, skip, seed = summary["runs"], summary["skipped"], summary["seed"]
    cycles, elapsed, nan = summary["cycles"], summary["elapsed_s"], summary["nan"]
    cases = f"cases {skip}-{skip + runs - 1}" if skip else "cases"
    log(f"{runs} random {cases} (seed {seed}), {cycles} checked commands, {elapsed:.1f} s")
    for key, count in summary["violations"].items():
        log(f"{'violations: ' + key:40} {count:8d}")
    log(f"{'non-finite (NaN)':40} {nan:8d}")
    log(f"{'steps reached within their timeout':40} {summary['reached']:8d}")
    log(f"{'worst |qdot| / v_max':40} {summary['worst_speed_ratio']:12.9f}")
    log(f"{'worst excursion beyond a limit [rad]':40} {summary['worst_excursion_rad']:12.2e}")
    wall = summary["wall_s"]
    log(
        f"{'execute_step wall time [ms]':40} median {1000 * wall['median']:.1f}, "
        f"p99 {1000 * wall['p99']:.1f}, max {1000 * wall['max']:.1f}"
    )
    log("cases with: " + ", ".join(f"{k} {v}" for k, v in summary["features"].items()))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=RUNS, help=f"cases (default {RUNS})")
    parser.add_argument("--seed", type=int, default=20240601, help="random seed")
    parser.add_argument(
        "--record-every",
        type=int,
        default=10,
        metavar="K",
        help="record every K-th executor run each cycle (default 10; 0 = never)",
    )
    parser.add_argument(
        "--mode", choices=("dls", "qp", "both"), default="both", help="controller mode(s)"
    )
    parser.add_argument(
        "--skip", type=int, default=0, metavar="K", help="draw but do not run the first K cases"
    )
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error(f"--runs must be >= 1, got {args.runs}")
    modes = MODES if args.mode == "both" else (args.mode,)
    summary = run(args.runs, args.seed, args.record_every, modes=modes, skip=args.skip)
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
