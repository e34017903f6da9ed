"""Hard axis ranges: a plan's ``(hard ...)`` position ranges as inequalities of the QP mode.

For a weighted axis marked hard (:attr:`symbolink.core.LinkageConstraint.hard`) with value y
(angles unwrapped towards the range, as Eq. 2 measures them), allowed range ``[lo, hi]`` and
task-Jacobian row ``J_y`` (dy/dq), the QP mode adds, for each finite end::

    J_y q̇ <= γ (hi − y) / dt        (y <= hi)          J_y q̇ <= 0   (y > hi)
   −J_y q̇ <= γ (y − lo) / dt        (y >= lo)         −J_y q̇ <= 0   (y < lo)

so that the linearised next value ``y + J_y q̇ dt`` stays inside and approaches an end by at
most the fraction γ of what is left; an axis already outside may not move further out (Eq. 2
brings it back). They are hard like the joint bounds and collision dampers: every level of the
lexicographic QP satisfies them, and if none can, the cycle falls back and is reported
(:class:`~.safe_command.SafeCommand`). The dead-zone (DLS) mode treats every range as the paper
does, as a soft task.
"""

from __future__ import annotations

import numpy as np

from .chain_rows import ChainRows
from .step_setup import ChainSlot

#: γ: the fraction of the distance to a hard range's end that one cycle may cover.
HARD_RANGE_GAIN = 0.5


class HardRanges:
    """The hard axes of a step's chains, and their rows ``G q̇ <= h`` at each cycle."""

    def __init__(self, chains: tuple[ChainSlot, ...], dt: float) -> None:
        self._chains = [
            (c, np.flatnonzero(c.constraint.hard)) for c in chains if c.constraint.hard.any()
        ]
        self._scale = HARD_RANGE_GAIN / dt

    def __bool__(self) -> bool:
        return bool(self._chains)

    def rows(self, rows: ChainRows) -> tuple[np.ndarray, np.ndarray]:
        """``(G (k, nq), h (k,) [m/s or rad/s])`` at the configuration ``rows`` last evaluated."""
        rows.fill_arrays()
        matrix, limits = [], []
        for chain, axes in self._chains:
            spec = chain.task.spec
            measured = spec.measure(rows.values[chain.rows])
            jacobian = rows.jacobian[chain.rows]
            for i in axes.tolist():
                y, lo, hi = float(measured[i]), float(spec.lo[i]), float(spec.hi[i])
                if np.isfinite(hi):
                    matrix.append(jacobian[i])
                    limits.append(self._scale * (hi - y) if y <= hi else 0.0)
                if np.isfinite(lo):
                    matrix.append(-jacobian[i])
                    limits.append(self._scale * (y - lo) if y >= lo else 0.0)
        if not matrix:
            return np.zeros((0, rows.nq)), np.zeros(0)
        return np.array(matrix), np.array(limits)
