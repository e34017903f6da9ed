"""What a viewer needs to draw a robot in a scene: link shapes, their world poses, objects.

The shapes are the URDF's ``<visual>`` elements as Pinocchio reads them (a
``pin.GeometryModel`` of coal primitives); their world poses at a configuration come from
Pinocchio's forward kinematics (``pin.updateGeometryPlacements``) composed with the scene's
robot mount. A pose on the wire is ``[x, y, z, qx, qy, qz, qw]`` (position [m], unit
quaternion) in the scene's world frame. Read-only: nothing here changes a robot or a scene.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from symbolink.controller.robot_model import RobotModel
    from symbolink.controller.scene import Scene


def _pose(placement: pin.SE3) -> list[float]:
    quaternion = pin.Quaternion(placement.rotation).coeffs()  # x, y, z, w
    if quaternion[3] < 0:
        quaternion = -quaternion
    return [float(v) for v in (*placement.translation, *quaternion)]


def pose_wire(rotation: np.ndarray, position: np.ndarray) -> list[float]:
    """``(R (3,3), p (3,) [m])`` as ``[x, y, z, qx, qy, qz, qw]``."""
    return _pose(pin.SE3(np.asarray(rotation, float), np.asarray(position, float)))


def _shape(geometry: Any) -> dict[str, Any]:
    """A coal primitive as ``{"kind": ..., sizes [m]}``; anything else as ``kind: "other"``."""
    kind = type(geometry).__name__
    if kind == "Cylinder":
        return {"kind": "cylinder", "radius": geometry.radius, "length": 2 * geometry.halfLength}
    if kind == "Box":
        return {"kind": "box", "size": [float(2 * v) for v in geometry.halfSide]}
    if kind == "Sphere":
        return {"kind": "sphere", "radius": geometry.radius}
    if kind == "Capsule":
        return {"kind": "capsule", "radius": geometry.radius, "length": 2 * geometry.halfLength}
    return {"kind": "other", "type": kind}


#: Visual geometry per (URDF file, modification time, model identity); a few robots at most.
_VISUALS: dict[tuple[str, float, int], pin.GeometryModel] = {}
_VISUALS_LOCK = threading.Lock()
_MAX_VISUALS = 8


def _read_visuals(robot: RobotModel, path: Path) -> pin.GeometryModel:
    from symbolink.controller import RobotModelError

    try:
        return pin.buildGeomFromUrdf(
            robot.model, str(path), pin.GeometryType.VISUAL, package_dirs=[str(path.parent)]
        )
    except (RuntimeError, ValueError, OSError) as error:  # Pinocchio's message names paths
        raise RobotModelError(
            f"the <visual> elements of robot {robot.name!r} cannot be read "
            f"({type(error).__name__}); a viewer needs primitive shapes or meshes it can find",
            robot=robot.name,
        ) from None


def visual_model(robot: RobotModel) -> pin.GeometryModel:
    """The URDF ``<visual>`` shapes of ``robot`` (its ``source`` is the URDF file), cached."""
    path = Path(robot.source)
    key = (str(path), path.stat().st_mtime, id(robot.model))
    with _VISUALS_LOCK:
        geometry = _VISUALS.get(key)
        if geometry is None:
            geometry = _read_visuals(robot, path)
            if len(_VISUALS) >= _MAX_VISUALS:
                _VISUALS.pop(next(iter(_VISUALS)))
            _VISUALS[key] = geometry
    return geometry


def tool_shapes(robot: RobotModel, geometry: pin.GeometryModel, frame: str) -> list[dict]:
    """The visual elements of the tool that robot frame ``frame`` belongs to, each with its
    pose relative to that frame: what to draw at a sampled pose of the tool frame.

    The tool is what hangs by fixed joints on the same moving joint as ``frame`` (the arm's
    last link itself, attached directly to the joint, is not part of it).
    """
    frames = robot.model.frames
    tool = frames[robot.frame_id(frame)]
    inverse = tool.placement.inverse()

    def fixed_on_tool_joint(g: pin.GeometryObject) -> bool:
        parent = frames[g.parentFrame]
        attached_by = frames[parent.parentFrame] if parent.parentFrame < len(frames) else parent
        return g.parentJoint == tool.parentJoint and attached_by.type == pin.FrameType.FIXED_JOINT

    return [
        {"name": g.name, "shape": _shape(g.geometry), "pose": _pose(inverse * g.placement)}
        for g in geometry.geometryObjects
        if fixed_on_tool_joint(g)
    ]


def link_shapes(robot: RobotModel, geometry: pin.GeometryModel) -> list[dict[str, Any]]:
    """One entry per visual element: its name, the robot frame it hangs on, its shape."""
    return [
        {
            "name": g.name,
            "frame": robot.model.frames[g.parentFrame].name,
            "shape": _shape(g.geometry),
        }
        for g in geometry.geometryObjects
    ]


def link_poses(
    robot: RobotModel, geometry: pin.GeometryModel, base: pin.SE3, q_rows: np.ndarray
) -> list[list[list[float]]]:
    """World poses of every visual element for each configuration row of ``q_rows`` (n, nq)."""
    data = robot.model.createData()
    geometry_data = geometry.createData()
    frames = []
    for q in q_rows:
        pin.forwardKinematics(robot.model, data, q)
        pin.updateGeometryPlacements(robot.model, data, geometry, geometry_data)
        frames.append([_pose(base * placement) for placement in geometry_data.oMg])
    return frames


def tool_frames(scene: Scene) -> dict[str, str]:
    return dict(scene.tool_frames)


def scene_objects(scene: Scene) -> list[dict[str, Any]]:
    """The scene's objects with their world poses and shapes (``shape`` a
    :class:`~symbolink.controller.Shape`, which :class:`SceneObjectOut` serialises; None: a
    bare frame)."""
    objects = []
    for name in sorted(scene.objects):
        pose = scene.object_pose(name)
        shape = scene.objects[name].shape
        objects.append(
            {
                "name": name,
                "pose": pose_wire(pose.rotation, pose.translation),
                "shape": shape,  # a Shape: SceneObjectOut's ShapeOut serialises it
                "on": scene.objects[name].parent,
            }
        )
    return objects


def scene_view(robot: RobotModel, scene: Scene, q_rows: Sequence | None) -> dict[str, Any]:
    """Links, their poses at each row of ``q_rows`` (None: the scene's start configuration),
    objects. Each row is checked (length, finite values) and named in the error."""
    from symbolink.controller import start_configuration

    if q_rows is None:
        q_rows = start_configuration(robot, scene)[None, :]
    else:
        q_rows = np.array([robot.check_configuration(q, f"q[{i}]") for i, q in enumerate(q_rows)])
    geometry = visual_model(robot)
    base = pin.SE3(
        np.asarray(scene.base.rotation, float), np.asarray(scene.base.translation, float)
    )
    return {
        "robot": robot.name,
        "scene": scene.name,
        "joints": list(robot.joint_names),
        "q_start": [float(v) for v in start_configuration(robot, scene)],
        "base": _pose(base),
        "tool_frames": tool_frames(scene),
        "links": link_shapes(robot, geometry),
        "objects": scene_objects(scene),
        "poses": link_poses(robot, geometry, base, q_rows),
    }
