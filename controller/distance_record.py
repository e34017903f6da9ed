"""What a step saw of its collision pairs: the smallest distance per pair and every penetration."""

from __future__ import annotations

import numpy as np

from .collision import PENETRATION_TOLERANCE, CollisionModel, Penetration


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
