"""Per cycle: coal's distances of the checked pairs, their velocity dampers, and what a step saw.

See :mod:`.collision` for the pairs and the damper's form. Distances are signed [m] (negative:
penetration depth); the damper rows are ``G q̇ <= h`` with ``G`` (k, nq) [m/rad] and ``h`` (k,)
[m/s], one row per pair closer than the influence distance.

Which pairs are measured each cycle (a conservative broad phase): no point of the robot moves
further than ``Σ_j L_j |Δq_j|`` when the joints move by ``Δq``, with ``L_j`` [m] a bound on
the distance from joint j to any collision shape it carries (segment lengths + the shape's
offset and bounding radius, configuration-independent). A pair measured at distance ``d`` is
measured again only once twice the accumulated motion bound reaches ``d − d_i``; until then it
cannot be inside that activation distance. Pairs inside d_i are measured every cycle, so every
damper acts on a fresh distance and every penetration is seen; a pair farther away keeps its
last measured value. Damper rows are set up for every pair within ``d_i + step_reach``, the
largest approach possible in one cycle at the velocity limits (``2 Σ_j L_j v_max,j dt``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .collision import PENETRATION_TOLERANCE, CollisionModel, Penetration

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class CollisionDampers:
    """Distances and damper rows of a :class:`CollisionModel` on a Pinocchio model."""

    def __init__(self, collisions: CollisionModel, model: pin.Model, dt: float = 0.005) -> None:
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
        self._reach = _reach(model, collisions.geometry)
        #: [m] the largest approach of two shapes in one cycle of ``dt`` [s] at the velocity
        #: limits; a damper row is set up for every pair closer than d_i plus this, so that no
        #: pair can pass from outside the rows into a penetration between two cycles
        self.step_reach = 2.0 * float(self._reach @ np.asarray(model.velocityLimit)) * dt
        self._activation = self._influence + self.step_reach
        self._last_q: np.ndarray | None = None
        self._moved = np.zeros(self.size)  # 2 × motion bound [m] since each pair's measurement
        self._slack = np.zeros(self.size)  # d − d_i [m] at that measurement
        #: how many pair distances were computed (the broad phase's work), for tests and benches
        self.queries = 0
        self._trial_data = model.createData()  # the look-ahead of safe_fraction
        self._trial_geometry = pin.GeometryData(collisions.geometry)

    def measure(self, data: pin.Data, q: np.ndarray | None = None) -> np.ndarray:
        """Every pair's signed distance [m] at the joint placements in ``data`` (``oMi`` set).

        With ``q`` [rad] (the configuration of ``data``), only the pairs the broad phase flags
        are computed (module docstring); without it, all of them.
        """
        if not self.size:
            return self.distances
        pin.updateGeometryPlacements(self._model, data, self._geometry, self._geometry_data)
        if q is None or self._last_q is None:
            pin.computeDistances(self._geometry, self._geometry_data)
            self.distances = np.array([r.min_distance for r in self._results])
            self._moved[:] = 0.0
            self.queries += self.size
        else:
            self._moved += 2.0 * float(self._reach @ np.abs(q - self._last_q))
            due = np.flatnonzero(self._moved >= self._slack)
            if due.size:
                geometry, geometry_data = self._geometry, self._geometry_data
                self.distances[due] = [
                    pin.computeDistance(geometry, geometry_data, i).min_distance
                    for i in due.tolist()
                ]
                self._moved[due] = 0.0
                self.queries += due.size
        self._slack = self.distances - self._activation
        self._last_q = None if q is None else np.array(q, dtype=float)
        return self.distances

    @property
    def active_count(self) -> int:
        """How many pairs are within d_i + :attr:`step_reach`."""
        return int((self.distances < self._activation).sum())

    @property
    def active(self) -> bool:
        """Whether some pair is within d_i + :attr:`step_reach` (its damper row is set up)."""
        return bool(self.size) and bool((self.distances < self._activation).any())

    def safe_fraction(self, q: np.ndarray, qdot: np.ndarray, dt: float) -> float:
        """The largest α of 1, ½, ¼, …, 1/16 (else 0) such that after ``q + α q̇ dt`` every pair
        the command can reach keeps ``d' >= min(d, d_s) − 1e-6`` [m], measured by coal at that
        configuration (the damper rows are linear; near a shape's edge or at full speed the
        true distance can drop faster than they predict). Scaling q̇ keeps every bound."""
        # only a pair closer to its floor than the command's rigorous one-cycle approach bound
        # (|Δp| <= Σ_j L_j |Δq_j|, chords included) can end below it
        floor = np.minimum(self.distances, self._safety) - PENETRATION_TOLERANCE
        reach = self.approach_bound(qdot) * dt
        near = np.flatnonzero(self.distances - floor <= reach)
        if not near.size:
            return 1.0
        floor = floor[near]
        model, data = self._model, self._trial_data
        geometry, trial = self._geometry, self._trial_geometry
        alpha = 1.0
        for _ in range(5):
            pin.forwardKinematics(model, data, q + (alpha * dt) * qdot)
            pin.updateGeometryPlacements(model, data, geometry, trial)
            after = [pin.computeDistance(geometry, trial, i).min_distance for i in near.tolist()]
            self.queries += near.size
            if (np.array(after) >= floor).all():
                return alpha
            alpha *= 0.5
        return 0.0

    def approach_bound(self, qdot: np.ndarray) -> float:
        """[m/s] no two shapes approach faster than this under the joint velocity ``qdot``."""
        return 2.0 * float(self._reach @ np.abs(qdot))

    def rows(self, data: pin.Data, approach: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(G, h)`` of the dampers of the pairs within d_i + :attr:`step_reach` (see
        :mod:`.collision`; beyond d_i a row allows more than ξ and binds only a pair that could
        otherwise jump inside); needs the joint Jacobians in ``data``.

        ``approach`` [m/s] (:meth:`approach_bound` of a command): only the rows that command
        could violate (``h < approach``); the others hold whatever it does.
        """
        active = np.flatnonzero(self.distances < self._activation)
        limits = self._gain * (self.distances[active] - self._safety[active]) / self._span[active]
        if approach is not None:
            binding = limits < approach
            active, limits = active[binding], limits[binding]
        nq = self._model.nv
        rows = np.zeros((active.size, nq))
        for row, index in enumerate(active.tolist()):
            result = self._results[index]
            first, second = self.collisions.joints[index]
            normal = np.asarray(result.normal)
            jacobian = self._point_jacobian(data, first, result.getNearestPoint1())
            jacobian -= self._point_jacobian(data, second, result.getNearestPoint2())
            rows[row] = normal @ jacobian
        return rows, limits

    def _point_jacobian(self, data: pin.Data, joint: int, point: np.ndarray) -> np.ndarray:
        """Jacobian (3, nq) [m/rad] of a point [m] fixed to ``joint`` (base frame axes)."""
        if joint == 0:
            return np.zeros((3, self._model.nv))
        jacobian = pin.getJointJacobian(self._model, data, joint, _LWA)
        lever = np.asarray(point) - data.oMi[joint].translation
        return jacobian[:3] - _skew(lever) @ jacobian[3:]


def _reach(model: pin.Model, geometry: pin.GeometryModel) -> np.ndarray:
    """``L_j`` [m] per joint velocity index: a bound on how far any robot shape lies from
    joint j's axis (prismatic joints: 1 + that, for the translation itself)."""
    reach = np.zeros(model.nv)
    for item in geometry.geometryObjects:
        joint = item.parentJoint
        if joint == 0:
            continue
        shape = item.geometry
        shape.computeLocalAABB()
        span = float(np.linalg.norm(item.placement.translation)) + float(shape.aabb_radius)
        while joint > 0:  # up the chain: the shape is within span of this joint's origin
            index = model.joints[joint].idx_v
            reach[index] = max(reach[index], span)
            span += float(np.linalg.norm(model.jointPlacements[joint].translation))
            joint = model.parents[joint]
    prismatic = np.zeros(model.nv, dtype=bool)
    for joint in range(1, model.njoints):
        if model.joints[joint].shortname().startswith("JointModelP"):  # PX, PY, PZ, Prismatic…
            prismatic[model.joints[joint].idx_v] = True
    return np.where(prismatic, reach + 1.0, reach)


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
