"""Allowed instances of a step: tool poses that satisfy its constraint set (figures 5 and 6).

A constraint set does not fix one pose; it allows a whole family. To draw that family, random
tool poses are *projected* into it with the controller's own law: the tool is treated as a free
floating body (its twist in world axes is the "joint velocity"), every chain of the step is a
:class:`~symbolink.controller.task.ChainTask`, and the range controller moves the body until
every chain holds. Each instance is then checked on the robot: a step that pins the tool to that
pose (all six axes, as the pose-based baseline does) either converges or not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from symbolink.controller import ExecutionOptions, RobotModel, Scene, start_configuration
from symbolink.controller.executor import execute_step
from symbolink.controller.linkage import linkage_values
from symbolink.controller.solver import solve
from symbolink.controller.task import ChainTask
from symbolink.core import ConstraintSet

from .baseline import pinned_step


@dataclass(frozen=True)
class Instance:
    """One allowed tool pose in world: ``rotation`` (3, 3), ``position`` [m] (3,)."""

    rotation: np.ndarray
    position: np.ndarray
    reachable: bool | None = None


def _random_start(rng: np.random.Generator, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A random tool pose around ``centre`` [m]: random heading, small tilt."""
    position = centre + rng.uniform([-0.5, -0.5, -0.1], [0.5, 0.5, 0.5])
    heading = rng.uniform(-np.pi, np.pi)
    tilt = rng.normal(0.0, 0.2, size=2)
    rotation = pin.rpy.rpyToMatrix(tilt[0], tilt[1], heading)
    return rotation, position


def project(
    step: ConstraintSet,
    scene: Scene,
    rotation: np.ndarray,
    position: np.ndarray,
    iterations: int = 600,
    dt: float = 0.05,
) -> Instance | None:
    """Move a free tool pose into ``step``'s allowed set; None if it does not get there."""
    return _project(step, scene, (rotation, position), iterations, dt)[0]


def _project(
    step: ConstraintSet, scene: Scene, start: tuple, iterations: int, dt: float = 0.05
) -> tuple[Instance | None, int]:
    """:func:`project` from ``start`` = (rotation, position [m]), and how many iterations it
    took."""
    tasks = [
        (ChainTask.from_constraint(c, gain=4.0), scene.object_pose(c.object)) for c in step.chains
    ]
    rotation = np.array(start[0], dtype=float)
    position = np.array(start[1], dtype=float)
    for iteration in range(iterations):
        levels, complete = [], True
        for task, (r_o, p_o) in tasks:
            r_t = r_o.T
            block = np.zeros((6, 6))
            block[:3, :3] = r_t
            block[3:, 3:] = r_t
            state = task.evaluate(r_t @ rotation, r_t @ (position - p_o), block)
            complete &= state.complete
            levels.append(state.level)
        if complete:
            return Instance(rotation, position), iteration
        twist = solve(levels, 6, damping=1e-3)
        position = position + twist[:3] * dt
        rotation = pin.exp3(twist[3:] * dt) @ rotation
    return None, iterations


def sample_instances(
    step: ConstraintSet, scene: Scene, n: int, seed: int = 0, max_tries: int | None = None
) -> list[Instance]:
    """Up to ``n`` allowed tool poses of ``step`` (deterministic in ``seed``)."""
    return sample_with_budget(step, scene, n, seed, max_tries)[0]


def sample_with_budget(
    step: ConstraintSet,
    scene: Scene,
    n: int,
    seed: int = 0,
    max_tries: int | None = None,
    max_work: int | None = None,
) -> tuple[list[Instance], int]:
    """:func:`sample_instances` and how many random starts were projected (fewer than
    ``max_tries`` = 4 n when ``n`` were found, or when ``max_work`` ran out).

    ``max_work``: most chain evaluations (iterations × chains, over all starts) to spend; a
    step no pose satisfies otherwise costs 4 n × 600 iterations of every chain (minutes)."""
    rng = np.random.default_rng(seed)
    centre = scene.object_pose(step.chains[0].object).translation
    instances: list[Instance] = []
    work_left = max_work
    chains = max(1, len(step.chains))
    tries = 0
    for _ in range(max_tries or 4 * n):
        if len(instances) >= n:
            break
        iterations = 600
        if work_left is not None:
            iterations = min(iterations, work_left // chains)
            if iterations <= 0:
                break
        found, used = _project(step, scene, _random_start(rng, centre), iterations)
        tries += 1
        if work_left is not None:
            work_left -= (used + 1) * chains
        if found is not None:
            instances.append(found)
    return instances, tries


def check_reachable(
    instances: list[Instance],
    step: ConstraintSet,
    robot: RobotModel,
    scene: Scene,
    timeout: float = 15.0,
    tolerance: float = 0.01,
) -> list[Instance]:
    """Mark each instance reachable or not: the robot, from the scene's start configuration,
    converges onto that exact pose (all six axes of the step's first chain, ± ``tolerance``)."""
    chain = step.chains[0]
    reference = scene.object_pose(chain.object)
    options = ExecutionOptions(
        step_timeout=timeout,
        completion_linear=tolerance,
        completion_angular=tolerance,
        rank_samples=0,
        collisions=False,  # the paper's protocol is kinematic: no collision geometry
    )
    q0 = start_configuration(robot, scene)
    marked = []
    for instance in instances:
        r_t = reference.rotation.T
        values = linkage_values(
            chain.linkage,
            r_t @ instance.rotation,
            r_t @ (instance.position - reference.translation),
        )
        pinned = pinned_step("instance", chain.linkage, chain.tool, chain.object, values)
        report = execute_step(pinned, robot, scene, q0, options)
        marked.append(Instance(instance.rotation, instance.position, report.reached))
    return marked
