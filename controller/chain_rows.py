"""A step's chains as stacked rows: kinematics and evaluation at one configuration.

Every control cycle the robot's kinematics run once (``computeJointJacobians``, then
``getFrameJacobian`` per tool frame, which also places that frame), each chain's tool pose is
expressed in its object's frame (``R_O_T = R_Oᵀ R_T``, ``p_O_T = R_Oᵀ (p_T − p_O)``; objects
are fixed, so the relative Jacobian is the tool's ``LOCAL_WORLD_ALIGNED`` Jacobian rotated into
O) and the chains' six rows each are stacked in chain order (values [m]/[rad], task Jacobian,
desired ẏ [m/s]/[rad/s], weights, satisfied, force offset).

``fast=True`` evaluates all chains in one :class:`~.batch.ChainBatch` pass and writes the
per-row arrays only when asked for (:meth:`ChainRows.fill_arrays`); chains with a force range
always go through :meth:`~.task.ChainTask.evaluate`. ``fast=False`` calls ``evaluate`` for
every chain — the reference the tests compare the fast path against.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .batch import ChainBatch
from .contact import chain_forces
from .monitoring import ChainKey
from .step_setup import ChainSlot
from .task import ChainState

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class ChainRows:
    """The stacked per-row state of ``chains`` (tool frames ``frame_ids``) on ``model``/``data``.

    After :meth:`evaluate`, :attr:`complete` is current; :attr:`jacobian`, :attr:`velocity`,
    :attr:`weights` and :attr:`satisfied` are current after :meth:`fill_arrays`, :attr:`values`
    after :meth:`fill_values`.
    """

    def __init__(
        self,
        model: pin.Model,
        data: pin.Data,
        chains: tuple[ChainSlot, ...],
        frame_ids: tuple[int, ...] | list[int],
    ) -> None:
        self.model, self.data = model, data
        self.chains = chains
        self.nq = nq = model.nq
        self._frame_ids = tuple(frame_ids)
        #: indices of the chains with a force range (evaluated by ``ChainTask.evaluate``)
        self.force_chains = tuple(i for i, c in enumerate(chains) if c.constraint.has_force)
        object_poses = [(c.rotation_t.T, c.position) for c in chains]
        self.batch = ChainBatch(
            [c.task for c in chains], object_poses, [c.slot for c in chains], nq
        )
        rows = 6 * len(chains)
        self.values = np.zeros(rows)
        self.jacobian = np.zeros((rows, nq))
        self.velocity = np.zeros(rows)
        self.weights = np.zeros(rows)
        self.satisfied = np.ones(rows, dtype=bool)
        self.offset = np.zeros(rows)
        self._values_current = self._arrays_current = True
        self.complete = rows == 0
        self._oMf = data.oMf
        self._tool_pose = np.tile(np.eye(4), (len(self._frame_ids), 1, 1))
        self._tool_jacobian = np.zeros((len(self._frame_ids), 6, nq))
        self.forces: list[np.ndarray | None] = [None] * len(chains)

    @property
    def frame_ids(self) -> tuple[int, ...]:
        """The tool frames (Pinocchio frame ids), in the order of :attr:`tool_pose`."""
        return self._frame_ids

    @property
    def tool_pose(self) -> np.ndarray:
        """(frames, 4, 4): each tool frame's pose at the last evaluation (updated in place)."""
        return self._tool_pose

    @property
    def tool_jacobian(self) -> np.ndarray:
        """(frames, 6, nq): each tool frame's ``LOCAL_WORLD_ALIGNED`` Jacobian, the same way."""
        return self._tool_jacobian

    # -- one evaluation ---------------------------------------------------------------------------
    def evaluate(self, q: np.ndarray, fast: bool) -> None:
        """Kinematics at ``q`` [rad] (checked by the caller), then every chain's rows."""
        self._kinematics(q)
        if not self.chains:
            self.complete = True
        elif fast:
            self._evaluate_fast()
        else:
            self._evaluate_reference()

    def evaluate_command(self, q: np.ndarray, solve: tuple) -> np.ndarray:
        """:meth:`evaluate` (fast, no force chains, every kind compiled) and the dead-zone
        solve of its rows in one compiled call (:meth:`~.batch.ChainBatch.command`): q̇
        [rad/s] at ``q`` [rad]."""
        self._kinematics(q)
        qdot = self.batch.command(self._tool_pose, self._tool_jacobian, q, solve)
        self._values_current = self._arrays_current = False
        self.complete = self.batch.complete
        return qdot

    def _kinematics(self, q: np.ndarray) -> None:
        # computeJointJacobians runs the forward kinematics of the joints; getFrameJacobian
        # places its frame (data.oMf[fid]) before it returns the frame's Jacobian
        model, data, oMf = self.model, self.data, self._oMf
        pin.computeJointJacobians(model, data, q)
        for slot, fid in enumerate(self._frame_ids):
            self._tool_jacobian[slot] = pin.getFrameJacobian(model, data, fid, _LWA)
            self._tool_pose[slot] = oMf[fid].homogeneous

    def _relative_pose(self, chain: ChainSlot) -> tuple[np.ndarray, np.ndarray]:
        """``(R_O_T, p_O_T [m])`` of ``chain``'s tool in its object's frame, this cycle."""
        pose = self._tool_pose[chain.slot]
        rotation = chain.rotation_t @ pose[:3, :3]
        position = chain.rotation_t @ (pose[:3, 3] - chain.position)
        return rotation, position

    def _measure_force(self, index: int, rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
        chain = self.chains[index]
        if not chain.contacts:
            return np.zeros(6)
        position_base = self._tool_pose[chain.slot][:3, 3]
        force_base = np.zeros(3)
        for contact in chain.contacts:
            force_base -= contact.force_on_tool(position_base)
        if not force_base.any():
            return np.zeros(6)
        return chain_forces(
            chain.constraint.linkage, rotation, position, chain.rotation_t.T, force_base
        )

    def _evaluate_force_chain(self, index: int) -> None:
        chain = self.chains[index]
        rotation, position = self._relative_pose(chain)
        force = self._measure_force(index, rotation, position)
        self.forces[index] = force
        relative = chain.block @ self._tool_jacobian[chain.slot]
        self._store(chain.rows, chain.task.evaluate(rotation, position, relative, force))

    def _evaluate_reference(self) -> None:
        for index, chain in enumerate(self.chains):
            if chain.constraint.has_force:
                self._evaluate_force_chain(index)
                continue
            rotation, position = self._relative_pose(chain)
            jacobian = chain.block @ self._tool_jacobian[chain.slot]
            self._store(chain.rows, chain.task.evaluate(rotation, position, jacobian, None))
        self._values_current = self._arrays_current = True
        self.complete = bool(self.satisfied.all())

    def _evaluate_fast(self) -> None:
        batch = self.batch
        batch.evaluate(self._tool_pose, self._tool_jacobian)
        self._values_current = self._arrays_current = False
        if self.force_chains:
            self.fill_arrays()
            self.complete = bool(self.satisfied.all())
        else:
            self.complete = batch.complete

    def _store(self, rows: slice, state: ChainState) -> None:
        self.values[rows] = state.values
        self.jacobian[rows] = state.jacobian
        self.velocity[rows] = state.velocity
        self.weights[rows] = state.weights
        self.satisfied[rows] = state.satisfied
        self.offset[rows] = state.offset

    # -- the per-row arrays, on demand ------------------------------------------------------------
    def fill_values(self) -> None:
        """The values of the last fast evaluation, written into :attr:`values`."""
        if not self._values_current:
            self.batch.fill_values(self.values)
            self._values_current = True

    def fill_arrays(self) -> None:
        """All per-row arrays of the last fast evaluation (force chains: ``ChainTask.evaluate``)."""
        if self._arrays_current:
            return
        self.batch.fill(self.values, self.jacobian, self.velocity, self.weights, self.satisfied)
        for index in self.force_chains:
            self._evaluate_force_chain(index)
        self._values_current = self._arrays_current = True

    def states(self) -> tuple[ChainState, ...]:
        """The chains' states at the configuration last evaluated (copies, in chain order)."""
        self.fill_arrays()
        return tuple(
            ChainState(
                values=self.values[c.rows].copy(),
                jacobian=self.jacobian[c.rows].copy(),
                velocity=self.velocity[c.rows].copy(),
                weights=self.weights[c.rows].copy(),
                satisfied=self.satisfied[c.rows].copy(),
                offset=self.offset[c.rows].copy(),
            )
            for c in self.chains
        )

    def chain_values(self, index: int) -> np.ndarray:
        """The six values [m]/[rad] of chain ``index`` at the last evaluated configuration."""
        self.fill_values()
        return self.values[self.chains[index].rows]

    def values_by_key(self) -> dict[ChainKey, np.ndarray]:
        """The last values of each chain by (tool, object, linkage), for monitoring."""
        self.fill_values()
        return {chain.key: self.values[chain.rows] for chain in self.chains}
