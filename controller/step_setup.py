"""Setting up a step for its control cycles: the chains with their precomputed frames, the
priority levels as row ranges, and the per-joint terms of the Eq. 4 fast path.

Everything here runs once per step; :class:`~.step_controller.StepController` holds the result.
Kinematics are in the robot's base frame: the scene's object poses are moved into it once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from symbolink.core import LINEAR_AXES, ConstraintSet, LinkageConstraint

from .contact import SpringContact
from .joint_limits import JointLimitAvoidance
from .monitoring import ChainKey, constraint_label
from .options import ExecutionOptions
from .robot_model import RobotModel
from .scene import Scene
from .task import ChainTask


@dataclass(frozen=True, eq=False)
class ChainSlot:
    """A chain of a step with everything the control cycle needs precomputed."""

    constraint: LinkageConstraint
    task: ChainTask
    key: ChainKey
    label: str
    slot: int  # index of its tool frame in the step's frame ids
    rows: slice  # its six rows in the stacked arrays
    rotation_t: np.ndarray  # R_bO^T: base axes -> object axes
    position: np.ndarray  # p_bO [m], the object's origin in the base frame
    block: np.ndarray  # blockdiag(R_bO^T, R_bO^T) (6, 6)
    contacts: tuple[SpringContact, ...] = field(default=())


def force_gains(constraint: LinkageConstraint, options: ExecutionOptions) -> np.ndarray:
    """K_F per axis: [m/N] on linear axes, [rad/(N m)] on angular ones."""
    return np.array(
        [
            options.gain_force_linear if axis in LINEAR_AXES else options.gain_force_angular
            for axis in constraint.axes
        ]
    )


def chain_task(constraint: LinkageConstraint, options: ExecutionOptions) -> ChainTask:
    """The chain's task with the options' gains, margins and completion tolerances."""
    return ChainTask.from_constraint(
        constraint,
        gain=options.gain,
        margin_linear=options.margin_linear,
        margin_angular=options.margin_angular,
        gain_force=force_gains(constraint, options),
        linear_tolerance=options.completion_linear,
        angular_tolerance=options.completion_angular,
        force_tolerance=options.completion_force,
        force_margin=options.force_margin,
    )


def build_chains(
    step: ConstraintSet, robot: RobotModel, scene: Scene, options: ExecutionOptions
) -> tuple[tuple[ChainSlot, ...], tuple[int, ...]]:
    """The step's chains by priority (stable: step order within a level) and the frame ids of
    their tool frames (one per distinct frame)."""
    base_inverse = scene.base.inverse()
    frame_ids: list[int] = []
    chains: list[ChainSlot] = []
    ordered = sorted(step.chains, key=lambda c: c.priority)
    for index, constraint in enumerate(ordered):
        fid = robot.frame_id(scene.robot_frame(constraint.tool))
        if fid not in frame_ids:
            frame_ids.append(fid)
        rotation, position = base_inverse.compose(scene.object_pose(constraint.object))
        rotation_t = np.ascontiguousarray(rotation.T)
        block = np.zeros((6, 6))
        block[:3, :3] = rotation_t
        block[3:, 3:] = rotation_t
        contacts: tuple[SpringContact, ...] = ()
        if constraint.has_force:
            contacts = tuple(
                SpringContact.from_surface(
                    surface,
                    base_inverse.compose(scene.object_pose(surface.object)),
                    options.contact_stiffness,
                )
                for surface in scene.contacts
            )
        chains.append(
            ChainSlot(
                constraint=constraint,
                task=chain_task(constraint, options),
                key=(constraint.tool, constraint.object, constraint.linkage),
                label=constraint_label(constraint),
                slot=frame_ids.index(fid),
                rows=slice(6 * index, 6 * index + 6),
                rotation_t=rotation_t,
                position=np.array(position),
                block=block,
                contacts=contacts,
            )
        )
    return tuple(chains), tuple(frame_ids)


def priority_levels(chains: tuple[ChainSlot, ...]) -> tuple[tuple[int, int], ...]:
    """The priority levels as contiguous row ranges ``(start, stop)`` of the stacked arrays."""
    levels: list[tuple[int, int]] = []
    for i, chain in enumerate(chains):
        if i and chain.constraint.priority == chains[i - 1].constraint.priority:
            levels[-1] = (levels[-1][0], 6 * i + 6)
        else:
            levels.append((6 * i, 6 * i + 6))
    return tuple(levels)


def contact_pairs(step: ConstraintSet, scene: Scene) -> tuple[tuple[str, str], ...]:
    """(robot frame, object) of every chain: the contacts the step intends."""
    return tuple((scene.robot_frame(c.tool), c.object) for c in step.chains)


def spring_pairs(step: ConstraintSet, scene: Scene) -> tuple[tuple[str, str], ...]:
    """(robot frame, object with a contact surface) of every force chain."""
    return tuple(
        (scene.robot_frame(c.tool), surface.object)
        for c in step.chains
        if c.has_force
        for surface in scene.contacts
    )


class LimitTerms:
    """What the Eq. 4 fast path and the position clamp need, checked once per step.

    ``avoidance``: Eq. 4's limits and parameters (its ``activation_distance`` d [rad] and
    ``scale`` h/d² per joint); ``clamp_always``: one full-speed cycle is longer than d, so the
    position clamp can act on a joint outside its Eq. 4 band too.
    """

    def __init__(self, robot: RobotModel, options: ExecutionOptions) -> None:
        lower, upper = robot.q_lower, robot.q_upper
        self.avoidance = JointLimitAvoidance(
            lower, upper, options.joint_limit_distance, options.joint_limit_velocity
        )
        reach = robot.velocity_limit * options.dt * (1.0 + 1e-6)
        self.clamp_always = not bool((options.joint_limit_distance >= reach).all())
