"""Where the robot and the objects are: frozen dataclasses of one world frame.

A scene gives, in one world frame (z up, against gravity; lengths in [m], angles in [rad]):

* the robot's base pose and start configuration ``q_start`` [rad],
* the mapping of symbolic tool frames (``spatula``, ``spatula.blade``) to robot frame names,
* the objects' poses (:class:`~.pose.Pose`) — absolute, or relative to a parent object
  (``"on": "oven"``) so that moving the parent moves the child — and their optional shapes,
* optional contact surfaces for the simulated force sensor (see :mod:`.contact`).

It is read from a JSON file by :mod:`.scene_file` (format: ``docs/scene.md``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Literal

import numpy as np
from symbolink.core import UnknownNameError

from .errors import SceneError
from .pose import MAX_COORDINATE, QUATERNION_TOLERANCE, Pose

__all__ = [
    "MAX_COORDINATE",
    "MAX_SHAPED_OBJECTS",
    "MAX_SUPPORT_DEPTH",
    "QUATERNION_TOLERANCE",
    "WORLD",
    "ContactSurface",
    "Pose",
    "Scene",
    "SceneObject",
    "Shape",
]

#: Name of the gravity-aligned reference object of the symbolic layer.
WORLD = "world"

#: Longest ``on`` chain (object on object on …) a scene may hold.
MAX_SUPPORT_DEPTH = 1000

#: Most objects with a ``shape`` a scene may hold: Pinocchio's ``addGeometryObject`` resizes an
#: ngeoms × ngeoms pair map on each call, so building the collision model costs about the cube
#: of their number (seconds at a few thousand shapes, held in the one execution slot).
MAX_SHAPED_OBJECTS = 512


# -- scene parts ------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Shape:
    """An object's extent in its own frame (centred): a ``cylinder`` (``radius``, ``height``
    along z), a ``box`` (``size`` = x, y, z edge lengths) or a ``sphere`` (``radius``). All in
    [m]. The collision checker uses it as the object's geometry."""

    kind: Literal["cylinder", "box", "sphere"]
    radius: float = 0.0
    height: float = 0.0
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class SceneObject:
    """One object of the scene.

    ``pose`` is relative to the ``parent`` object's frame (or to the world when ``parent`` is
    None). A ``gravity_aligned`` object takes only its *position* from the parent chain: its
    rotation is ``pose.rotation`` in world axes whatever the parent's orientation (the symbolic
    ``world`` object is such a frame).
    """

    name: str
    pose: Pose
    parent: str | None = None
    gravity_aligned: bool = False
    shape: Shape | None = None


@dataclass(frozen=True, slots=True)
class ContactSurface:
    """A flat, springy patch on an object, for the simulated force sensor (:mod:`.contact`).

    In the object's frame: ``point`` [m] on the surface, outward unit ``normal``, ``radius`` [m]
    of the patch around ``point`` (None = unbounded plane). A tool frame whose origin is below
    the surface by ``0 < penetration <= depth`` [m] and within the radius feels the spring force
    ``stiffness`` [N/m] × penetration along the normal. ``stiffness`` None = the executor's
    option.
    """

    name: str
    object: str
    point: np.ndarray
    normal: np.ndarray
    radius: float | None = None
    depth: float = 0.05
    stiffness: float | None = None


# -- the scene --------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Scene:
    """A robot mount, its tool frames and fixed objects. Built by :func:`load_scene`.

    * ``base``: world pose of the robot's base.
    * ``q_start``: start configuration [rad] (None: the robot's neutral configuration).
    * ``tool_frames``: symbolic tool frame → robot frame name.
    * ``objects``: by name; poses are resolved through their parents by :meth:`object_pose`.
    * ``allowed_collisions``: pairs of names (robot collision geometries by link name, or scene
      objects) the collision checker leaves out, besides adjacent links.
    """

    name: str
    base: Pose
    q_start: tuple[float, ...] | None
    tool_frames: Mapping[str, str]
    objects: Mapping[str, SceneObject]
    contacts: tuple[ContactSurface, ...] = ()
    description: str = ""
    source: str = ""
    allowed_collisions: tuple[tuple[str, str], ...] = ()
    _resolved: dict[str, Pose] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "tool_frames", MappingProxyType(dict(self.tool_frames)))
        object.__setattr__(self, "objects", MappingProxyType(dict(self.objects)))
        for obj in self.objects.values():
            if obj.parent is not None and obj.parent not in self.objects:
                raise SceneError(
                    f"object {obj.name!r} is on {obj.parent!r}, which is not in the scene; "
                    f"objects: {', '.join(sorted(self.objects))}",
                    object=obj.name,
                )
        self._check_acyclic()
        shaped = sum(1 for obj in self.objects.values() if obj.shape is not None)
        if shaped > MAX_SHAPED_OBJECTS:
            raise SceneError(
                f"the scene has {shaped} objects with a shape; at most {MAX_SHAPED_OBJECTS} are "
                "supported (the collision checker's cost grows with the cube of their number): "
                "leave out the shapes of objects no step comes near",
                limit=MAX_SHAPED_OBJECTS,
            )
        for contact in self.contacts:
            self._object(contact.object, f"contact surface {contact.name!r}")

    # -- queries ----------------------------------------------------------------------------
    @property
    def object_names(self) -> tuple[str, ...]:
        """Names of the objects a constraint may use as its reference (``world`` included)."""
        names = set(self.objects)
        names.add(WORLD)
        return tuple(sorted(names))

    def object_pose(self, name: str) -> Pose:
        """World pose of object ``name`` (``world`` defaults to the identity when not listed).

        Resolved iteratively down the ``on`` chain (no recursion, linear in its depth).
        """
        cached = self._resolved.get(name)
        if cached is not None:
            return cached
        if name == WORLD and WORLD not in self.objects:
            return self._resolved.setdefault(name, Pose.identity())
        chain = [self._object(name)]  # the object, then its parents up to a resolved one
        while chain[-1].parent is not None and chain[-1].parent not in self._resolved:
            chain.append(self.objects[chain[-1].parent])
        top = chain[-1].parent
        pose = None if top is None else self._resolved[top]
        for obj in reversed(chain):
            if pose is None:
                pose = obj.pose
            else:
                placed = pose.compose(obj.pose)
                pose = (
                    Pose(obj.pose.rotation, placed.translation) if obj.gravity_aligned else placed
                )
            self._resolved[obj.name] = pose
        return self._resolved[name]

    def robot_frame(self, tool: str) -> str:
        """The robot frame a symbolic tool frame maps to; unknown tools list the known ones."""
        try:
            return self.tool_frames[tool]
        except KeyError:
            raise SceneError(
                UnknownNameError("tool frame", tool, self.tool_frames).message
                + " (add it to the scene's robot.tool_frames)",
                tool=tool,
                known=sorted(self.tool_frames),
            ) from None

    def contact_surfaces(self) -> tuple[ContactSurface, ...]:
        return self.contacts

    # -- variations -------------------------------------------------------------------------
    def with_object_pose(self, name: str, pose: Pose | tuple[np.ndarray, np.ndarray]) -> Scene:
        """A copy with object ``name`` at world ``pose``; objects on it move along.

        An object that has a parent keeps it: its relative pose is recomputed.
        """
        obj = self._object(name)
        pose = Pose.of(*pose)
        if obj.parent is not None:
            parent = self.object_pose(obj.parent)
            relative = parent.inverse().compose(pose)
            if obj.gravity_aligned:
                relative = Pose(pose.rotation, relative.translation)
            pose = relative
        objects = dict(self.objects)
        objects[name] = replace(obj, pose=pose)
        return replace(self, objects=objects)

    def with_robot(
        self,
        *,
        base: Pose | None = None,
        q_start: Iterable[float] | None = None,
        tool_frames: Mapping[str, str] | None = None,
    ) -> Scene:
        """A copy with another robot mount, start configuration [rad] or tool-frame mapping."""
        return replace(
            self,
            base=self.base if base is None else Pose.of(*base),
            q_start=self.q_start if q_start is None else tuple(float(v) for v in q_start),
            tool_frames=self.tool_frames if tool_frames is None else dict(tool_frames),
        )

    # -- internals ----------------------------------------------------------------------------
    def _object(self, name: str, where: str = "") -> SceneObject:
        try:
            return self.objects[name]
        except KeyError:
            prefix = f"{where}: " if where else ""
            raise SceneError(
                prefix + UnknownNameError("scene object", name, self.object_names).message,
                object=name,
                known=list(self.object_names),
            ) from None

    def _check_acyclic(self) -> None:
        """No object is (indirectly) on itself; one pass over every ``on`` chain, linear in the
        number of objects, and chains deeper than :data:`MAX_SUPPORT_DEPTH` are refused."""
        depth: dict[str, int] = {}  # finished objects: how many supports lie below them
        for name in self.objects:
            path: list[str] = []
            on_path: set[str] = set()
            current: str | None = name
            while current is not None and current not in depth:
                if current in on_path:
                    cycle = [*path[path.index(current) :], current]
                    raise SceneError(f"objects are on each other in a cycle: {' -> '.join(cycle)}")
                path.append(current)
                on_path.add(current)
                current = self.objects[current].parent
            below = -1 if current is None else depth[current]
            for obj in reversed(path):
                below += 1
                depth[obj] = below
                if below > MAX_SUPPORT_DEPTH:
                    raise SceneError(
                        f"object {obj!r} rests on a chain of {below} objects ('on'); at most "
                        f"{MAX_SUPPORT_DEPTH} are supported",
                        object=obj,
                    )
