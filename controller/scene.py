"""Where the robot and the objects are: a JSON scene file, read once into frozen dataclasses.

A scene gives, in one world frame (z up, against gravity; lengths in [m], angles in [rad]):

* the robot's base pose and start configuration ``q_start`` [rad],
* the mapping of symbolic tool frames (``spatula``, ``spatula.blade``) to robot frame names,
* the objects' poses — absolute, or relative to a parent object (``"on": "oven"``) so that
  moving the parent moves the child — and their optional shapes,
* optional contact surfaces for the simulated force sensor (see :mod:`.contact`).

Poses are a position and either a unit quaternion ``[x, y, z, w]`` or ``rpy`` (roll about x,
pitch about y, yaw about z, applied as ``Rz(yaw) Ry(pitch) Rx(roll)``). A quaternion whose norm
differs from 1 by more than :data:`QUATERNION_TOLERANCE` is an error, never silently normalised.
The file format is documented in ``docs/scene.md``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Literal, NamedTuple

import numpy as np
from pydantic import BaseModel, ConfigDict, Strict, ValidationError, model_validator
from symbolink.core import UnknownNameError

from .errors import SceneError

#: How far a quaternion's norm may be from 1 (rounding in a hand-written file) before it is an
#: error. Within it the quaternion is used as the rotation it denotes (norm 1 after rounding).
QUATERNION_TOLERANCE = 1e-4

#: Name of the gravity-aligned reference object of the symbolic layer.
WORLD = "world"

BUNDLED_SCENE = "pancake.json"

#: Largest coordinate [m] a scene may give (a kitchen is not a light year wide); larger numbers
#: overflow when composed and are refused with the field's name.
MAX_COORDINATE = 1e4

#: Longest ``on`` chain (object on object on …) a scene may hold.
MAX_SUPPORT_DEPTH = 1000


# -- poses ------------------------------------------------------------------------------------
class Pose(NamedTuple):
    """A rigid transform: ``rotation`` (3, 3) and ``translation`` (3,) [m].

    ``Pose(R, p)`` maps coordinates in the child frame to the parent frame: ``x_parent = R x + p``.
    Unpacks as ``R, p = pose``.
    """

    rotation: np.ndarray
    translation: np.ndarray

    @classmethod
    def identity(cls) -> Pose:
        return cls(_frozen(np.eye(3)), _frozen(np.zeros(3)))

    @classmethod
    def of(cls, rotation: object, translation: object) -> Pose:
        """A checked pose: ``rotation`` must be a proper rotation matrix (to 1e-6)."""
        rotation = np.asarray(rotation, dtype=float)
        translation = np.asarray(translation, dtype=float)
        if rotation.shape != (3, 3) or translation.shape != (3,):
            raise SceneError(
                f"a pose needs a (3, 3) rotation and a (3,) translation [m], got shapes "
                f"{rotation.shape} and {translation.shape}"
            )
        if not (np.isfinite(rotation).all() and np.isfinite(translation).all()):
            raise SceneError("a pose must be finite (no NaN or inf)")
        error = np.abs(rotation.T @ rotation - np.eye(3)).max()
        if error > 1e-6 or np.linalg.det(rotation) < 0:
            raise SceneError(
                f"not a rotation matrix (|RᵀR − I| = {error:.3g}, det = "
                f"{np.linalg.det(rotation):.3g})"
            )
        return cls(_frozen(rotation), _frozen(translation))

    @classmethod
    def from_quaternion(
        cls, position: Sequence[float], quaternion: Sequence[float], what: str = "pose"
    ) -> Pose:
        """From ``position`` [m] and a unit quaternion ``[x, y, z, w]`` (``what`` names it).

        A quaternion whose norm is off by more than :data:`QUATERNION_TOLERANCE` is an error.
        """
        q = np.asarray(quaternion, dtype=float)
        if q.shape != (4,) or not np.isfinite(q).all() or np.abs(q).max() > 2.0:
            raise SceneError(
                f"{what}: a unit quaternion is four finite numbers [x, y, z, w] of magnitude at "
                f"most 1, got {q.tolist() if q.ndim == 1 else q}",
                what=what,
            )
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > QUATERNION_TOLERANCE:
            raise SceneError(
                f"{what}: quaternion {q.tolist()} is not normalised (norm {norm:.6g}); "
                f"give a unit quaternion [x, y, z, w] (|norm − 1| <= {QUATERNION_TOLERANCE})",
                what=what,
                norm=norm,
            )
        x, y, z, w = q / norm
        rotation = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        return cls(_frozen(rotation), _frozen(_position(position, what)))

    @classmethod
    def from_rpy(cls, position: Sequence[float], rpy: Sequence[float], what: str = "pose") -> Pose:
        """From ``position`` [m] and ``rpy`` [rad]: ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

        The URDF convention, the same as Pinocchio's ``pinocchio.rpy.rpyToMatrix`` (equal to
        1e-15, tests/controller/test_rpy_pinocchio.py). Kept rather than calling it: its
        products round differently in the last bit, which would move every documented figure
        of an execution (docs/service.md) and could tip a borderline trial of the evaluation,
        for no gain in accuracy; and scene files are read without loading Pinocchio.
        """
        angles = np.asarray(rpy, dtype=float)
        if angles.shape != (3,) or not np.isfinite(angles).all():
            raise SceneError(f"{what}: rpy is three finite angles [rad], got {angles}")
        roll, pitch, yaw = (float(a) for a in angles)
        cr, sr = math.cos(roll), math.sin(roll)
        cp, sp = math.cos(pitch), math.sin(pitch)
        cy, sy = math.cos(yaw), math.sin(yaw)
        rotation = np.array(
            [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ]
        )
        return cls(_frozen(rotation), _frozen(_position(position, what)))

    def compose(self, other: Pose | tuple[np.ndarray, np.ndarray]) -> Pose:
        """``self ∘ other``: ``other`` (a pose or ``(R, p)``) is given in ``self``'s child frame."""
        rotation, translation = other
        return Pose(
            _frozen(self.rotation @ rotation),
            _frozen(self.rotation @ translation + self.translation),
        )

    def inverse(self) -> Pose:
        rotation_t = self.rotation.T
        return Pose(_frozen(rotation_t), _frozen(-rotation_t @ self.translation))

    def quaternion(self) -> np.ndarray:
        """The rotation as a unit quaternion ``[x, y, z, w]`` with ``w >= 0``."""
        r = self.rotation
        trace = np.trace(r)
        if trace > 0:
            s = 2.0 * math.sqrt(trace + 1.0)
            q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
        else:
            i = int(np.argmax(np.diag(r)))
            j, k = (i + 1) % 3, (i + 2) % 3
            s = 2.0 * math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
            q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
            q[i] = s / 4
            q[j] = (r[j, i] + r[i, j]) / s
            q[k] = (r[k, i] + r[i, k]) / s
        quat = np.array(q)
        quat /= np.linalg.norm(quat)
        return -quat if quat[3] < 0 else quat


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


def _position(position: Sequence[float], what: str) -> np.ndarray:
    p = np.asarray(position, dtype=float)
    if p.shape != (3,) or not np.isfinite(p).all() or np.abs(p).max() > MAX_COORDINATE:
        raise SceneError(
            f"{what}: a position is three finite numbers [m] within ±{MAX_COORDINATE:g}, got "
            f"{p.tolist() if p.ndim == 1 else p}",
            what=what,
        )
    return p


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


# -- the file format (pydantic at the edge) ---------------------------------------------------
class _Strict(BaseModel):
    # strict: JSON types are not coerced ("1" is no number, 1 no boolean; an integer is a number)
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


#: Lax as containers only (json.loads gives lists); their numbers are strict.
_Vec3 = Annotated[tuple[float, float, float], Strict(False)]
_Vec4 = Annotated[tuple[float, float, float, float], Strict(False)]
_NamePair = Annotated[tuple[str, str], Strict(False)]


class _PoseFile(_Strict):
    position: _Vec3
    quaternion: _Vec4 | None = None
    rpy: _Vec3 | None = None

    @model_validator(mode="after")
    def _one_rotation(self) -> _PoseFile:
        if self.quaternion is not None and self.rpy is not None:
            raise ValueError("give either quaternion or rpy, not both")
        return self

    def pose(self, what: str) -> Pose:
        if self.rpy is not None:
            return Pose.from_rpy(self.position, self.rpy, what)
        return Pose.from_quaternion(self.position, self.quaternion or (0, 0, 0, 1), what)


class _ShapeFile(_Strict):
    kind: Literal["cylinder", "box", "sphere"]
    radius: float | None = None
    height: float | None = None
    size: _Vec3 | None = None

    def shape(self, what: str) -> Shape:
        sizes = [v for v in (self.radius, self.height, *(self.size or ())) if v is not None]
        if not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in sizes):
            raise SceneError(f"{what}: shape sizes must be finite and at most {MAX_COORDINATE:g} m")
        if self.kind == "sphere":
            if self.radius is None or self.radius <= 0:
                raise SceneError(f"{what}: a sphere needs radius > 0 [m]")
            return Shape("sphere", radius=self.radius)
        if self.kind == "cylinder":
            if self.radius is None or self.height is None or self.radius <= 0 or self.height <= 0:
                raise SceneError(f"{what}: a cylinder needs radius > 0 and height > 0 [m]")
            return Shape("cylinder", radius=self.radius, height=self.height)
        if self.size is None or min(self.size) <= 0:
            raise SceneError(f"{what}: a box needs size [x, y, z] > 0 [m]")
        return Shape("box", size=self.size)


class _ObjectFile(_PoseFile):
    on: str | None = None
    gravity_aligned: bool = False
    shape: _ShapeFile | None = None
    description: str = ""


class _ContactFile(_Strict):
    name: str
    object: str
    point: _Vec3
    normal: _Vec3
    radius: float | None = None
    depth: float = 0.05
    stiffness: float | None = None


class _RobotFile(_Strict):
    base: _PoseFile
    q_start: list[float] | None = None
    tool_frames: dict[str, str]


class _SceneFile(_Strict):
    name: str
    description: str = ""
    robot: _RobotFile
    objects: dict[str, _ObjectFile]
    contacts: list[_ContactFile] = []
    allowed_collisions: list[_NamePair] = []


def bundled_scene_path() -> Path:
    """Path of the bundled ``pancake.json``."""
    return Path(str(resources.files("symbolink.controller").joinpath("scenes", BUNDLED_SCENE)))


def load_scene(path: str | os.PathLike[str] | None = None) -> Scene:
    """Read a scene file (``None``: the bundled pancake scene). Errors name the field."""
    file = bundled_scene_path() if path is None else Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as error:
        raise SceneError(f"cannot read scene file {str(file)!r}: {error.strerror}") from None
    return scene_from_text(text, source=str(file))


def scene_from_text(text: str, source: str = "<text>") -> Scene:
    """Build a :class:`Scene` from the JSON text of a scene file; ``source`` names it in errors
    (which give the line and column of bad JSON)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise SceneError(
            f"scene file {source!r} is not JSON: {error.msg} at line {error.lineno}, "
            f"column {error.colno}"
        ) from None
    except RecursionError:
        raise SceneError(f"scene file {source!r} nests too deeply") from None
    return scene_from_dict(data, source=source)


def scene_from_dict(data: object, source: str = "<dict>") -> Scene:
    """Build a :class:`Scene` from the parsed JSON of a scene file."""
    try:
        parsed = _SceneFile.model_validate(data)
    except ValidationError as error:
        problems = "; ".join(
            f"{'.'.join(str(part) for part in e['loc']) or '(top)'}: {e['msg']}"
            for e in error.errors()
        )
        raise SceneError(f"invalid scene {source!r}: {problems}", source=source) from None
    try:
        return _build(parsed, source)
    except SceneError as error:
        raise SceneError(f"invalid scene {source!r}: {error.message}", **error.details) from None


def _build(parsed: _SceneFile, source: str) -> Scene:
    objects = {
        name: SceneObject(
            name=name,
            pose=entry.pose(f"object {name!r}"),
            parent=entry.on,
            gravity_aligned=entry.gravity_aligned,
            shape=None if entry.shape is None else entry.shape.shape(f"object {name!r}"),
        )
        for name, entry in parsed.objects.items()
    }
    contacts = []
    for entry in parsed.contacts:
        what = f"contact surface {entry.name!r}"
        normal = np.asarray(entry.normal, dtype=float)
        norm = float(np.linalg.norm(normal))
        if norm < 1e-9:
            raise SceneError(f"{what}: the normal must not be zero")
        if entry.stiffness is not None and entry.stiffness <= 0:
            raise SceneError(f"{what}: stiffness must be > 0 [N/m], got {entry.stiffness}")
        if entry.depth <= 0 or (entry.radius is not None and entry.radius <= 0):
            raise SceneError(f"{what}: depth and radius must be > 0 [m]")
        contacts.append(
            ContactSurface(
                name=entry.name,
                object=entry.object,
                point=_frozen(np.asarray(entry.point, dtype=float)),
                normal=_frozen(normal / norm),
                radius=entry.radius,
                depth=entry.depth,
                stiffness=entry.stiffness,
            )
        )
    robot = parsed.robot
    q_start = None if robot.q_start is None else tuple(robot.q_start)
    if q_start is not None and not all(math.isfinite(v) for v in q_start):
        raise SceneError("robot.q_start must be finite numbers [rad]")
    return Scene(
        name=parsed.name,
        base=robot.base.pose("robot base"),
        q_start=q_start,
        tool_frames=robot.tool_frames,
        objects=objects,
        contacts=tuple(contacts),
        description=parsed.description,
        source=source,
        allowed_collisions=tuple((a, b) for a, b in parsed.allowed_collisions),
    )
