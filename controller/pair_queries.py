"""coal's distances of some of a step's checked pairs, in as few calls into Pinocchio as pays.

:class:`PairQueries` computes the distances [m] of the pairs the dampers' broad phase flags
(:mod:`.dampers`): a few by one ``computeDistance`` call each; from :data:`BATCHED_QUERIES`
pairs on (the first cycles after a jump of the configuration flag dozens) by one
``computeDistances`` call on a collision map of just those pairs
(``GeometryData.setActiveCollisionPairs``): the same coal queries on the same pairs in the same
order — so the same distances and the same GJK warm starts (coal starts each pair's query from
its previous one) — without a Python round trip per pair (~0.6 µs a pair less, for about 1 µs
of mask). It also keeps each pair's coal result as a live view: indexing Pinocchio's result
vector anew costs about 0.5 µs a pair; and, once verified on the first measurement of every
pair, one flat view of the whole result vector (:mod:`.result_views`), from which compiled
loops copy the batch's distances and the dampers' witness points.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .damper_kernel import pair_map
from .result_views import result_view, take_distances, take_witnesses

#: From this many pairs on, :meth:`PairQueries.some` computes them in one call.
BATCHED_QUERIES = 4


class PairQueries:
    """The pair distances of ``geometry`` (a ``GeometryModel`` with its collision pairs) into
    its ``geometry_data``."""

    def __init__(self, geometry: pin.GeometryModel, geometry_data: pin.GeometryData) -> None:
        self._geometry, self._geometry_data = geometry, geometry_data
        #: each pair's coal result (``DistanceResult``: distance, normal, witness points)
        self.results = list(geometry_data.distanceResults)
        pairs = geometry.collisionPairs
        #: each pair's two geometries, this cycle's collision map, the map of every pair
        self._ends = np.array([(c.first, c.second) for c in pairs], dtype=np.intp).reshape(-1, 2)
        ngeoms = geometry.ngeoms
        self._map = np.zeros((ngeoms, ngeoms), dtype=bool)
        self._every = np.zeros((ngeoms, ngeoms), dtype=bool)
        pair_map(np.arange(len(pairs)), self._ends, self._every)
        self._masked = False  # whether the data's active pairs are a batch's, not every pair
        #: :func:`.result_views.result_view` of :attr:`results` (None: not verified, or the
        #: bindings' layout differs) and its stride [doubles]
        self.view: np.ndarray | None = None
        self.stride = 0
        self._viewed = False  # whether the view has been tried (on the first measurement)

    def all(self) -> np.ndarray:
        """Every pair's signed distance [m] (geometry placements already updated)."""
        if self._masked:
            self._geometry_data.setActiveCollisionPairs(self._geometry, self._every, True)
            self._masked = False
        pin.computeDistances(self._geometry, self._geometry_data)
        if not self._viewed:  # every result now holds a measurement: verify the view on it
            self._viewed = True
            found = result_view(self.results)
            if found is not None:
                self.view, self.stride = found
        return np.array([r.min_distance for r in self.results])

    def some(self, pairs: np.ndarray, distances: np.ndarray) -> None:
        """The signed distances [m] of ``pairs`` (indices, ascending) into ``distances`` (every
        pair's; geometry placements already updated)."""
        geometry, geometry_data = self._geometry, self._geometry_data
        if pairs.shape[0] >= BATCHED_QUERIES:
            pair_map(pairs, self._ends, self._map)
            geometry_data.setActiveCollisionPairs(geometry, self._map, True)
            self._masked = True
            pin.computeDistances(geometry, geometry_data)
            if self.view is not None:
                take_distances(self.view, self.stride, pairs, distances)
                return
            results = self.results
            for i in pairs.tolist():
                distances[i] = results[i].min_distance
            return
        compute = pin.computeDistance
        for i in pairs.tolist():
            distances[i] = compute(geometry, geometry_data, i).min_distance

    def witnesses(
        self, pairs: np.ndarray, static_second: np.ndarray, normals: np.ndarray, points: np.ndarray
    ) -> None:
        """The normal n (shape 1 to 2) of each of ``pairs`` (indices) into row r of ``normals``
        (rows, 3), its witness points p₁, p₂ [m] into rows 2r, 2r + 1 of ``points`` (p₂ only
        where ``static_second`` is False: shape 2 moves), from this cycle's results."""
        if self.view is not None:  # the same doubles, copied by one compiled loop
            take_witnesses(self.view, self.stride, pairs, static_second, normals, points)
            return
        results = self.results
        for row, index in enumerate(pairs.tolist()):
            result = results[index]
            normals[row] = result.normal
            points[2 * row] = result.getNearestPoint1()
            if not static_second[index]:  # a scene object's witness point moves with no joint
                points[2 * row + 1] = result.getNearestPoint2()
