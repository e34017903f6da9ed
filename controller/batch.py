"""All chains of a step in one pass: stacked linkage values, task Jacobians and Eq. 2a/2b.

:class:`ChainBatch` is the executor's per-cycle kernel. It does the arithmetic of
:meth:`symbolink.controller.task.ChainTask.evaluate` (without the force term) for k chains at
once, paying numpy's per-call overhead once per cycle rather than once per chain and operation:

* the tool poses relative to the k objects: one (k, 4, 4) product of homogeneous matrices;
* each chain's six values and the nonzero entries of its 6×6 linkage Jacobian ``L``: the scalar
  kernel of the chain's linkage kind (:mod:`symbolink.controller.linkages`), the one the
  reference functions use;
* the relative Jacobians ``blockdiag(R_Oᵀ, R_Oᵀ) · J_T`` of all chains: one (6k, nq) product;
* Eq. 2a/2b and the completion test on the *important* axes only (importance ≠ 0; the others
  have velocity 0 and weight 0 and are always satisfied), in plain float arithmetic;
* the weighted task rows ``A = W L · J_rel`` and targets ``b = W ẏ`` of the important axes: one
  (r, 6k) × (6k, nq) product. Rows of weight 0 are exact zeros there, which changes neither the
  damped solution nor the null-space projector (:func:`symbolink.controller.solver.solve_rows`).

The full per-row arrays of a :class:`~symbolink.controller.task.ChainState` (values, the
(6k, nq) task Jacobian, velocity, weights, satisfied) are written only on request, by
:meth:`ChainBatch.fill_values` and :meth:`ChainBatch.fill`.

Units: positions [m], angles [rad], velocities [m/s] / [rad/s], Jacobian rows [m/rad] or
[rad/rad].
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .batch_kernel import batch_command, batch_rows, chain_rows, relative_jacobian
from .linkages import kernel
from .linkages.compiled import CODES, compiled
from .range_control import range_spec
from .task import ChainTask

_PI = math.pi


def _axis_parameters(task: ChainTask, i: int) -> tuple:
    """Axis ``i``'s Eq. 2a/2b terms as floats: lower, upper, inverse margin, point range,
    wraps, wrap reference + π, gain, importance, and the completion interval's ends."""
    spec = task.spec
    tolerance = float(task.completion_tolerance[i])  # per axis: the rule's precision or default
    return (
        float(spec.lower[i]),
        float(spec.upper[i]),
        float(spec._inverse_margin[i]),
        bool(spec._point[i]),
        bool(spec._wrap_mask[i]),
        float(spec._wrap_reference[i]) + _PI,
        float(task.gain[i]),
        float(task.importance[i]),
        float(spec.lo[i] - tolerance),
        float(spec.hi[i] + tolerance),
    )


class ChainBatch:
    """k chain tasks with fixed object frames, evaluated together (see the module docstring).

    ``tasks`` the chains' :class:`ChainTask`; ``object_poses`` their objects' ``(R, p [m])`` in
    the frame the tool poses are given in; ``slots`` the index of each chain's tool frame in the
    lists passed to :meth:`evaluate`; ``nq`` the number of joints.
    """

    def __init__(
        self,
        tasks: Sequence[ChainTask],
        object_poses: Sequence[tuple[np.ndarray, np.ndarray]],
        slots: Sequence[int],
        nq: int,
    ) -> None:
        k = len(tasks)
        self.size = k
        self.nq = nq
        kernels = [kernel(t.linkage) for t in tasks]  # one per linkage kind (an error if none)
        self._pose_terms = tuple(k.pose_terms for k in kernels)
        #: every kind has a branch in the compiled chain_terms: one call for all chains
        self._compiled = all(compiled(t.linkage) for t in tasks)
        self._codes = np.array([CODES.get(t.linkage, -1) for t in tasks], dtype=np.intp)
        entries = {t.linkage: k.entries for t, k in zip(tasks, kernels, strict=True)}
        self._slots = np.array(slots, dtype=np.intp)
        self._set_object_frames(object_poses)
        starts = self._set_term_layout(tasks, entries)
        self._starts = np.array(starts, dtype=np.intp)
        self._set_axes(tasks, entries, starts)
        r = len(self._axes)
        # the last evaluation (the compiled path writes into these arrays each cycle)
        self._terms = np.zeros(self._term_count)
        self._relative_jacobian = np.zeros((6 * k, nq))
        self.weights = np.zeros(r)
        self.complete = True
        #: the weighted rows ``W J`` (r, nq) and targets ``W ẏ`` (r,) of the important axes
        self.rows = np.zeros((r, nq))
        self.targets = np.zeros(r)
        #: batch_command's arguments after q: the layout and the arrays it writes
        self._layout = (
            self._inverse_rows, self._slots, self._codes, self._starts, self._terms,
            self._block, self._relative_jacobian, self._axes, self._sources, self.weights,
            self.targets, self.rows,
        )  # fmt: skip

    def _set_object_frames(self, object_poses: Sequence[tuple[np.ndarray, np.ndarray]]) -> None:
        """Inverse object poses (object <- frame) and rotation blocks blockdiag(R_Oᵀ, R_Oᵀ)."""
        k = self.size
        self._inverse = np.zeros((k, 4, 4))
        block = np.zeros((k, 6, 6))
        for c, (rotation, position) in enumerate(object_poses):
            rotation_t = np.asarray(rotation, dtype=float).T
            self._inverse[c, :3, :3] = rotation_t
            self._inverse[c, :3, 3] = -rotation_t @ np.asarray(position, dtype=float)
            self._inverse[c, 3, 3] = 1.0
            block[c, :3, :3] = rotation_t
            block[c, 3:, 3:] = rotation_t
        self._inverse_rows = np.ascontiguousarray(self._inverse[:, :3, :])  # (k, 3, 4)
        self._block = block
        self._block_rows = block.reshape(6 * k, 6)

    def _set_term_layout(
        self, tasks: Sequence[ChainTask], entries: dict[object, tuple[int, ...]]
    ) -> list[int]:
        """Where each chain's terms (six values, then Jacobian entries) start in the cycle's
        list of terms; also the index maps that write values and ``L`` entries from it."""
        k = self.size
        starts, start = [], 0
        for task in tasks:
            starts.append(start)
            start += 6 + len(entries[task.linkage])
        self._term_count = start
        self._value_terms = np.array(
            [starts[c] + i for c in range(k) for i in range(6)], dtype=np.intp
        )
        self._entry_terms = np.array(
            [
                starts[c] + 6 + e
                for c, t in enumerate(tasks)
                for e in range(len(entries[t.linkage]))
            ],
            dtype=np.intp,
        )
        self._entry_index = np.array(
            [36 * c + i for c, t in enumerate(tasks) for i in entries[t.linkage]],
            dtype=np.intp,
        )
        self._linkage = np.zeros((k, 6, 6))
        self._linkage_flat = self._linkage.reshape(-1)
        return starts

    def _set_axes(
        self,
        tasks: Sequence[ChainTask],
        entries: dict[object, tuple[int, ...]],
        starts: list[int],
    ) -> None:
        """Eq. 2a/2b parameters of the important axes, as plain floats, and their rows of W L."""
        axes = []
        sources = []  # (term position, important axis, J_rel row) per entry of W L
        for c, task in enumerate(tasks):
            for i in np.flatnonzero(task.importance).tolist():
                axis = len(axes)
                axes.append((starts[c] + i, *_axis_parameters(task, i)))
                for e, flat in enumerate(entries[task.linkage]):
                    if flat // 6 == i:
                        sources.append((starts[c] + 6 + e, axis, 6 * c + flat % 6))
        #: per important axis its term and Eq. 2a/2b parameters (batch_kernel's columns)
        self._axes = np.array(axes, dtype=float).reshape(len(axes), 11)
        #: per entry of W L: its term, its axis and its row of the stacked J_rel
        self._sources = np.array(sources, dtype=np.intp).reshape(len(sources), 3)
        self.important = np.array(
            [6 * c + i for c, t in enumerate(tasks) for i in range(6) if t.importance[i] != 0.0],
            dtype=np.intp,
        )
        # the same important axes as one RangeSpec (margins already effective), for fill()
        important = [(t, i) for t in tasks for i in range(6) if t.importance[i] != 0.0]
        self._spec = range_spec(
            np.array([t.spec.lo[i] for t, i in important]),
            np.array([t.spec.hi[i] for t, i in important]),
            np.array([t.spec.margin[i] for t, i in important]),
            np.array([t.spec.angular[i] for t, i in important], dtype=bool),
        )
        self._gain = np.array([t.gain[i] for t, i in important])
        self._importance = np.array([t.importance[i] for t, i in important])
        self._satisfied_lo = np.array([a[9] for a in axes])
        self._satisfied_hi = np.array([a[10] for a in axes])

    def evaluate(
        self, tool_poses: Sequence[np.ndarray], tool_jacobians: np.ndarray | Sequence[np.ndarray]
    ) -> None:
        """Evaluate every chain from its tool frame's pose and Jacobian.

        ``tool_poses[s]`` the homogeneous (4, 4) pose of tool frame s ([m]); ``tool_jacobians``
        (slots, 6, nq) their ``LOCAL_WORLD_ALIGNED`` frame Jacobians, in the frame of the object
        poses. Sets :attr:`rows`, :attr:`targets`, :attr:`complete` and :attr:`weights` (the
        same arrays every cycle, overwritten).
        """
        tool_poses = np.asarray(tool_poses, dtype=float)
        tool_jacobians = np.asarray(tool_jacobians, dtype=float)
        if self._compiled:  # the terms, J_rel, Eq. 2a/2b, A and b in one compiled call
            self.complete = batch_rows(
                self._inverse_rows, tool_poses, self._slots, self._codes, self._starts,
                self._terms, self._block, tool_jacobians, self._relative_jacobian, self._axes,
                self._sources, self.weights, self.targets, self.rows,
            )  # fmt: skip
            return
        # a kind without a compiled branch: its kernel chain by chain
        relative = np.matmul(self._inverse_rows, tool_poses[self._slots]).tolist()
        values: tuple[float, ...] = ()
        for pose_terms, (r0, r1, r2) in zip(self._pose_terms, relative, strict=True):
            values += pose_terms(r0[0], r1[0], r2[0], r2[1], r2[2], r0[3], r1[3], r2[3])
        self._terms = np.array(values)
        # J_rel of every chain, then Eq. 2a/2b, A = (W L) J_rel and b = W ẏ (compiled)
        relative_jacobian(self._block, tool_jacobians, self._slots, self._relative_jacobian)
        self.complete = chain_rows(
            self._terms,
            self._axes,
            self._sources,
            self._relative_jacobian,
            self.weights,
            self.targets,
            self.rows,
        )

    @property
    def compiled(self) -> bool:
        """Whether every chain's kind has a branch in the compiled dispatch (one call a cycle)."""
        return self._compiled

    def command(
        self, tool_poses: np.ndarray, tool_jacobians: np.ndarray, q: np.ndarray, solve: tuple
    ) -> np.ndarray:
        """:meth:`evaluate` (compiled kinds only; float arrays (slots, 4, 4) and (slots, 6, nq))
        and the dead-zone solve of the rows in the same compiled call
        (:func:`.batch_kernel.batch_command`; ``solve`` = damping, then
        :func:`.dls_kernel.dls_command`'s terms after ``q``): q̇ [rad/s] at ``q`` [rad]."""
        self.complete, qdot = batch_command(tool_poses, tool_jacobians, q, *self._layout, *solve)
        return qdot

    def fill_values(self, values: np.ndarray) -> None:
        """Write the last evaluation's values (6k,) [m]/[rad] into ``values``."""
        values[:] = self._terms[self._value_terms]

    def fill(
        self,
        values: np.ndarray,
        jacobian: np.ndarray,
        velocity: np.ndarray,
        weights: np.ndarray,
        satisfied: np.ndarray,
    ) -> None:
        """Write the last evaluation's per-row arrays: values (6k,), task Jacobian (6k, nq),
        velocity, weights and satisfied (6k,) (unimportant rows keep 0, 0 and True)."""
        self.fill_values(values)
        self._linkage_flat[self._entry_index] = self._terms[self._entry_terms]
        np.matmul(
            self._linkage,
            self._relative_jacobian.reshape(self.size, 6, self.nq),
            out=jacobian.reshape(self.size, 6, self.nq),
        )
        # Eq. 2 once more, through the reference arithmetic of RangeSpec (equal to the loop's)
        measured = self._spec.measure(values[self.important])
        important = self.important
        velocity[important] = self._spec.velocity(measured, self._gain) * self._importance
        weights[important] = self._spec.weight(measured) * self._importance
        satisfied[important] = (measured >= self._satisfied_lo) & (measured <= self._satisfied_hi)
