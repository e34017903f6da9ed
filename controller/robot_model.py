"""A robot's kinematics for the controller: a thin wrapper around a Pinocchio model.

Everything is expressed in the robot's base frame unless a ``base`` placement is given: the
scene mounts the robot by passing the world pose of its base (``with_base``), and from then on
``frame_pose`` and ``frame_jacobian`` are in the scene's world frame.
"""

from __future__ import annotations

import importlib.metadata
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin
from symbolink.core import UnknownNameError

from .errors import RobotModelError
from .urdf_loading import check_joints, check_urdf_xml, collision_geometry, lock_joints

#: The bundled KUKA LWR4+ holding a spatula (see its header comment and docs/scene.md).
BUNDLED_URDF = "lwr4_spatula.urdf"

#: Joints of the Franka Panda of example-robot-data that a tool-holding arm keeps still.
PANDA_FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")


def bundled_urdf_path() -> Path:
    """Path of the bundled ``lwr4_spatula.urdf``."""
    return Path(str(resources.files("symbolink.controller").joinpath("robots", BUNDLED_URDF)))


def example_robot_data_urdf(robot: str = "panda") -> Path:
    """Path of a URDF shipped inside the installed ``example-robot-data`` wheel (no download).

    ``robot`` is the description folder's stem, e.g. ``panda`` →
    ``robots/panda_description/urdf/panda.urdf``.
    """
    relative = f"cmeel.prefix/share/example-robot-data/robots/{robot}_description/urdf/{robot}.urdf"
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise RobotModelError(
            "the example-robot-data package is not installed; install the project's "
            "dependencies (pip install -e .)"
        ) from None
    path = Path(str(dist.locate_file(relative)))
    if not path.is_file():
        raise RobotModelError(
            f"example-robot-data has no URDF for {robot!r} (looked for {path})", robot=robot
        )
    return path


@dataclass(frozen=True, eq=False)
class RobotModel:
    """Kinematics of a fixed-base serial robot with revolute/prismatic joints (nq == nv).

    * ``q_lower``, ``q_upper``: joint position limits [rad] or [m], from the URDF.
    * ``velocity_limit``: joint velocity limits [rad/s] or [m/s], from the URDF.
    * ``base``: world placement of the robot's base (identity unless mounted by a scene).
    * ``geometry``: the collision geometry of the URDF's ``<collision>`` elements (Pinocchio
      ``GeometryModel``, shapes checked by coal); empty when the URDF has none.

    ``data`` is a scratch buffer reused by every query (not thread-safe: use one
    :class:`RobotModel` per thread, see :meth:`copy`).
    """

    model: pin.Model
    name: str
    source: str
    base: pin.SE3 = field(default_factory=pin.SE3.Identity)
    geometry: pin.GeometryModel = field(default_factory=pin.GeometryModel, repr=False)
    data: pin.Data = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", self.model.createData())

    # -- dimensions and limits ----------------------------------------------------------------
    @property
    def nq(self) -> int:
        return int(self.model.nq)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.model.names[1:])

    @property
    def q_lower(self) -> np.ndarray:
        """Lower joint position limits [rad] / [m], shape (nq,)."""
        return np.array(self.model.lowerPositionLimit, dtype=float)

    @property
    def q_upper(self) -> np.ndarray:
        """Upper joint position limits [rad] / [m], shape (nq,)."""
        return np.array(self.model.upperPositionLimit, dtype=float)

    @property
    def velocity_limit(self) -> np.ndarray:
        """Joint velocity limits [rad/s] / [m/s], shape (nq,)."""
        return np.array(self.model.velocityLimit, dtype=float)

    @property
    def neutral(self) -> np.ndarray:
        """The neutral configuration clipped into the limits, shape (nq,)."""
        return np.clip(pin.neutral(self.model), self.q_lower, self.q_upper)

    @property
    def frame_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.model.frames)

    # -- mounting -------------------------------------------------------------------------------
    def with_base(self, rotation: np.ndarray, translation: np.ndarray) -> RobotModel:
        """The same robot with its base at world pose ``(rotation (3,3), translation (3,) [m])``."""
        return RobotModel(
            self.model,
            self.name,
            self.source,
            pin.SE3(np.asarray(rotation, float), np.asarray(translation, float)),
            self.geometry,
        )

    def copy(self) -> RobotModel:
        """An independent copy (own scratch data), e.g. for another thread."""
        return RobotModel(self.model, self.name, self.source, self.base, self.geometry)

    # -- queries ---------------------------------------------------------------------------------
    def frame_id(self, name: str) -> int:
        """Index of frame ``name``; an unknown name raises, listing the known frames."""
        if not self.model.existFrame(name):
            raise RobotModelError(
                UnknownNameError("robot frame", name, self.frame_names).message,
                robot=self.name,
                frame=name,
                known=list(self.frame_names),
            )
        return int(self.model.getFrameId(name))

    def check_configuration(self, q: np.ndarray | Sequence[float], what: str = "q") -> np.ndarray:
        """``q`` as a float array of shape (nq,), or a clear error."""
        array = np.asarray(q, dtype=float)
        if array.shape != (self.nq,):
            raise RobotModelError(
                f"{what} must have {self.nq} joint values for robot {self.name!r}, "
                f"got shape {array.shape}",
                expected=self.nq,
            )
        if not np.isfinite(array).all():
            raise RobotModelError(f"{what} contains NaN or infinite values: {array.tolist()}")
        return array

    def frame_pose(self, q: np.ndarray, frame: str | int) -> tuple[np.ndarray, np.ndarray]:
        """World pose of ``frame`` at ``q``: ``(R (3,3), p (3,) [m])``."""
        fid = frame if isinstance(frame, int) else self.frame_id(frame)
        q = self.check_configuration(q)
        pin.framesForwardKinematics(self.model, self.data, q)
        placement = self.base * self.data.oMf[fid]
        return placement.rotation.copy(), placement.translation.copy()

    def frame_jacobian(self, q: np.ndarray, frame: str | int) -> np.ndarray:
        """Jacobian of ``frame`` at ``q``, shape (6, nq): rows ``[v; ω]`` of the frame's origin.

        LOCAL_WORLD_ALIGNED: the linear velocity [m/s] of the frame origin and the angular
        velocity [rad/s], both expressed in world axes.
        """
        fid = frame if isinstance(frame, int) else self.frame_id(frame)
        q = self.check_configuration(q)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        jacobian = pin.getFrameJacobian(
            self.model, self.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        rotation = self.base.rotation
        out = np.empty_like(jacobian)
        out[:3] = rotation @ jacobian[:3]
        out[3:] = rotation @ jacobian[3:]
        return out

    def random_configuration(self, rng: np.random.Generator, shrink: float = 0.0) -> np.ndarray:
        """A uniform configuration inside the limits, ``shrink`` [rad]/[m] away from each limit."""
        return rng.uniform(self.q_lower + shrink, self.q_upper - shrink)


def load_robot(
    urdf: str | os.PathLike[str] | None = None,
    *,
    allowed_dir: str | os.PathLike[str] | None = None,
    locked_joints: Sequence[str] = (),
    locked_values: Sequence[float] | None = None,
) -> RobotModel:
    """Load a fixed-base robot from a URDF file (``None``: the bundled LWR4+ with a spatula).

    * ``allowed_dir``: when given, ``urdf`` must resolve to a file inside it (symlinks resolved);
      anything else is refused — the service passes its robot directory here.
    * ``locked_joints``: joints to freeze (e.g. a gripper's fingers), at ``locked_values``
      ([rad] / [m], one per locked joint; default: the joint's neutral value clipped to its
      limits).

    Only revolute and prismatic joints with finite limits are supported (nq == nv); a continuous,
    planar or floating joint is refused with an error naming it (lock it or bound it in the URDF).
    A missing file, a directory, and a file that is not XML with a ``<robot>`` root (with the
    line and column of the XML error) are refused before the URDF parser sees them.
    """
    path = bundled_urdf_path() if urdf is None else Path(urdf)
    if allowed_dir is not None and urdf is not None:
        root = Path(allowed_dir).resolve()
        resolved = path.resolve()
        if not resolved.is_relative_to(root):
            raise RobotModelError(
                f"robot file {str(path)!r} is outside the allowed directory {str(root)!r}",
                path=str(path),
                allowed_dir=str(root),
            )
    if path.is_dir():
        raise RobotModelError(
            f"robot file {str(path)!r} is a directory, not a URDF file", path=str(path)
        )
    if not path.is_file():
        problem = "is not a regular file" if path.exists() else "does not exist"
        raise RobotModelError(f"robot file {str(path)!r} {problem}", path=str(path))
    check_urdf_xml(path)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as error:
        raise RobotModelError(
            f"cannot read robot file {str(path)!r}: {error}", path=str(path)
        ) from None
    geometry = collision_geometry(model, path)
    if locked_joints:
        model, geometry = lock_joints(
            model, geometry, tuple(locked_joints), locked_values, str(path)
        )
    check_joints(model, str(path))
    return RobotModel(model, model.name, str(path), geometry=geometry)


def load_panda() -> RobotModel:
    """The Franka Panda of the installed example-robot-data wheel, its fingers locked open."""
    return load_robot(example_robot_data_urdf("panda"), locked_joints=PANDA_FINGER_JOINTS)
