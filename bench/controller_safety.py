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
from dataclasses import dataclass, field, replace

import numpy as np
from _safety_cases import Case, random_case
from symbolink.controller import (
    ControllerError,
    StepController,
    execute_step,
    load_robot,
    load_scene,
)

RUNS = 1500
#: Relative slack on the velocity limit, and absolute slack on the position limits [rad].
SPEED_SLACK = 1e-9
POSITION_SLACK = 1e-12
#: [m] how far beyond its allowance a distance may round (coal's GJK/EPA precision)
COLLISION_SLACK = 1e-6
#: The controller modes a default run alternates.
MODES = ("dls", "qp")


# -- running one case -----------------------------------------------------------------------------
@dataclass
class Result:
    """What one case did: counts of broken invariants and the figures behind them."""

    violations: Counter[str] = field(default_factory=Counter)
    nan: int = 0
    cycles: int = 0
    worst_speed: float = 0.0  # max |q̇| / v_max over the run
    worst_excursion: float = 0.0  # [rad] max overshoot of q + q̇ dt beyond a limit
    reached: bool = False
    wall_s: float = 0.0  # execute_step
    started_inside: bool = False  # the random start had some pair in penetration
    messages: list[str] = field(default_factory=list)


def run_commands(case: Case, robot, result: Result) -> None:
    """Run 1: the raw commands of ``StepController.command``, cycle by cycle."""
    options = case.options
    lower, upper, v_max = robot.q_lower, robot.q_upper, robot.velocity_limit
    controller = StepController(case.step, robot, case.scene, options)
    q = case.q_start.copy()
    allowed = None  # per pair: the deepest it may be (0, or its depth at the start)
    for cycle in range(case.max_cycles + 1):
        try:
            qdot = controller.command(q)
        except Exception as error:  # any exception out of a control cycle is a failure
            result.violations["exception"] += 1
            result.messages.append(
                f"case {case.index}: command raised {type(error).__name__} at cycle {cycle}: "
                f"{error}"
            )
            return
        result.cycles += 1
        distances = controller.safety.distances
        if allowed is None:
            allowed = np.minimum(distances, 0.0) - COLLISION_SLACK
            if (distances < 0).any():
                result.started_inside = True
        elif (distances < allowed).any():
            result.violations["collision"] += 1
            result.messages.append(
                f"case {case.index}: a pair penetrated at cycle {cycle} "
                f"({float(np.min(distances - allowed)):.2e} m beyond its allowance)"
            )
            return
        if not np.isfinite(qdot).all():
            result.nan += 1
            result.messages.append(f"case {case.index}: non-finite command at cycle {cycle}")
            return
        speed = float(np.max(np.abs(qdot) / v_max))
        result.worst_speed = max(result.worst_speed, speed)
        if speed > 1 + SPEED_SLACK:
            result.violations["velocity"] += 1
        q_next = q + qdot * options.dt
        excursion = float(max(np.max(lower - q_next), np.max(q_next - upper), 0.0))
        result.worst_excursion = max(result.worst_excursion, excursion)
        if excursion > POSITION_SLACK:
            result.violations["position"] += 1
        if controller.complete:
            return
        q = np.clip(q_next, lower, upper)


def run_executor(case: Case, robot, result: Result, record: bool) -> None:
    """Run 2: ``execute_step`` returns within its bound, inside the limits."""
    options = replace(case.options, record_every=0.0) if record else case.options
    lower, upper, v_max = robot.q_lower, robot.q_upper, robot.velocity_limit
    started = time.perf_counter()
    try:
        report = execute_step(case.step, robot, case.scene, case.q_start, options, case.index)
    except Exception as error:
        result.wall_s = time.perf_counter() - started
        if isinstance(error, ControllerError) and "non-finite" in str(error):
            result.nan += 1
        else:
            result.violations["exception"] += 1
        result.messages.append(
            f"case {case.index}: execute_step raised {type(error).__name__}: {error}"
        )
        return
    result.wall_s = time.perf_counter() - started
    result.reached = report.reached
    if report.penetrations and not result.started_inside:
        result.violations["collision"] += 1
    dt = options.dt
    if report.cycles > case.max_cycles or report.time > case.max_cycles * dt * (1 + 1e-12):
        result.violations["time-bound"] += 1
        result.messages.append(
            f"case {case.index}: {report.cycles} cycles / {report.time} s for a timeout of "
            f"{options.step_timeout} s at dt {dt}"
        )
    q_end = np.asarray(report.q_end)
    if not np.isfinite(q_end).all():
        result.nan += 1
    elif (q_end < lower).any() or (q_end > upper).any():
        result.violations["position"] += 1
    if record and report.trajectory is not None:
        q = np.asarray(report.trajectory.q)
        if not np.isfinite(q).all():
            result.nan += 1
            return
        if (q < lower).any() or (q > upper).any():
            result.violations["position"] += 1
        applied = np.abs(np.diff(q, axis=0)) / dt
        if (applied > v_max * (1 + SPEED_SLACK)).any():
            result.violations["velocity"] += 1
        for values in report.trajectory.values:
            if not np.isfinite(values).all():
                result.nan += 1
                break


def run_case(case: Case, robot, record: bool = False) -> Result:
    """Both runs of one case."""
    result = Result()
    run_commands(case, robot, result)
    run_executor(case, robot, result, record)
    return result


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
    violations: Counter[str] = Counter()
    features: Counter[str] = Counter()
    nan = cycles = reached = 0
    worst_speed = worst_excursion = 0.0
    walls: list[float] = []
    messages: list[str] = []
    started = time.perf_counter()
    for index in range(skip):  # drawn (the stream stays the same) but not run
        random_case(rng, index, robot, scene, modes)
    for index in range(skip, runs):
        case = random_case(rng, index, robot, scene, modes)
        result = run_case(case, robot, record=record_every > 0 and index % record_every == 0)
        violations.update(result.violations)
        features.update(case.features)
        nan += result.nan
        cycles += result.cycles
        reached += result.reached
        worst_speed = max(worst_speed, result.worst_speed)
        worst_excursion = max(worst_excursion, result.worst_excursion)
        walls.append(result.wall_s)
        for message in result.messages[: max(0, 10 - len(messages))]:
            log(f"  {message[:200]}", flush=True)  # as they happen: a long run is watched
        messages += result.messages[: max(0, 10 - len(messages))]
        if (index + 1) % 500 == 0:
            log(
                f"  ... {index + 1} cases, violations {dict(+violations) or 0}, nan {nan}, "
                f"{time.perf_counter() - started:.0f} s",
                flush=True,
            )
    elapsed = time.perf_counter() - started
    summary = {
        "name": "controller_safety",
        "runs": runs - skip,
        "skipped": skip,
        "seed": seed,
        "cycles": cycles,
        "violations": {
            key: violations[key]
            for key in ("position", "velocity", "collision", "time-bound", "exception")
        },
        "modes": list(modes),
        "nan": nan,
        "reached": reached,
        "worst_speed_ratio": round(worst_speed, 9),
        "worst_excursion_rad": worst_excursion,
        "wall_s": _percentiles(walls),
        "features": dict(sorted(features.items())),
        "elapsed_s": round(elapsed, 1),
    }
    cases = f"cases {skip}-{runs - 1}" if skip else "cases"
    log(f"{runs - skip} random {cases} (seed {seed}), {cycles} checked commands, {elapsed:.1f} s")
    for key, count in summary["violations"].items():
        log(f"{'violations: ' + key:40} {count:8d}")
    log(f"{'non-finite (NaN)':40} {nan:8d}")
    log(f"{'steps reached within their timeout':40} {reached:8d}")
    log(f"{'worst |qdot| / v_max':40} {worst_speed:12.9f}")
    log(f"{'worst excursion beyond a limit [rad]':40} {worst_excursion:12.2e}")
    wall = summary["wall_s"]
    log(
        f"{'execute_step wall time [ms]':40} median {1000 * wall['median']:.1f}, "
        f"p99 {1000 * wall['p99']:.1f}, max {1000 * wall['max']:.1f}"
    )
    log("cases with: " + ", ".join(f"{k} {v}" for k, v in summary["features"].items()))
    return summary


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
