"""One step's controller: :meth:`StepController.command` is one control cycle (the kernel).

For every step (a :class:`symbolink.core.ConstraintSet`) one :class:`~.task.ChainTask` is built
per chain (:mod:`.step_setup`); every control cycle of ``dt`` [s] the tool poses and Jacobians
are computed once, each chain's tool pose is expressed in its object's frame
(``R_O_T = R_Oᵀ R_T``, ``p_O_T = R_Oᵀ (p_T − p_O)``; objects are fixed, so the relative Jacobian
is the tool's ``LOCAL_WORLD_ALIGNED`` Jacobian rotated into O), the chains are stacked by
priority level (0 = highest) and solved with joint-limit avoidance (Eq. 4) in the null space
(Eq. 5), then the joint velocity is scaled to the velocity limits and clamped to the position
limits, and finally made to satisfy the collision dampers (:mod:`.safe_command`); in QP mode a
lexicographic QP replaces the solve (:mod:`.qp`). Joint limits are never crossed and velocity
limits never exceeded.

Kinematics are computed in the robot's base frame; the scene's object poses and contact
surfaces are moved into that frame once per step (the scene's ``base`` pose mounts the robot).
"""

from __future__ import annotations

import math
import operator

import numpy as np
import pinocchio as pin
from symbolink.core import ConstraintSet

from .batch import ChainBatch
from .contact import chain_forces
from .errors import ControllerError
from .joint_limits import joint_limit_term, joint_limit_velocity
from .monitoring import ChainKey
from .options import ExecutionOptions
from .report import ChainReport, RankFinding
from .robot_model import RobotModel
from .safe_command import SafeCommand
from .scene import Scene
from .solver import (
    TaskLevel,
    clamp_to_position_limits,
    scale_to_velocity_limits,
    solve,
    solve_rows,
)
from .step_reports import chain_reports, rank_findings
from .step_setup import (
    ChainSlot,
    LimitTerms,
    build_chains,
    contact_pairs,
    priority_levels,
    spring_pairs,
)
from .task import ChainState

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class StepController:
    """The controller of one step: :meth:`command` is one control cycle.

    Chains are stored by priority level (level 0 first); their rows are stacked. Pinocchio's
    kinematics run once per cycle (``computeJointJacobians``, then ``getFrameJacobian`` per
    tool frame, which also places that frame); frame ids, object poses and rotation blocks are
    precomputed.

    ``fast=True`` (the default) does the arithmetic of
    :meth:`symbolink.controller.task.ChainTask.evaluate`, :func:`~.solver.solve`,
    :func:`~.solver.scale_to_velocity_limits` and :func:`~.solver.clamp_to_position_limits`
    without re-validating their inputs every cycle (they are checked once, here), in a fused
    form: all chains in one :class:`~symbolink.controller.batch.ChainBatch` pass; one priority
    level with damping > 0 solved by :func:`~.solver.solve_rows` through the smaller Gram
    matrix, its eigen-decomposition only while some joint is inside an Eq. 4 band; the
    position clamp only on joints within one full-speed cycle of a limit (it cannot change any
    other). Several levels, or damping 0, go through :func:`~.solver.solve`. Chains with a
    force range go through ``ChainTask.evaluate``. The per-row arrays behind :attr:`states`
    are written only when asked for. ``fast=False`` calls the reference functions as they are
    — what the tests compare the fast path against.
    """

    def __init__(
        self,
        step: ConstraintSet,
        robot: RobotModel,
        scene: Scene,
        options: ExecutionOptions | None = None,
        *,
        fast: bool = True,
    ) -> None:
        if not step.compatible:
            raise ControllerError(
                f"step {step.name!r} is incompatible and cannot be executed: "
                + "; ".join(str(c) for c in step.conflicts),
                step=step.name,
            )
        self.step = step
        self.robot = robot
        self.options = options or ExecutionOptions()
        self.fast = fast
        opts = self.options
        self._model = robot.model
        self._data = robot.model.createData()
        self.nq = nq = robot.nq
        self._q_lower = robot.q_lower
        self._q_upper = robot.q_upper
        self._v_max = robot.velocity_limit
        self._inverse_v_max = 1.0 / self._v_max
        self._inverse_v_max_list = self._inverse_v_max.tolist()
        self._inverse_dt = 1.0 / opts.dt
        self._q_shape = (nq,)

        chains, frame_ids = build_chains(step, robot, scene, opts)
        self._frame_ids = frame_ids
        self.chains = chains
        self._force_chains = tuple(i for i, c in enumerate(chains) if c.constraint.has_force)
        self._levels = priority_levels(chains)
        self._setup_arrays()
        # several levels or no damping: the general solver on the stacked arrays
        self._general = len(self._levels) > 1 or opts.damping == 0
        self._damping = opts.damping
        limits = LimitTerms(robot, opts)
        self._joint_limits = limits.avoidance
        self._bands = limits.bands
        self._limit_terms = limits.terms
        self._clamp_always = limits.clamp_always
        self._states: tuple[ChainState, ...] | None = None
        #: joint bounds and collision dampers (both modes); the chains' tools may touch their
        #: objects (and what those rest on)
        self.safety = SafeCommand(
            robot,
            scene,
            opts.dt,
            opts.dampers if opts.collisions else None,
            contact_pairs(step, scene),
            spring_pairs(step, scene),
        )

    def _setup_arrays(self) -> None:
        """The batch kernel and the stacked per-row arrays; after a fast evaluation they are
        written only when asked for (``_values_current``, ``_arrays_current``)."""
        chains, nq = self.chains, self.nq
        object_poses = [(c.rotation_t.T, c.position) for c in chains]
        self._batch = ChainBatch(
            [c.task for c in chains], object_poses, [c.slot for c in chains], nq
        )
        rows = 6 * len(chains)
        self._values = np.zeros(rows)
        self._jacobian = np.zeros((rows, nq))
        self._velocity = np.zeros(rows)
        self._weights = np.zeros(rows)
        self._satisfied = np.ones(rows, dtype=bool)
        self._offset = np.zeros(rows)
        self._values_current = self._arrays_current = True
        self._complete = rows == 0
        self._oMf = self._data.oMf
        self._tool_pose = [np.eye(4) for _ in self._frame_ids]
        self._tool_jacobian = [np.zeros((6, nq)) for _ in self._frame_ids]
        self._forces: list[np.ndarray | None] = [None] * len(chains)

    # -- one cycle ------------------------------------------------------------------------------
    def _kinematics(self, q: np.ndarray) -> None:
        # computeJointJacobians runs the forward kinematics of the joints; getFrameJacobian
        # places its frame (data.oMf[fid]) before it returns the frame's Jacobian
        model, data, oMf = self._model, self._data, self._oMf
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
        self._forces[index] = force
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
        self._complete = bool(self._satisfied.all())

    def _fill_values(self) -> None:
        """The values of the last fast evaluation, written into the stacked array."""
        if not self._values_current:
            self._batch.fill_values(self._values)
            self._values_current = True

    def _fill_arrays(self) -> None:
        """All per-row arrays of the last fast evaluation (force chains: ``ChainTask.evaluate``)."""
        if self._arrays_current:
            return
        self._batch.fill(
            self._values, self._jacobian, self._velocity, self._weights, self._satisfied
        )
        for index in self._force_chains:
            self._evaluate_force_chain(index)
        self._values_current = self._arrays_current = True

    def _evaluate_fast(self) -> None:
        batch = self._batch
        batch.evaluate(self._tool_pose, self._tool_jacobian)
        self._values_current = self._arrays_current = False
        if self._force_chains:
            self._fill_arrays()
            self._complete = bool(self._satisfied.all())
        else:
            self._complete = batch.complete

    def _store(self, rows: slice, state: ChainState) -> None:
        self._values[rows] = state.values
        self._jacobian[rows] = state.jacobian
        self._velocity[rows] = state.velocity
        self._weights[rows] = state.weights
        self._satisfied[rows] = state.satisfied
        self._offset[rows] = state.offset

    def _checked(self, q: np.ndarray) -> np.ndarray:
        """``q`` if it is a finite float array of shape (nq,); else converted or refused."""
        if (
            q.__class__ is np.ndarray
            and q.shape == self._q_shape
            and q.dtype == np.float64
            and math.isfinite(float(q.sum()))
        ):
            return q
        return self.robot.check_configuration(q)

    def _evaluate(self, q: np.ndarray) -> np.ndarray:
        q = self._checked(q)
        self._kinematics(q)
        self._states = None
        if not self.chains:
            self._complete = True
        elif self.fast:
            self._evaluate_fast()
        else:
            self._evaluate_reference()
        return q

    def evaluate(self, q: np.ndarray) -> tuple[ChainState, ...]:
        """Every chain's state at ``q`` [rad] (values, task Jacobian, desired ẏ, weights)."""
        self._evaluate(q)
        return self.states

    def command(self, q: np.ndarray) -> np.ndarray:
        """One control cycle: the joint velocity q̇ [rad/s] (nq,) to apply for ``dt`` at ``q``.

        Within the velocity limits, and such that ``q + q̇ dt`` stays within the position
        limits. After the call, :attr:`states` and :attr:`complete` describe ``q``.
        """
        q = self._evaluate(q)
        if self.options.mode == "qp":
            return self._command_qp(q)
        if not self.fast:
            return self.safety.filter(q, self._command_reference(q), self._data)
        return self.safety.filter(q, self._command_fast(q), self._data)

    def _command_qp(self, q: np.ndarray) -> np.ndarray:
        """The QP mode's cycle: the levels' weighted rows under the hard constraints."""
        opts = self.options
        self._fill_arrays()
        weights = self._weights
        levels = [
            (weights[a:b, None] * self._jacobian[a:b], weights[a:b] * self._velocity[a:b])
            for a, b in self._levels
        ]
        secondary = joint_limit_velocity(
            q, self._q_lower, self._q_upper, opts.joint_limit_distance, opts.joint_limit_velocity
        )
        return self.safety.solve(q, levels, opts.damping, secondary, self._data)

    def _command_fast(self, q: np.ndarray) -> np.ndarray:
        """The DLS cycle's fused arithmetic (``fast=True``), before the collision dampers."""
        values = q.tolist()
        secondary, clamp = None, ()
        for value, (lower, upper) in zip(values, self._bands, strict=True):
            if value < lower or value > upper:  # some joint in an Eq. 4 band
                secondary, clamp = self._limit_velocity(values)
                break
        if self._general:
            self._fill_arrays()
            levels = [
                TaskLevel(self._jacobian[a:b], self._velocity[a:b], self._weights[a:b])
                for a, b in self._levels
            ]
            qdot = solve(levels, self.nq, secondary, self._damping)
        else:
            # the one level's rows of weight > 0, A = W J and b = W ẏ, solved through the
            # smaller Gram matrix (solver.solve_rows equals solver.solve here)
            if self._force_chains:
                weights = self._weights
                active = np.flatnonzero(weights)
                rows = self._jacobian[active] * weights[active, None]
                target = weights[active] * self._velocity[active]
            else:
                rows, target = self._batch.rows, self._batch.targets
            qdot = solve_rows(rows, target, self._damping, secondary)
        # scale_to_velocity_limits, then clamp_to_position_limits: it can only act on the joints
        # within one full-speed cycle of a limit (``clamp``: index, lowest, highest [rad/s])
        ratio = max(map(operator.mul, map(abs, qdot.tolist()), self._inverse_v_max_list))
        if ratio > 1.0:
            qdot /= ratio
        if self._clamp_always:
            lowest = np.minimum((self._q_lower - q) * self._inverse_dt, 0.0)
            highest = np.maximum((self._q_upper - q) * self._inverse_dt, 0.0)
            return np.minimum(np.maximum(qdot, lowest), highest)
        for joint, lowest, highest in clamp:
            velocity = qdot[joint]
            if velocity < lowest:
                qdot[joint] = lowest
            elif velocity > highest:
                qdot[joint] = highest
        return qdot

    def _limit_velocity(
        self, values: list[float]
    ) -> tuple[np.ndarray, list[tuple[int, float, float]]]:
        """Eq. 4 at ``values`` [rad] (:func:`~.joint_limits.joint_limit_term`), and the joints
        within one full-speed cycle of a limit, with the velocity bounds [rad/s] of
        ``clamp_to_position_limits`` (the clamp cannot change any other joint)."""
        out = []
        clamp = []
        inverse_dt = self._inverse_dt
        for joint, (value, terms) in enumerate(zip(values, self._limit_terms, strict=True)):
            lower, upper, d, scale, lowest, highest = terms
            out.append(joint_limit_term(value, lower, upper, d, scale))
            if value < lowest or value > highest:
                low = (lower - value) * inverse_dt
                high = (upper - value) * inverse_dt
                clamp.append((joint, low if low < 0.0 else 0.0, high if high > 0.0 else 0.0))
        return np.array(out), clamp

    def _command_reference(self, q: np.ndarray) -> np.ndarray:
        """The cycle through the checked reference functions (``fast=False``)."""
        opts = self.options
        levels = [
            TaskLevel(self._jacobian[a:b], self._velocity[a:b], self._weights[a:b])
            for a, b in self._levels
        ]
        secondary = joint_limit_velocity(
            q,
            self._q_lower,
            self._q_upper,
            opts.joint_limit_distance,
            opts.joint_limit_velocity,
        )
        qdot = solve(levels, self.nq, secondary, opts.damping)
        qdot = scale_to_velocity_limits(qdot, self._v_max)
        return clamp_to_position_limits(q, qdot, self._q_lower, self._q_upper, opts.dt)

    # -- what the last cycle saw ------------------------------------------------------------------
    @property
    def states(self) -> tuple[ChainState, ...]:
        """The chains' states at the configuration last evaluated (copies, in chain order)."""
        if self._states is None:
            self._fill_arrays()
            self._states = tuple(
                ChainState(
                    values=self._values[c.rows].copy(),
                    jacobian=self._jacobian[c.rows].copy(),
                    velocity=self._velocity[c.rows].copy(),
                    weights=self._weights[c.rows].copy(),
                    satisfied=self._satisfied[c.rows].copy(),
                    offset=self._offset[c.rows].copy(),
                )
                for c in self.chains
            )
        return self._states

    @property
    def complete(self) -> bool:
        """Whether every important axis of every chain held at the last evaluated configuration."""
        return self._complete

    @property
    def forces(self) -> tuple[np.ndarray | None, ...]:
        """Measured forces (6,) on each chain's virtual joints (None: chain without force)."""
        return tuple(self._forces)

    def chain_values(self, index: int) -> np.ndarray:
        """The six values [m]/[rad] of chain ``index`` at the last evaluated configuration."""
        self._fill_values()
        return self._values[self.chains[index].rows]

    def values_by_key(self) -> dict[ChainKey, np.ndarray]:
        """The last values of each chain by (tool, object, linkage), for monitoring."""
        self._fill_values()
        return {chain.key: self._values[chain.rows] for chain in self.chains}

    # -- reports ----------------------------------------------------------------------------
    def rank_test(self, rng: np.random.Generator) -> tuple[RankFinding, ...]:
        """Eq. 7 for every pair of chains on different reference objects, at random q."""
        return rank_findings(self, rng)

    def chain_reports(self) -> tuple[ChainReport, ...]:
        """Every chain's important axes at the last evaluated configuration."""
        return chain_reports(self)
