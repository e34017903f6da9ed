"""A simulated force sensor: linear springs on flat contact surfaces of the scene.

The kinematic simulation has no dynamics, so contact forces come from a penalty model: when a
tool frame's origin is below a surface (by ``0 < penetration <= depth`` [m], within the patch
radius) the surface pushes back with ``k · penetration`` [N] along its outward normal. The
controller needs the opposite — the force the tool *exerts on* its environment — expressed on
the virtual joints of a chain (Eq. 3, :func:`symbolink.controller.task.force_offset`); see
:func:`chain_forces`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from symbolink.core import Linkage

from .errors import ControllerError
from .linkage import linkage_forces
from .scene import ContactSurface, Pose


@dataclass(frozen=True, eq=False)
class SpringContact:
    """One contact surface resolved into a fixed frame (the frame the tool positions are in).

    ``point`` [m] and unit ``normal`` in that frame; ``radius`` [m] (inf = unbounded plane);
    ``depth`` [m]; ``stiffness`` k [N/m].
    """

    name: str
    point: np.ndarray
    normal: np.ndarray
    radius: float
    depth: float
    stiffness: float

    @classmethod
    def from_surface(
        cls, surface: ContactSurface, object_pose: Pose, default_stiffness: float
    ) -> SpringContact:
        """Place ``surface`` (given in its object's frame) at the object's pose ``object_pose``.

        ``default_stiffness`` [N/m] is used when the surface gives none.
        """
        stiffness = default_stiffness if surface.stiffness is None else surface.stiffness
        if not (stiffness > 0 and np.isfinite(stiffness)):
            raise ControllerError(
                f"contact surface {surface.name!r}: stiffness must be > 0 [N/m], got {stiffness}"
            )
        rotation, translation = object_pose
        return cls(
            name=surface.name,
            point=rotation @ surface.point + translation,
            normal=rotation @ surface.normal,
            radius=np.inf if surface.radius is None else float(surface.radius),
            depth=float(surface.depth),
            stiffness=float(stiffness),
        )

    def penetration(self, position: np.ndarray) -> float:
        """How deep [m] ``position`` is below the surface (0 when outside the contact zone)."""
        offset = position - self.point
        height = float(self.normal @ offset)
        if height >= 0.0 or -height > self.depth:
            return 0.0
        if self.radius != np.inf:
            lateral = offset - height * self.normal
            if float(lateral @ lateral) > self.radius * self.radius:
                return 0.0
        return -height

    def force_on_tool(self, position: np.ndarray) -> np.ndarray:
        """Force [N] (3,) the surface exerts on a tool point at ``position`` (along the normal)."""
        return (self.stiffness * self.penetration(position)) * self.normal


def tool_force(contacts: Iterable[SpringContact], position: np.ndarray) -> np.ndarray:
    """Total force [N] (3,) the tool point at ``position`` exerts on the contacts (reaction)."""
    total = np.zeros(3)
    for contact in contacts:
        depth = contact.penetration(position)
        if depth > 0.0:
            total -= (contact.stiffness * depth) * contact.normal
    return total


def chain_forces(
    linkage: Linkage,
    rotation_object_tool: np.ndarray,
    position_object_tool: np.ndarray,
    rotation_frame_object: np.ndarray,
    force_frame: np.ndarray,
) -> np.ndarray:
    """Generalised forces (6,) on the chain's virtual joints from a force at the tool origin.

    ``force_frame`` [N] (3,) is the force the tool exerts on its environment, in the frame the
    contacts live in; ``rotation_frame_object`` rotates object axes into that frame. Returns
    [N] on linear axes and [N m] on angular ones (positive = pushing towards larger values of
    the axis), as Eq. 3 expects.
    """
    wrench = np.zeros(6)
    wrench[:3] = rotation_frame_object.T @ force_frame
    return linkage_forces(linkage, rotation_object_tool, position_object_tool, wrench)
