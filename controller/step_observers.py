"""What a step records while its control loop runs: the trajectory samples, the smallest
distance of every checked collision pair [m], the QP's fallback events, and the monitor's feed
of chain values and forces (:mod:`.run` drives them)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .collision import link_name
from .dampers import DistanceRecord
from .linkage import linkage_values
from .monitoring import ChainKey, MonitorEvent, StepMonitor
from .options import ExecutionOptions
from .report import PairDistance, Trajectory
from .robot_model import RobotModel
from .scene import Pose, Scene
from .step_controller import StepController

#: [cycles] the longest sampling period (more than any step runs: steps are bounded in time)
_LONGEST_PERIOD = 2**62


class Recorder:
    """The trajectory of a step, sampled every ``record_every`` [s] (None: not recorded)."""

    def __init__(self, controller: StepController, options: ExecutionOptions) -> None:
        self.controller = controller
        self.dt = options.dt
        self.enabled = options.record_every is not None
        # [cycles]; a period longer than any step (record_every / dt may overflow to inf)
        # samples the start and the end only
        cycles = (options.record_every or 0.0) / options.dt
        self.period = max(1, round(min(cycles, _LONGEST_PERIOD)))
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


def min_distances(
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


def fallback_events(controller: StepController, dt: float) -> tuple[MonitorEvent, ...]:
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


class MonitorAdapter:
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
