"""Named evaluation set-ups: a scene file and a tool mount (where the blade sits on the flange).

* ``paper`` (primary): ``controller/scenes/paper.json`` — the oven's nominal pose from the
  authors' released script (top surface 1.150 m forward, 0.763 m up from ROSIE's base frame) —
  with the authors' spatula mount (0.124, −0.266, 0.126) m, quaternion xyzw
  (−0.092, 0.038, −0.381, 0.919) from the flange (SPEC §9).
* ``onaxis``: ``onaxis.json`` (the earlier bundled ``pancake.json`` plus the counter and the allowed
  blade–pancake contact) with the URDF's spatula on the wrist's last
  axis (blade 0.33 m along the flange's z), kept for comparison; its oven pose was chosen so
  the constraint-based controller reached every corner, which the paper's scene does not do.

Tool mounts for the sweep (positions [m] and quaternions xyzw of the blade frame in the
flange frame; blade x = handle → tip, z = normal of the blade's face):

* ``authors``: the released script's.
* ``onaxis``: the URDF's (a flip is a wrist roll).
* ``perpendicular``: the handle perpendicular to the last axis — 0.08 m out of the flange,
  then 0.25 m along the flange's x; blade face normal along the flange's z.
* ``hand``: a hand-like grasp — the handle 45° off the last axis (rotated about the flange's
  y), starting 0.10 m out of the flange (a palm), the blade 0.25 m along it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from symbolink.controller import RobotModel, Scene, load_scene
from symbolink.controller.posture import Posture

from .protocol import EvaluationError


@dataclass(frozen=True)
class ToolMount:
    """The blade frame's pose in the flange frame: ``position_m`` [m], ``quaternion_xyzw``.

    ``None`` position means "as the URDF has it" (the on-axis mount).
    """

    name: str
    position_m: tuple[float, float, float] | None
    quaternion_xyzw: tuple[float, float, float, float] | None

    def apply(self, robot: RobotModel) -> RobotModel:
        """``robot`` with the blade here (the handle follows it, tilted by :data:`HANDLE_CRANK`)."""
        from symbolink.controller.tool_mount import mount_tool, tool_in_parent

        if self.position_m is None or self.quaternion_xyzw is None:
            position, quaternion = tool_in_parent(robot)
        else:
            position, quaternion = self.position_m, self.quaternion_xyzw
        return mount_tool(robot, position, quaternion, crank=HANDLE_CRANK)

    def to_wire(self, robot: RobotModel) -> dict[str, object]:
        """Name and the pose actually in ``robot`` (after :meth:`apply`): a member of the
        evaluation's result file (not a service answer)."""
        from symbolink.controller.tool_mount import tool_in_parent

        position, quaternion = tool_in_parent(robot)
        return {
            "name": self.name,
            "position_m": [round(float(v), 6) for v in position],
            "quaternion_xyzw": [round(float(v), 6) for v in quaternion],
        }


def _about_y(angle: float) -> tuple[float, float, float, float]:
    return (0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2))


def _hand_position() -> tuple[float, float, float]:
    # the handle leaves the palm (0.10 m out) at 45° from the flange z, in the x–z plane
    along = np.array([math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4)]) * 0.25
    return tuple(float(v) for v in along + np.array([0.0, 0.0, 0.10]))  # type: ignore[return-value]


#: How far a mount tilts the handle out of the blade's plane [rad]: none, because the bundled
#: URDF's handle is already a kitchen turner's offset handle (it rises 30° from the blade's rear
#: edge; with a straight 24 mm handle in the plane of a 3 mm blade no blade could lie flat on the
#: oven without the handle entering it). A mount moves the handle's shapes with the blade.
HANDLE_CRANK = 0.0

#: The authors' released harness (SPEC §9): blade frame in the flange frame.
AUTHORS_MOUNT = ToolMount("authors", (0.124, -0.266, 0.126), (-0.092, 0.038, -0.381, 0.919))
MOUNTS = {
    "authors": AUTHORS_MOUNT,
    "onaxis": ToolMount("onaxis", None, None),
    "perpendicular": ToolMount("perpendicular", (0.25, 0.0, 0.08), (0.0, 0.0, 0.0, 1.0)),
    # blade x along the handle, 45° between the flange's x and z: −45° about the flange's y
    "hand": ToolMount("hand", _hand_position(), _about_y(-math.pi / 4)),
}


#: The pair the task is about: the blade slides under (into) the pancake it lifts. Left out of
#: the collision check for the named scenes; every other pair counts. (Kept here, not in the
#: scene files: the scene loader does not accept JSON arrays for its ``allowed_collisions``.)
TASK_CONTACTS = (("spatula.blade", "pancake"),)


#: The controller's posture task for the bundled 7-joint LWR (:mod:`symbolink.controller.posture`):
#: the elbow A4 bent 90° (as in the start configuration), the wrist centred in A5 and bent 60°
#: in A6, away from the wrist singularity (A6 = 0) the start configuration sits in, where the
#: first cycles otherwise choose the wrist's bend; A1–A3 and A7 free. Weight 0.1, gain 1 /s.
#: Chosen from the failures of seeds 0–9 (docs/evaluation.md, "Why the approach and the under
#: step fail"); not used by the tables (it breaks the flip), only with --posture.
ARM_POSTURE = Posture((None, None, None, -math.pi / 2, 0.0, math.pi / 3, None))


@dataclass(frozen=True)
class SceneChoice:
    """A named (or file) scene with its default tool mount, the pairs allowed to touch and the
    controller's posture task (named scenes: :data:`ARM_POSTURE`; a file: none)."""

    name: str
    file: Path
    mount: ToolMount
    allowed_collisions: tuple[tuple[str, str], ...] = ()
    posture: Posture | None = None


def _bundled(name: str) -> Path:
    return Path(str(resources.files("symbolink.controller").joinpath("scenes", name)))


SCENES = {
    "paper": ("paper.json", "authors"),
    "onaxis": ("onaxis.json", "onaxis"),
}
PRIMARY_SCENE = "paper"


def choose_scene(text: str | None, mount: str | None = None) -> SceneChoice:
    """``--scene NAME|FILE`` and ``--tool-mount NAME``: a named scene (default ``paper``) with
    its mount, or a scene file with the URDF's mount; ``mount`` overrides either."""
    text = text or PRIMARY_SCENE
    if text in SCENES:
        file, default_mount = SCENES[text]
        path, name = _bundled(file), text
    else:
        path = Path(text)
        if not path.is_file():
            raise EvaluationError(
                f"scene {text!r} is neither a named scene ({', '.join(SCENES)}) nor a file"
            )
        name, default_mount = path.stem, "onaxis"
    chosen = mount or default_mount
    if chosen not in MOUNTS:
        raise EvaluationError(f"unknown tool mount {chosen!r}; known: {', '.join(MOUNTS)}")
    named = text in SCENES
    allowed = TASK_CONTACTS if named else ()
    return SceneChoice(name, path, MOUNTS[chosen], allowed, ARM_POSTURE if named else None)


def load_choice(choice: SceneChoice, robot: RobotModel) -> tuple[RobotModel, Scene]:
    """The robot with the choice's tool mount, and the scene (with its allowed pairs)."""
    scene = load_scene(choice.file)
    allowed = tuple(scene.allowed_collisions) + choice.allowed_collisions
    return choice.mount.apply(robot), dataclasses.replace(scene, allowed_collisions=allowed)
