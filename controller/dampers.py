"""Per cycle: coal's distances of the checked pairs, their velocity dampers, and what a step saw.

See :mod:`.collision` for the pairs and the damper's form. Distances are signed [m] (negative:
penetration depth); the damper rows are ``G q̇ <= h`` with ``G`` (k, nq) [m/rad] and ``h`` (k,)
[m/s], one row per pair closer than the influence distance.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .collision import PENETRATION_TOLERANCE, CollisionModel, Penetration

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class CollisionDampers:
    """Distances and damper rows of a :class:`CollisionModel` on a Pinocchio model."""

    def __init__(self, collisions: CollisionModel, model: pin.Model) -> None:
        self.collisions = collisions
        self._model = model
        self._geometry = collisions.geometry
        self._geometry_data = pin.GeometryData(collisions.geometry)
        self._results = self._geometry_data.distanceResults
        parameters = collisions.parameters
        self._influence = parameters.influence_distance
        self._gain = parameters.gain
        self._safety = collisions.safety
        self._span = np.maximum(parameters.influence_distance - collisions.safety, 1e-9)
        self.size = len(collisions.pairs)
        #: the signed distances [m] of the last :meth:`measure`, per pair
        self.distances = np.full(self.size, np.inf)

    def measure(self, data: pin.Data) -> np.ndarray:
        """Every pair's signed distance [m] at the joint placements in ``data`` (``oMi`` set)."""
        if self.size:
            pin.updateGeometryPlacements(self._model, data, self._geometry, self._geometry_data)
            pin.computeDistances(self._geometry, self._geometry_data)
            self.distances = np.array([r.min_distance for r in self._results])
        return self.distances

    @property
    def active(self) -> bool:
        """Whether some pair is inside its influence distance (its damper acts)."""
        return bool(self.size) and bool((self.distances < self._influence).any())

    def rows(self, data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
        """``(G, h)`` of the dampers of the pairs within the influence distance (see
        :mod:`.collision`); needs the joint Jacobians in ``data`` (``computeJointJacobians``)."""
        active = np.flatnonzero(self.distances < self._influence)
        nq = self._model.nv
        rows = np.zeros((active.size, nq))
        for row, index in enumerate(active.tolist()):
            result = self._results[index]
            first, second = self.collisions.joints[index]
            normal = np.asarray(result.normal)
            jacobian = self._point_jacobian(data, first, result.getNearestPoint1())
            jacobian -= self._point_jacobian(data, second, result.getNearestPoint2())
            rows[row] = normal @ jacobian
        distances = self.distances[active]
        safety = self._safety[active]
        limits = self._gain * (distances - safety) / self._span[active]
        return rows, limits

    def _point_jacobian(self, data: pin.Data, joint: int, point: np.ndarray) -> np.ndarray:
        """Jacobian (3, nq) [m/rad] of a point [m] fixed to ``joint`` (base frame axes)."""
        if joint == 0:
            return np.zeros((3, self._model.nv))
        jacobian = pin.getJointJacobian(self._model, data, joint, _LWA)
        lever = np.asarray(point) - data.oMi[joint].translation
        return jacobian[:3] - _skew(lever) @ jacobian[3:]


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class DistanceRecord:
    """What a step saw: the smallest distance [m] per pair and every penetration (one entry
    per pair and entry into the other shape, with its deepest depth)."""

    def __init__(self, collisions: CollisionModel) -> None:
        self.pairs = tuple((p.first, p.second) for p in collisions.pairs)
        self.minimum = np.full(len(self.pairs), np.inf)
        self._inside: dict[int, int] = {}  # pair -> index of its open penetration
        self.penetrations: list[Penetration] = []

    def observe(self, time: float, distances: np.ndarray) -> None:
        """Record the distances [m] of one cycle at ``time`` [s]."""
        if not distances.size:
            return
        np.minimum(self.minimum, distances, out=self.minimum)
        inside = np.flatnonzero(distances < -PENETRATION_TOLERANCE)
        for index in list(self._inside):
            if index not in inside:
                del self._inside[index]
        for index in inside.tolist():
            depth = float(-distances[index])
            open_entry = self._inside.get(index)
            if open_entry is None:
                self._inside[index] = len(self.penetrations)
                self.penetrations.append(Penetration(self.pairs[index], depth, time))
            elif depth > self.penetrations[open_entry].depth:
                entry = self.penetrations[open_entry]
                self.penetrations[open_entry] = entry._replace(depth=depth)
