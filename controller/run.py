"""Running steps: :func:`execute` runs a sequence, :func:`execute_step` one step's control loop
(a deterministic kinematic simulation), and what they record.

A step is complete when every important axis of every chain holds (± the completion tolerances
of :class:`~.options.ExecutionOptions`) and fails on a timeout; the next step starts where the
robot is. An incompatible step is not executed. Before a step whose chains use different
reference objects the rank test of Eq. 7 runs on seeded random configurations. Per step the
smallest distance of every checked collision pair and every penetration are recorded.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from symbolink.core import ConstraintSet, Translation

from .dampers import DistanceRecord
from .errors import ControllerError
from .monitoring import StepMonitor
from .options import ExecutionOptions
from .reach_lookahead import JointLead, lead_goal
from .realtime import without_cyclic_gc
from .report import (
    ExecutionReport,
    FailureReason,
    PenetrationReport,
    StepReport,
)
from .robot_model import RobotModel
from .scene import Scene
from .step_controller import StepController
from .step_observers import MonitorAdapter, Recorder, fallback_events, min_distances


def start_configuration(
    robot: RobotModel, scene: Scene, q_start: Sequence[float] | np.ndarray | None = None
) -> np.ndarray:
    """``q_start`` or the scene's, or the robot's neutral one; checked against the limits."""
    if q_start is None:
        q_start = scene.q_start if scene.q_start is not None else robot.neutral
    q = np.asarray(q_start, dtype=float)
    if q.shape != (robot.nq,):
        raise ControllerError(
            f"start configuration has {q.size} values, robot {robot.name!r} has {robot.nq} joints"
            + (" (check the scene's robot.q_start)" if scene.q_start is not None else ""),
            expected=robot.nq,
        )
    if not np.isfinite(q).all():
        raise ControllerError(f"start configuration is not finite: {q.tolist()}")
    outside = [
        f"{name} = {value:.4g} not in [{lo:.4g}, {hi:.4g}]"
        for name, value, lo, hi in zip(
            robot.joint_names, q, robot.q_lower, robot.q_upper, strict=True
        )
        if not lo <= value <= hi
    ]
    if outside:
        raise ControllerError(
            "start configuration is outside the joint limits: " + "; ".join(outside)
        )
    return q.copy()


def execute_step(
    step: ConstraintSet,
    robot: RobotModel,
    scene: Scene,
    q: np.ndarray,
    options: ExecutionOptions | None = None,
    index: int = 0,
) -> StepReport:
    """Run one step from ``q`` [rad]; ``index`` seeds its rank test (with ``options.seed``)."""
    opts = options or ExecutionOptions()
    q_start = np.array(q, dtype=float)
    if not step.compatible:
        return _incompatible(step, q_start)
    monitor = StepMonitor(
        step.constraints, opts.completion_linear, opts.completion_angular, opts.completion_force
    )
    controller = StepController(step, robot, scene, opts)
    findings = controller.rank_test(np.random.default_rng((opts.seed, index)))
    dampers = controller.safety.dampers
    distances = None if dampers is None else DistanceRecord(dampers.collisions)
    extra = MonitorAdapter(controller, monitor, scene, robot, base=scene.base)
    recorder = Recorder(controller, opts)
    goal = None  # the reach look-ahead's goal, if the law alone would not complete the step
    if opts.lookahead is not None:
        goal = lead_goal(step, robot, scene, q_start, opts, index, _control_loop, StepController)
    driver = controller if goal is None else JointLead(controller, goal, opts.lookahead.speed)

    def observe(time: float, q: np.ndarray, cycle: int) -> None:
        extra.observe(time, q)
        if distances is not None:
            distances.observe(time, controller.safety.distances)
        recorder.sample(cycle, time, q)

    cycle, reached, q_end = _control_loop(driver, step.name, q_start, opts, observe)
    records, events = monitor.finish()
    return StepReport(
        name=step.name,
        reached=reached,
        time=cycle * opts.dt,
        reason=None if reached else FailureReason.TIMEOUT,
        cycles=cycle,
        chains=controller.chain_reports(),
        monitors=records,
        events=events + fallback_events(controller, opts.dt),
        rank_findings=findings,
        conflicts=(),
        q_start=q_start,
        q_end=q_end,
        trajectory=recorder.trajectory(cycle, q_end),
        mode=opts.mode,
        min_distances=min_distances(controller, distances),
        penetrations=tuple(
            PenetrationReport(p.pair[0], p.pair[1], p.depth, p.time)
            for p in (distances.penetrations if distances is not None else ())
        ),
    )


@without_cyclic_gc  # a real-time loop: no collection pauses inside a step
def _control_loop(
    controller: StepController | JointLead,
    name: str,
    q: np.ndarray,
    options: ExecutionOptions,
    observe: Callable[[float, np.ndarray, int], None],
) -> tuple[int, bool, np.ndarray]:
    """Cycles until the step is complete or its timeout: ``(cycles, reached, q_end)``.

    ``observe(time [s], q, cycle)`` sees every configuration the controller evaluated.
    """
    dt = options.dt
    max_cycles = math.ceil(options.step_timeout / dt - 1e-9)
    q_lower, q_upper = controller.robot.q_lower, controller.robot.q_upper
    q = q.copy()
    cycle = 0
    while True:
        qdot = controller.command(q)
        time = cycle * dt
        observe(time, q, cycle)
        if controller.complete:
            return cycle, True, q
        if cycle >= max_cycles:
            return cycle, False, q
        if not np.isfinite(qdot).all():
            raise ControllerError(
                f"step {name!r}: the controller produced a non-finite joint velocity at "
                f"t = {time:.3f} s (q = {q.tolist()})"
            )
        q = np.clip(q + qdot * dt, q_lower, q_upper)
        cycle += 1


def _incompatible(step: ConstraintSet, q_start: np.ndarray) -> StepReport:
    """The report of a step that is not executed (its chains conflict, Eq. 6)."""
    return StepReport(
        name=step.name,
        reached=False,
        time=0.0,
        reason=FailureReason.INCOMPATIBLE,
        cycles=0,
        chains=(),
        monitors=(),
        events=(),
        rank_findings=(),
        conflicts=step.conflicts,
        q_start=q_start,
        q_end=q_start.copy(),
    )


def execute(
    steps: Sequence[ConstraintSet] | Translation,
    robot: RobotModel,
    scene: Scene,
    options: ExecutionOptions | None = None,
    q_start: Sequence[float] | np.ndarray | None = None,
    on_step: Callable[[int, StepReport], None] | None = None,
) -> ExecutionReport:
    """Execute ``steps`` in order from ``q_start`` (default: the scene's) and report each.

    A failed step (timeout or incompatible) does not stop the sequence: the next step starts
    from where the robot is. ``on_step(index, report)``, when given, is called after each step
    (a service reports progress with it).
    """
    opts = options or ExecutionOptions()
    if isinstance(steps, Translation):
        steps = steps.steps
    for index, step in enumerate(steps):
        if not isinstance(step, ConstraintSet):
            raise ControllerError(
                f"steps[{index}] must be a ConstraintSet, got {type(step).__name__}"
            )
    q = start_configuration(robot, scene, q_start)
    reports = []
    for index, step in enumerate(steps):
        report = execute_step(step, robot, scene, q, opts, index)
        reports.append(report)
        q = report.q_end
        if on_step is not None:
            on_step(index, report)
    return ExecutionReport(
        robot=robot.name,
        scene=scene.name,
        dt=opts.dt,
        steps=tuple(reports),
        q_final=q.copy(),
        mode=opts.mode,
    )
