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
import pinocchio as pin
from symbolink.core import ConstraintSet, Translation

from .collision import link_name
from .dampers import DistanceRecord
from .errors import ControllerError
from .linkage import linkage_values
from .monitoring import ChainKey, MonitorEvent, StepMonitor
from .options import ExecutionOptions
from .reach_lookahead import JointLead, lead_goal
from .realtime import without_cyclic_gc
from .report import (
    ExecutionReport,
    FailureReason,
    PairDistance,
    PenetrationReport,
    StepReport,
    Trajectory,
)
from .robot_model import RobotModel
from .scene import Pose, Scene
from .step_controller import StepController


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
    extra = _MonitorAdapter(controller, monitor, scene, robot, base=scene.base)
    recorder = _Recorder(controller, opts)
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
        events=events + _fallback_events(controller, opts.dt),
        rank_findings=findings,
        conflicts=(),
        q_start=q_start,
        q_end=q_end,
        trajectory=recorder.trajectory(cycle, q_end),
        mode=opts.mode,
        min_distances=_min_distances(controller, distances),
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


class _Recorder:
    """The trajectory of a step, sampled every ``record_every`` [s] (None: not recorded)."""

    def __init__(self, controller: StepController, options: ExecutionOptions) -> None:
        self.controller = controller
        self.dt = options.dt
        self.enabled = options.record_every is not None
        self.period = max(1, round((options.record_every or 0.0) / options.dt))
        self.times: list[float] = []
        self.joints: list[np.ndarray] = []
        self.values: list[list[np.ndarray]] = [[] for _ in controller.chains]

    def sample(self, cycle: int, time: float, q: np.ndarray, force: bool = False) -> None:
        if not self.enabled or (cycle % self.period and not force):
            return
        self.times.append(time)
        self.joints.append(q.copy())
        for index, store in enumerate(self.values):
            store.append(self.controller.chain_values(index).copy())

    def trajectory(self, cycle: int, q_end: np.ndarray) -> Trajectory | None:
        if not self.enabled:
            return None
        if not self.times or self.times[-1] != cycle * self.dt:
            self.sample(cycle, cycle * self.dt, q_end, force=True)
        return Trajectory(
            times=np.array(self.times),
            q=np.array(self.joints),
            values=tuple(np.array(v).reshape(-1, 6) for v in self.values),
            chains=tuple(c.label for c in self.controller.chains),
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


# -- helpers --------------------------------------------------------------------------------------
def _min_distances(
    controller: StepController, record: DistanceRecord | None
) -> tuple[PairDistance, ...]:
    """Per checked pair its smallest distance [m] over the step, closest first."""
    if record is None or controller.safety.dampers is None:
        return ()
    pairs = controller.safety.dampers.collisions.pairs
    found = [
        PairDistance(link_name(p.first), link_name(p.second), p.kind, float(d), p.safety_distance)
        for p, d in zip(pairs, record.minimum.tolist(), strict=True)
    ]
    return tuple(sorted(found, key=lambda d: d.distance))


def _fallback_events(controller: StepController, dt: float) -> tuple[MonitorEvent, ...]:
    """One event per run of consecutive cycles whose QP had no solution."""
    events = []
    last = None
    for cycle, level in controller.safety.fallbacks:
        if last is not None and cycle == last + 1:
            last = cycle
            continue
        last = cycle
        what = (
            "no joint velocity satisfies the hard constraints: zero velocity"
            if level == 0
            else (
                f"priority level {level} is infeasible under the hard constraints: the levels "
                "above it are kept"
            )
        )
        events.append(
            MonitorEvent(
                kind="fallback", constraint="controller", mode=None, time=cycle * dt, message=what
            )
        )
    return tuple(events)


class _MonitorAdapter:
    """Feeds a :class:`StepMonitor` from the controller's states, computing any values the
    monitored constraints need that no chain provides (e.g. a constraint whose chain key
    differs from every merged chain's)."""

    def __init__(
        self,
        controller: StepController,
        monitor: StepMonitor,
        scene: Scene,
        robot: RobotModel,
        base: Pose,
    ) -> None:
        self.controller = controller
        self.monitor = monitor
        have = {chain.key for chain in controller.chains}
        self.missing = [key for key in monitor.keys if key not in have]
        self._extra: dict[ChainKey, tuple[int, Pose]] = {}
        base_inverse = base.inverse()
        for tool, obj, linkage in self.missing:
            fid = robot.frame_id(scene.robot_frame(tool))
            self._extra[(tool, obj, linkage)] = (
                fid,
                base_inverse.compose(scene.object_pose(obj)),
            )

    def observe(self, time: float, q: np.ndarray) -> None:
        controller = self.controller
        values = controller.values_by_key()
        forces = {
            chain.key: force
            for chain, force in zip(controller.chains, controller.forces, strict=True)
            if force is not None
        }
        if self._extra:
            model, data = controller.model, controller.data
            for key, (fid, (rotation, position)) in self._extra.items():
                pin.updateFramePlacement(model, data, fid)  # joints are placed by the cycle
                placement = data.oMf[fid]
                values[key] = linkage_values(
                    key[2],
                    rotation.T @ placement.rotation,
                    rotation.T @ (placement.translation - position),
                )
        self.monitor.observe(time, values, forces)
