"""Request and answer models of the read-only viewing endpoints (``/v1/scene``, ``/v1/instances``,
``/v1/kb/axes``) the studio page uses; any other client may use them too.

Requests are strict like the rest of the service's (unknown fields refused, no coercion);
answers describe the JSON the routes return for the OpenAPI document.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from .answers import MappedOut, Out
from .models import Name, PlanIn, _Strict

#: Most configurations one ``POST /v1/scene/poses`` turns into link poses.
MAX_POSE_ROWS = 5000
#: Most allowed instances one ``POST /v1/instances`` samples per group.
MAX_INSTANCES = 40

#: ``[x, y, z, qx, qy, qz, qw]``: position [m] and unit quaternion, in the scene's world frame.
PoseWire = list[float]
_POSE = "[x, y, z, qx, qy, qz, qw]: position [m] and unit quaternion in the scene's world frame."


class ScenePosesRequest(_Strict):
    """Joint configurations to place a robot's links for, in a scene."""

    q: list[list[float]] = Field(
        min_length=1,
        max_length=MAX_POSE_ROWS,
        description="Joint values [rad] or [m], one row per sample (e.g. a trajectory's `q`).",
    )
    robot: Name | None = Field(
        default=None, description="A URDF file inside the server's robots folder; default: bundled."
    )
    scene: dict[str, Any] | None = Field(
        default=None, description="An inline scene (docs/scene.md); default: the bundled one."
    )


def _optional(description: str) -> Any:
    return Field(default=None, description=description)


class ShapeOut(MappedOut):
    """A link's or object's shape, sizes [m]: `cylinder` (radius; length along z for a link,
    height for an object), `box` (size x, y, z), `sphere` (radius), `capsule` (radius, length)
    or `other` (a mesh: `type`, not drawn)."""

    kind: Literal["cylinder", "box", "sphere", "capsule", "other"]
    radius: float | None = _optional("[m]")
    length: float | None = _optional("[m] along z (a link's cylinder or capsule).")
    height: float | None = _optional("[m] along z (an object's cylinder).")
    size: list[float] | None = _optional("[m] edge lengths x, y, z.")
    type: str | None = _optional("The geometry's type (`other`).")

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        # A scene object's Shape (controller/scene.py): only the sizes of its kind.
        if value.kind == "cylinder":
            return {"kind": "cylinder", "radius": value.radius, "height": value.height}
        if value.kind == "sphere":
            return {"kind": "sphere", "radius": value.radius}
        return {"kind": "box", "size": list(value.size)}


class LinkShapeOut(Out):
    name: str = Field(description="The visual element's name (URDF link name + index).")
    frame: str = Field(description="The robot frame (URDF link) it is attached to.")
    shape: ShapeOut


class SceneObjectOut(Out):
    name: str
    pose: PoseWire = Field(description=_POSE)
    shape: ShapeOut | None = Field(description="Null: a bare frame.")
    on: str | None = Field(description="The object it rests on, if any.")


class SceneViewOut(Out):
    """A robot in a scene: link shapes, their world poses per configuration, the objects."""

    robot: str
    scene: str
    joints: list[str]
    q_start: list[float] = Field(description="The scene's start configuration [rad].")
    base: PoseWire = Field(description="The robot base's mount. " + _POSE)
    tool_frames: dict[str, str] = Field(description="Symbolic tool frame → robot frame.")
    links: list[LinkShapeOut]
    objects: list[SceneObjectOut]
    poses: list[list[PoseWire]] = Field(
        description="Per configuration, the world pose of every entry of `links`, in order."
    )


class InstancesRequest(PlanIn):
    """A plan, one of its steps, and optionally one constraint of that step to leave out."""

    step: Name = Field(description="The step whose allowed tool poses are sampled.")
    without: Name | None = Field(
        default=None,
        description="A constraint name of that step (e.g. `co`): also sample the step without it.",
    )
    n: int = Field(default=20, ge=1, le=MAX_INSTANCES, description="Instances per group.")
    seed: int = Field(default=0, ge=0, le=2**32 - 1, description="Seed of the random starts.")


class InstanceGroupOut(Out):
    label: str
    constraints: list[str] = Field(description="The step's constraints in this group.")
    poses: list[PoseWire] = Field(description="Allowed poses of the tool frame. " + _POSE)
    tries: int = Field(
        description="Random starts projected to find them (at most 4 n; fewer once n are found "
        "or the work bound of one request is spent)."
    )


class ToolShapeOut(Out):
    name: str
    shape: ShapeOut
    pose: PoseWire = Field(description="Relative to the tool frame. " + _POSE)


class InstancesOut(Out):
    """Allowed tool poses of a step (figures 5 and 6 of the paper) with and without one
    constraint; every pose satisfies every chain of its group."""

    step: str
    tool: str = Field(description="The symbolic tool frame of the step's first chain.")
    tool_frame: str = Field(description="The robot frame it maps to.")
    tool_shapes: list[ToolShapeOut] = Field(
        description="The tool's visual shapes with their poses relative to the tool frame."
    )
    groups: list[InstanceGroupOut]


class AxisOut(Out):
    name: str
    index: int
    unit: str = Field(description="`m` or `rad`.")
    linkages: list[str]
    extent: str | None = Field(
        description="The size property of both objects that `<`/`>` rules on this axis add "
        "(half each) to the offset; null: none."
    )
    counterparts: list[str]
    classes: list[str]
