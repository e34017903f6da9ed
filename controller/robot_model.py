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
from xml.etree import ElementTree
from xml.parsers import expat

import numpy as np
import pinocchio as pin
from symbolink.core import UnknownNameError

from .errors import RobotModelError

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
    _check_urdf_xml(path)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as error:
        raise RobotModelError(
            f"cannot read robot file {str(path)!r}: {error}", path=str(path)
        ) from None
    geometry = _collision_geometry(model, path)
    if locked_joints:
        model, geometry = _lock_joints(
            model, geometry, tuple(locked_joints), locked_values, str(path)
        )
    _check_joints(model, str(path))
    return RobotModel(model, model.name, str(path), geometry=geometry)


def _collision_geometry(model: pin.Model, path: Path) -> pin.GeometryModel:
    """The URDF's ``<collision>`` shapes; meshes are looked up next to the file and in the
    installed example-robot-data share directory (``package://`` URIs), and replaced by their
    convex hulls (conservative, and coal's distance on convex shapes is exact and fast)."""
    package_dirs = [str(path.parent)]
    try:
        share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix")
        package_dirs.append(str(Path(str(share)) / "share"))
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - a dependency
        pass
    try:
        geometry = pin.buildGeomFromUrdf(
            model, str(path), pin.GeometryType.COLLISION, package_dirs=package_dirs
        )
    except (RuntimeError, ValueError) as error:
        raise RobotModelError(
            f"cannot read the collision geometry of {str(path)!r}: {error}", path=str(path)
        ) from None
    for item in geometry.geometryObjects:
        mesh = item.geometry
        if hasattr(mesh, "buildConvexHull"):
            mesh.buildConvexHull(True, "Qt")
            item.geometry = mesh.convex
    return geometry


def _check_urdf_xml(path: Path) -> None:
    """Refuse a file that is not well-formed XML with a ``<robot>`` root, before Pinocchio.

    urdfdom (inside :func:`pinocchio.buildModelFromUrdf`) writes its own XML errors to the
    process' stderr; checking first gives one message naming the file, line and column.
    The standard library's expat parser does not fetch external entities.
    """
    try:
        data = path.read_bytes()
    except OSError as error:
        raise RobotModelError(
            f"cannot read robot file {str(path)!r}: {error.strerror or error}", path=str(path)
        ) from None
    if not data.strip():
        raise RobotModelError(
            f"cannot read robot file {str(path)!r}: the file is empty (a URDF is an XML file "
            "with a <robot> root element)",
            path=str(path),
        )
    try:
        root = ElementTree.fromstring(data)
    except ElementTree.ParseError as error:
        line, column = error.position  # expat's column counts from 0
        raise RobotModelError(
            f"cannot read robot file {str(path)!r}: not well-formed XML at line {line}, column "
            f"{column + 1}: {expat.ErrorString(error.code)} (a URDF is an XML file with a "
            "<robot> root element)",
            path=str(path),
            line=line,
            column=column + 1,
        ) from None
    if root.tag.rpartition("}")[2] != "robot":  # a default namespace is harmless
        raise RobotModelError(
            f"cannot read robot file {str(path)!r}: the XML root element is <{root.tag}>, not "
            "<robot>; a URDF describes one robot in a <robot name=...> element",
            path=str(path),
            root=root.tag,
        )


def load_panda() -> RobotModel:
    """The Franka Panda of the installed example-robot-data wheel, its fingers locked open."""
    return load_robot(example_robot_data_urdf("panda"), locked_joints=PANDA_FINGER_JOINTS)


def _lock_joints(
    model: pin.Model,
    geometry: pin.GeometryModel,
    names: tuple[str, ...],
    values: Sequence[float] | None,
    source: str,
) -> tuple[pin.Model, pin.GeometryModel]:
    known = [n for n in model.names[1:]]
    ids = []
    for name in names:
        if not model.existJointName(name):
            raise RobotModelError(
                UnknownNameError("joint", name, known).message, path=source, joint=name
            )
        ids.append(model.getJointId(name))
    if values is not None and len(values) != len(names):
        raise RobotModelError(
            f"locked_values has {len(values)} values for {len(names)} locked joints"
        )
    reference = np.clip(pin.neutral(model), model.lowerPositionLimit, model.upperPositionLimit)
    for k, jid in enumerate(ids):
        joint = model.joints[jid]
        if joint.nq != 1:
            raise RobotModelError(f"cannot lock multi-dimensional joint {model.names[jid]!r}")
        if values is not None:
            reference[joint.idx_q] = float(values[k])
    return pin.buildReducedModel(model, geometry, ids, reference)


def _check_joints(model: pin.Model, source: str) -> None:
    if model.nq != model.nv:
        bad = [
            model.names[j]
            for j in range(1, model.njoints)
            if model.joints[j].nq != model.joints[j].nv
        ]
        raise RobotModelError(
            f"robot file {source!r} has joints whose configuration is not one number per degree "
            f"of freedom ({', '.join(bad)}: continuous, planar or floating); only revolute and "
            "prismatic joints with limits are supported — bound them in the URDF or lock them",
            path=source,
            joints=bad,
        )
    if model.nq == 0:
        raise RobotModelError(f"robot file {source!r} has no movable joint", path=source)
    lower = np.asarray(model.lowerPositionLimit)
    upper = np.asarray(model.upperPositionLimit)
    velocity = np.asarray(model.velocityLimit)
    names = model.names[1:]
    for i in range(model.nq):
        if not (np.isfinite(lower[i]) and np.isfinite(upper[i]) and lower[i] < upper[i]):
            raise RobotModelError(
                f"joint {names[i]!r} of {source!r} has no valid position limits "
                f"([{lower[i]}, {upper[i]}]); give it a <limit lower=... upper=...>",
                path=source,
                joint=names[i],
            )
        if not (np.isfinite(velocity[i]) and velocity[i] > 0):
            raise RobotModelError(
                f"joint {names[i]!r} of {source!r} has no positive velocity limit "
                f"({velocity[i]}); give it a <limit velocity=...>",
                path=source,
                joint=names[i],
            )
