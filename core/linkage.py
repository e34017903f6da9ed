"""The 6-DOF virtual linkages (the paper's two, and a spherical one) and their axes' names."""

from __future__ import annotations

from enum import StrEnum


class Linkage(StrEnum):
    """Which chain is spanned between object frame O and tool frame T (SPEC §5).

    * ``cylindrical`` for objects with a rotational symmetry axis: ``angle`` [rad] about O's z,
      ``distance`` [m] radially from that axis, ``height`` [m] along it, then ``roll pitch yaw``.
    * ``cartesian`` otherwise: ``x y z`` [m] in O, then ``roll pitch yaw`` [rad].
    * ``spherical``: ``azimuth`` [rad] about O's z, ``distance`` [m] from O's origin,
      ``elevation`` [rad] above O's x–y plane, then ``roll pitch yaw``.

    The orientation convention of ``roll pitch yaw`` is documented in
    ``symbolink.controller.linkage`` (it is the controller's math); symbolically, ``pitch`` is the
    heading about the object's z axis (0 = the tool points at the object's axis), ``roll`` tilts
    the tool's pointing axis up or down and ``yaw`` turns the tool about its pointing axis
    (roll = yaw = 0: blade horizontal; a flip turns yaw).
    """

    CYLINDRICAL = "cylindrical"
    CARTESIAN = "cartesian"
    SPHERICAL = "spherical"

    @property
    def axes(self) -> tuple[str, str, str, str, str, str]:
        return _AXES[self]


_AXES = {
    Linkage.CYLINDRICAL: ("angle", "distance", "height", "roll", "pitch", "yaw"),
    Linkage.CARTESIAN: ("x", "y", "z", "roll", "pitch", "yaw"),
    Linkage.SPHERICAL: ("azimuth", "distance", "elevation", "roll", "pitch", "yaw"),
}

#: Axes measured in metres (the rest are in radians).
LINEAR_AXES = frozenset({"distance", "height", "x", "y", "z"})
