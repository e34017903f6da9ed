"""Where a held tool sits on the flange: replace the placement of the tool's frames in a robot.

The bundled URDF fixes the spatula on the wrist's last axis (``spatula.blade`` 0.33 m along the
flange's z). A *tool mount* puts the acting frame (the blade) at any pose relative to a parent
frame (the flange) instead; the grip frame, if named, is moved with it so that it stays
``grip_offset`` [m] behind the blade along the blade's x (the handle). The frames and the
collision shapes attached to them (the blade box, the handle) move together; joints, limits and
the chain are unchanged.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from .errors import RobotModelError
from .robot_model import RobotModel


def rotation_from_quaternion(quaternion_xyzw: Sequence[float]) -> np.ndarray:
    """The rotation matrix of quaternion ``[x, y, z, w]``, normalised first (a published
    quaternion rounded to three decimals is not exactly unit); zero or non-finite is an error."""
    q = np.asarray(quaternion_xyzw, dtype=float)
    norm = float(np.linalg.norm(q)) if q.shape == (4,) else 0.0
    if not np.isfinite(q).all() or norm < 1e-9:
        raise RobotModelError(f"a tool mount quaternion is four finite numbers, not all 0: {q}")
    x, y, z, w = q / norm
    return pin.Quaternion(w, x, y, z).toRotationMatrix()


def mount_tool(
    robot: RobotModel,
    position: Sequence[float],
    quaternion_xyzw: Sequence[float],
    *,
    tool_frame: str = "spatula.blade",
    parent_frame: str = "lwr_flange",
    grip_frame: str | None = "spatula",
    grip_offset: float = 0.25,
    crank: float = 0.0,
) -> RobotModel:
    """A copy of ``robot`` whose ``tool_frame`` sits at ``position`` [m], ``quaternion_xyzw``
    in ``parent_frame``; ``grip_frame`` (if given) ``grip_offset`` [m] behind it along the
    handle, which rises ``crank`` [rad] out of the blade's plane (about the blade's y, towards
    the blade's z: a kitchen turner's offset handle, so the blade can lie flat on a surface)."""
    model = pin.Model(robot.model)  # deep copies: the original robot is untouched
    geometry = robot.geometry.copy()
    for name in (tool_frame, parent_frame, *((grip_frame,) if grip_frame else ())):
        robot.frame_id(name)  # raises with the known names
    parent = model.frames[model.getFrameId(parent_frame)]
    tool_in_parent = pin.SE3(rotation_from_quaternion(quaternion_xyzw), np.asarray(position, float))
    tool_in_joint = parent.placement * tool_in_parent
    moves = {tool_frame: tool_in_joint}
    if grip_frame:
        tilt = pin.utils.rotate("y", crank)
        grip_in_tool = pin.SE3(tilt, tilt @ np.array([-grip_offset, 0.0, 0.0]))
        moves[grip_frame] = tool_in_joint * grip_in_tool
    for name, placement in moves.items():
        _move_shapes(model, geometry, name, parent.parentJoint, placement)
        _place(model, name, parent.parentJoint, placement)
    return RobotModel(model, robot.name, robot.source, robot.base, geometry)


def tool_in_parent(
    robot: RobotModel, tool_frame: str = "spatula.blade", parent_frame: str = "lwr_flange"
) -> tuple[np.ndarray, np.ndarray]:
    """The pose of ``tool_frame`` in ``parent_frame``: ``(position (3,) [m], quaternion xyzw)``."""
    model = robot.model
    tool = model.frames[robot.frame_id(tool_frame)]
    parent = model.frames[robot.frame_id(parent_frame)]
    if tool.parentJoint != parent.parentJoint:
        raise RobotModelError(f"{tool_frame!r} and {parent_frame!r} move on different joints")
    relative = parent.placement.inverse() * tool.placement
    quaternion = pin.Quaternion(relative.rotation)
    return relative.translation.copy(), np.array(
        [quaternion.x, quaternion.y, quaternion.z, quaternion.w]
    )


def _move_shapes(
    model: pin.Model, geometry: pin.GeometryModel, frame: str, joint: int, placement: pin.SE3
) -> None:
    """Collision shapes on ``frame`` keep their pose relative to it when it moves."""
    fid = model.getFrameId(frame)
    old = model.frames[fid]
    for item in geometry.geometryObjects:
        if item.parentFrame == fid:
            in_frame = old.placement.inverse() * item.placement
            item.parentJoint = joint
            item.placement = placement * in_frame


def _place(model: pin.Model, name: str, joint: int, placement: pin.SE3) -> None:
    frame = model.frames[model.getFrameId(name)]
    frame.parentJoint = joint
    frame.placement = placement
    model.frames[model.getFrameId(name)] = frame
