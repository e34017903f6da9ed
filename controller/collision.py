"""Collision geometry of a step and the velocity dampers that keep distances safe (SPEC §6).

The robot's shapes come from its URDF's ``<collision>`` elements (:attr:`RobotModel.geometry`),
the scene objects' from their ``shape``; all are coal shapes in one Pinocchio ``GeometryModel``
in the robot's base frame. Distances and witness points are coal's (signed: negative inside).

Checked pairs
    every robot shape against every scene object with a shape, and robot shapes against each
    other when their joints are more than two apart in the chain (closer ones share a joint and
    touch by construction), minus the scene's ``allowed_collisions``.

Intended contact
    A step's chain ``tool → object`` may touch its object and the objects that object rests on
    (``on``): for those pairs of the tool's own shape (the shape attached to the tool frame) the
    safety distance is ``contact_distance`` instead of ``safety_distance``. Nothing may go *into*
    anything: every pair keeps ``d >= d_s > 0``.

Velocity damper (one inequality per pair with ``d < d_i``)::

    ḋ = nᵀ (J_p2 − J_p1) q̇ ≥ −ξ (d − d_s) / (d_i − d_s)

with ``n`` the unit normal from shape 1 to shape 2, ``J_pk`` the Jacobian [m/rad] of shape k's
witness point, ``ξ`` the damper gain [m/s], ``d_i`` the influence distance [m]. Written as
``G q̇ <= h``: ``G = nᵀ (J_p1 − J_p2)``, ``h = ξ (d − d_s) / (d_i − d_s)``.
"""

from __future__ import annotations

from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from .parameters import DamperParameters
from .robot_model import RobotModel
from .scene import Scene, Shape

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

#: A computed distance below this [m] is a penetration (coal's GJK/EPA rounding is far smaller).
PENETRATION_TOLERANCE = 1e-6


class CollisionPair(NamedTuple):
    """A checked pair: geometry names, kind ``"object"`` or ``"self"``, its d_s [m]."""

    first: str
    second: str
    kind: str
    safety_distance: float


class Penetration(NamedTuple):
    """Shape ``pair`` (first, second) was ``depth`` [m] inside the other at ``time`` [s]."""

    pair: tuple[str, str]
    depth: float
    time: float


def _coal_shape(shape: Shape) -> coal.CollisionGeometry:
    if shape.kind == "cylinder":
        return coal.Cylinder(shape.radius, shape.height)
    if shape.kind == "sphere":
        return coal.Sphere(shape.radius)
    return coal.Box(*shape.size)


def link_name(geometry: str) -> str:
    """The link a URDF collision shape belongs to (Pinocchio names them ``link_k``)."""
    head, _, tail = geometry.rpartition("_")
    return head if tail.isdigit() and head else geometry


class CollisionModel:
    """The robot's and the scene's shapes in the robot's base frame, and the checked pairs.

    ``contacts``: ``(robot frame name, object name)`` pairs a step intends to touch;
    ``compliant``: such pairs left to the spring contact model (a force chain presses its tool
    into a contact surface's spring, :mod:`.contact`), not checked at all.
    """

    def __init__(
        self,
        robot: RobotModel,
        scene: Scene,
        parameters: DamperParameters,
        contacts: tuple[tuple[str, str], ...] = (),
        compliant: tuple[tuple[str, str], ...] = (),
    ) -> None:
        self.parameters = parameters
        model = robot.model
        geometry = robot.geometry.copy()
        robot_ids = list(range(geometry.ngeoms))
        base_inverse = scene.base.inverse()
        object_ids: dict[str, int] = {}
        for name, obj in scene.objects.items():
            if obj.shape is None:
                continue
            rotation, position = base_inverse.compose(scene.object_pose(name))
            item = pin.GeometryObject(
                name, 0, 0, pin.SE3(np.array(rotation), np.array(position)), _coal_shape(obj.shape)
            )
            object_ids[name] = geometry.addGeometryObject(item)
        allowed = {frozenset(pair) for pair in scene.allowed_collisions}
        touching = _touching(robot, scene, geometry, contacts)
        springs = _touching(robot, scene, geometry, compliant, supports=False)
        pairs: list[CollisionPair] = []

        def add(i: int, j: int, kind: str) -> None:
            a, b = geometry.geometryObjects[i], geometry.geometryObjects[j]
            names = {link_name(a.name), link_name(b.name), a.name, b.name}
            if any(pair <= names for pair in allowed) or (a.name, b.name) in springs:
                return
            contact = (a.name, b.name) in touching
            safety = parameters.contact_distance if contact else parameters.safety_distance
            geometry.addCollisionPair(pin.CollisionPair(i, j))
            pairs.append(CollisionPair(a.name, b.name, kind, safety))

        for i in robot_ids:
            for j in object_ids.values():
                add(i, j, "object")
        for i in robot_ids:
            for j in robot_ids[i + 1 :]:
                joint_i = geometry.geometryObjects[i].parentJoint
                joint_j = geometry.geometryObjects[j].parentJoint
                if _chain_gap(model, joint_i, joint_j) > 2:
                    add(i, j, "self")
        self.geometry = geometry
        self.pairs = tuple(pairs)
        #: per pair, the parent joints of its two shapes
        self.joints = tuple(
            (
                geometry.geometryObjects[c.first].parentJoint,
                geometry.geometryObjects[c.second].parentJoint,
            )
            for c in geometry.collisionPairs
        )
        self.safety = np.array([p.safety_distance for p in pairs])


def _chain_gap(model: pin.Model, joint_a: int, joint_b: int) -> int:
    """How many joints lie between two joints along the kinematic tree (0 = the same joint)."""
    ancestors = {}
    joint, depth = joint_a, 0
    while True:
        ancestors[joint] = depth
        if joint == 0:
            break
        joint, depth = model.parents[joint], depth + 1
    joint, depth = joint_b, 0
    while joint not in ancestors:
        joint, depth = model.parents[joint], depth + 1
    return depth + ancestors[joint]


def _touching(
    robot: RobotModel,
    scene: Scene,
    geometry: pin.GeometryModel,
    contacts: tuple[tuple[str, str], ...],
    supports: bool = True,
) -> set[tuple[str, str]]:
    """(robot shape, object) pairs of ``contacts`` (robot frame, object).

    ``supports`` True: the shapes attached to the frame, against the object and everything it
    rests on (a touch). False: the whole tool's shapes (frames named ``tool`` or ``tool.*``)
    against the object and everything resting on it (a spring contact presses into both).
    """
    touching = set()
    frames = robot.model.frames
    for frame, obj in contacts:
        if not robot.model.existFrame(frame) or obj not in scene.objects:
            continue
        root = frame.split(".")[0]
        shapes = [
            g.name
            for g in geometry.geometryObjects
            if (frames[g.parentFrame].name == frame)
            or (not supports and frames[g.parentFrame].name.split(".")[0] == root)
        ]
        if supports:
            related = []
            current = scene.objects.get(obj)
            while current is not None:
                related.append(current.name)
                current = scene.objects.get(current.parent) if current.parent else None
        else:
            related = [name for name in scene.objects if _rests_on(scene, name, obj)]
        touching.update((shape, other) for shape in shapes for other in related)
    return touching


def _rests_on(scene: Scene, name: str, support: str) -> bool:
    """Whether object ``name`` is ``support`` or rests on it (directly or not)."""
    current: str | None = name
    while current is not None:
        if current == support:
            return True
        current = scene.objects[current].parent
    return False
