"""Reading a URDF for :func:`~.robot_model.load_robot`: the XML check before Pinocchio, the
collision geometry (coal shapes), locking joints and the checks on the joints that remain."""

from __future__ import annotations

import importlib.metadata
from collections.abc import Sequence
from pathlib import Path
from xml.etree import ElementTree
from xml.parsers import expat

import numpy as np
import pinocchio as pin
from symbolink.core import UnknownNameError

from .errors import RobotModelError


def check_urdf_xml(path: Path) -> None:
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
    _check_numbers(root, path)


#: The numeric attributes urdfdom reads, by element, and how many numbers each holds.
_NUMBERS = {
    "origin": {"xyz": 3, "rpy": 3},
    "limit": {"lower": 1, "upper": 1, "velocity": 1, "effort": 1},
    "box": {"size": 3},
    "cylinder": {"radius": 1, "length": 1},
    "sphere": {"radius": 1},
    "mesh": {"scale": 3},
    "axis": {"xyz": 3},
}


def _check_numbers(root: ElementTree.Element, path: Path) -> None:
    """Every number urdfdom reads is finite: urdfdom refuses a ``nan`` in a joint with a
    message naming neither joint nor attribute, and drops a ``<collision>`` holding one (the
    link then has no collision shape at all), writing both to the process' stderr."""
    for owner in root:
        kind = owner.tag.rpartition("}")[2]
        for element in owner.iter():
            tag = element.tag.rpartition("}")[2]
            for attribute, count in _NUMBERS.get(tag, {}).items():
                text = element.get(attribute)
                if text is None:
                    continue
                try:
                    values = [float(v) for v in text.split()]
                except ValueError:
                    values = []
                if len(values) != count or not all(np.isfinite(values)):
                    raise RobotModelError(
                        f"cannot read robot file {str(path)!r}: {kind} "
                        f"{owner.get('name')!r}: <{tag} {attribute}={text!r}> must be "
                        f"{'one finite number' if count == 1 else f'{count} finite numbers'}",
                        path=str(path),
                        element=tag,
                        attribute=attribute,
                    )


def collision_geometry(model: pin.Model, path: Path) -> pin.GeometryModel:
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


def lock_joints(
    model: pin.Model,
    geometry: pin.GeometryModel,
    names: tuple[str, ...],
    values: Sequence[float] | None,
    source: str,
) -> tuple[pin.Model, pin.GeometryModel]:
    """``model`` and ``geometry`` with the joints ``names`` frozen at ``values`` (default: the
    neutral value clipped to the limits); ``source`` names the file in errors."""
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


def check_joints(model: pin.Model, source: str) -> None:
    """Refuse a model with joints other than bounded revolute/prismatic ones, or none."""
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
