"""The scene file: JSON read strictly (pydantic at the edge) into a :class:`~.scene.Scene`.

The format is documented in ``docs/scene.md``; every error is a :class:`SceneError` naming the
field (and, for text, the line and column).
"""

from __future__ import annotations

import math
import os
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Strict, ValidationError, model_validator
from symbolink.core.strict_json import (
    CONSTANT,
    DEPTH,
    INTEGER,
    MEMBER,
    SYNTAX,
    JsonRefusal,
    strict_loads,
)

from .errors import SceneError
from .pose import MAX_COORDINATE, Pose, frozen_array
from .scene import ContactSurface, Scene, SceneObject, Shape

BUNDLED_SCENE = "pancake.json"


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
    (which give the line and column of bad JSON: :func:`symbolink.core.strict_json.strict_loads`,
    so an object named twice is refused, not silently dropped)."""
    try:
        data = strict_loads(text)
    except JsonRefusal as refusal:
        at = f"at line {refusal.line}, column {refusal.column}"
        reasons = {
            SYNTAX: f"is not JSON: {refusal.what} {at}",
            DEPTH: "nests too deeply",
            MEMBER: f"gives the member {refusal.what!r} twice in one JSON object (two objects "
            "of one name?); give each member once",
            CONSTANT: f"has {refusal.what} {at}, which is not JSON: give a finite number",
            INTEGER: f"has {refusal.what} {at}; give a number of a few digits",
        }
        raise SceneError(f"scene file {source!r} {reasons[refusal.kind]}") from None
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
                point=frozen_array(np.asarray(entry.point, dtype=float)),
                normal=frozen_array(normal / norm),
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
