"""One random safety case, run and checked (``bench/controller_safety.py``'s cases).

Two runs per case: the raw commands of ``StepController.command`` cycle by cycle (speed,
position limits, collisions, finite), and ``execute_step`` (returns within its time bound,
inside the limits; with ``record``, every applied step of its trajectory checked too). What
broke is counted in a :class:`Result`, not raised.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field, replace

import numpy as np
from _safety_cases import Case
from symbolink.controller import ControllerError, StepController, execute_step

#: Relative slack on the velocity limit, and absolute slack on the position limits [rad].
SPEED_SLACK = 1e-9
POSITION_SLACK = 1e-12
#: [m] how far beyond its allowance a distance may round (coal's GJK/EPA precision)
COLLISION_SLACK = 1e-6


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
