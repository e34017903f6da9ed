"""Execute constraint sets on a robot in a scene: a deterministic kinematic simulation.

For every step (a :class:`symbolink.core.ConstraintSet`) one :class:`ChainTask` is built per
chain; every control cycle of ``dt`` [s] the tool poses and Jacobians are computed once, each
chain's tool pose is expressed in its object's frame (``R_O_T = R_Oᵀ R_T``,
``p_O_T = R_Oᵀ (p_T − p_O)``; objects are fixed, so the relative Jacobian is the tool's
``LOCAL_WORLD_ALIGNED`` Jacobian rotated into O), the chains are stacked by priority level
(0 = highest) and solved with joint-limit avoidance (Eq. 4) in the null space (Eq. 5), then the
joint velocity is scaled to the velocity limits and clamped to the position limits before it is
integrated: joint limits are never crossed and velocity limits never exceeded.

A step is complete when every important axis of every chain holds (± 0.015 m / 0.05 rad by
default) and fails on a timeout; the next step starts where the robot is. An incompatible step
is not executed. Before a step whose chains use different reference objects the rank test of
Eq. 7 runs on seeded random configurations.

Kinematics are computed in the robot's base frame; the scene's object poses and contact
surfaces are moved into that frame once per step (the scene's ``base`` pose mounts the robot;
the ``RobotModel``'s own ``base`` is not used here).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from symbolink.core import LINEAR_AXES, ConstraintSet, LinkageConstraint, Translation

from .batch import ChainBatch
from .collision import DamperParameters, link_name
from .contact import SpringContact, chain_forces
from .dampers import DistanceRecord
from .errors import ControllerError
from .joint_limits import JointLimitAvoidance, joint_limit_velocity
from .linkage import linkage_values
from .monitoring import ChainKey, MonitorEvent, StepMonitor, constraint_label
from .rank_conflict import rank_conflict
from .report import (
    AxisReport,
    ChainReport,
    ExecutionReport,
    FailureReason,
    PairDistance,
    PenetrationReport,
    RankFinding,
    StepReport,
    Trajectory,
)
from .robot_model import RobotModel
from .safe_command import MODES, SafeCommand
from .scene import Pose, Scene
from .solver import (
    TaskLevel,
    clamp_to_position_limits,
    scale_to_velocity_limits,
    solve,
    solve_rows,
)
from .task import ChainState, ChainTask

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class ExecutionOptions:
    """Parameters of the simulation and the controller.

    * ``dt`` [s] control period (0.005 = the paper's 200 Hz); ``step_timeout`` [s] simulated.
    * ``gain`` K_p [1/s] of Eq. 2a; ``margin_linear`` [m], ``margin_angular`` [rad] of Eq. 2a/b.
    * ``gain_force_linear`` K_F [m/N], ``gain_force_angular`` [rad/(N m)] of Eq. 3.
    * ``damping`` λ of the damped least squares.
    * ``joint_limit_distance`` d [rad] and ``joint_limit_velocity`` h [rad/s] of Eq. 4.
    * ``linear_tolerance`` [m], ``angular_tolerance`` [rad], ``force_tolerance`` [N]/[N m] of
      the completion test (and of monitoring).
    * ``force_margin`` [N]/[N m]: how far inside a force range Eq. 3 aims (at most half its
      width), so the force enters the range instead of creeping up to its end.
    * ``contact_stiffness`` k [N/m] of contact surfaces that give none.
    * ``seed`` of the rank test's random configurations; ``rank_samples`` per step (0 = off);
      ``rank_tolerance`` its relative singular-value threshold.
    * ``record_every`` [s]: trajectory sampling period (None = no trajectory, 0 = every cycle).
    * ``mode``: ``"dls"`` (the paper's dead-zone damped least squares, default) or ``"qp"``
      (lexicographic QP with hard inequalities), see :mod:`.safe_command`.
    * ``collisions``: check the robot's and the scene's shapes and keep distances with the
      velocity dampers of ``dampers`` (:class:`~.collision.DamperParameters`).
    """

    dt: float = 0.005
    step_timeout: float = 60.0
    gain: float = 4.0
    margin_linear: float = 0.01
    margin_angular: float = 0.05
    gain_force_linear: float = 5e-4
    gain_force_angular: float = 5e-3
    damping: float = 1e-3
    joint_limit_distance: float = math.radians(10.0)
    joint_limit_velocity: float = 0.5
    linear_tolerance: float = 0.015
    angular_tolerance: float = 0.05
    force_tolerance: float = 1.0
    contact_stiffness: float = 2000.0
    seed: int = 0
    rank_samples: int = 5
    rank_tolerance: float = 1e-6
    record_every: float | None = None
    force_margin: float = 1.0
    mode: str = "dls"
    collisions: bool = True
    dampers: DamperParameters = field(default_factory=DamperParameters)

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ControllerError(
                f"option mode must be one of {', '.join(MODES)}, got {self.mode!r}",
                known=list(MODES),
            )
        positive = {
            "dt": self.dt,
            "step_timeout": self.step_timeout,
            "joint_limit_distance": self.joint_limit_distance,
            "contact_stiffness": self.contact_stiffness,
            "rank_tolerance": self.rank_tolerance,
        }
        non_negative = {
            "gain": self.gain,
            "margin_linear": self.margin_linear,
            "margin_angular": self.margin_angular,
            "gain_force_linear": self.gain_force_linear,
            "gain_force_angular": self.gain_force_angular,
            "damping": self.damping,
            "joint_limit_velocity": self.joint_limit_velocity,
            "linear_tolerance": self.linear_tolerance,
            "angular_tolerance": self.angular_tolerance,
            "force_tolerance": self.force_tolerance,
            "force_margin": self.force_margin,
        }
        for name, value in positive.items():
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ControllerError(f"option {name} must be a finite number > 0, got {value!r}")
        for name, value in non_negative.items():
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ControllerError(f"option {name} must be a finite number >= 0, got {value!r}")
        if not isinstance(self.rank_samples, int) or self.rank_samples < 0:
            raise ControllerError(
                f"option rank_samples must be an integer >= 0, got {self.rank_samples!r}"
            )
        if self.record_every is not None and not (
            math.isfinite(self.record_every) and self.record_every >= 0
        ):
            raise ControllerError(
                f"option record_every must be None or a number >= 0 [s], got {self.record_every!r}"
            )


@dataclass(frozen=True, eq=False)
class _Chain:
    """A chain of a step with everything the control cycle needs precomputed."""

    constraint: LinkageConstraint
    task: ChainTask
    key: ChainKey
    label: str
    slot: int  # index of its tool frame in StepController._frame_ids
    rows: slice  # its six rows in the stacked arrays
    rotation_t: np.ndarray  # R_bO^T: base axes -> object axes
    position: np.ndarray  # p_bO [m], the object's origin in the base frame
    block: np.ndarray  # blockdiag(R_bO^T, R_bO^T) (6, 6)
    contacts: tuple[SpringContact, ...] = field(default=())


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
        self._activation_lower = self._q_lower + opts.joint_limit_distance
        self._activation_upper = self._q_upper - opts.joint_limit_distance
        self._inverse_dt = 1.0 / opts.dt
        self._q_shape = (nq,)

        base_inverse = scene.base.inverse()
        frame_ids: list[int] = []
        chains: list[_Chain] = []
        ordered = sorted(step.chains, key=lambda c: c.priority)  # stable: keeps step order
        for index, constraint in enumerate(ordered):
            fid = robot.frame_id(scene.robot_frame(constraint.tool))
            if fid not in frame_ids:
                frame_ids.append(fid)
            rotation, position = base_inverse.compose(scene.object_pose(constraint.object))
            rotation_t = np.ascontiguousarray(rotation.T)
            block = np.zeros((6, 6))
            block[:3, :3] = rotation_t
            block[3:, 3:] = rotation_t
            task = ChainTask.from_constraint(
                constraint,
                gain=opts.gain,
                margin_linear=opts.margin_linear,
                margin_angular=opts.margin_angular,
                gain_force=_force_gains(constraint, opts),
                linear_tolerance=opts.linear_tolerance,
                angular_tolerance=opts.angular_tolerance,
                force_tolerance=opts.force_tolerance,
                force_margin=opts.force_margin,
            )
            contacts: tuple[SpringContact, ...] = ()
            if constraint.has_force:
                contacts = tuple(
                    SpringContact.from_surface(
                        surface,
                        base_inverse.compose(scene.object_pose(surface.object)),
                        opts.contact_stiffness,
                    )
                    for surface in scene.contacts
                )
            chains.append(
                _Chain(
                    constraint=constraint,
                    task=task,
                    key=(constraint.tool, constraint.object, constraint.linkage),
                    label=constraint_label(constraint),
                    slot=frame_ids.index(fid),
                    rows=slice(6 * index, 6 * index + 6),
                    rotation_t=rotation_t,
                    position=np.array(position),
                    block=block,
                    contacts=contacts,
                )
            )
        self._frame_ids = tuple(frame_ids)
        self.chains = tuple(chains)
        self._force_chains = tuple(i for i, c in enumerate(chains) if c.constraint.has_force)
        # priority levels as contiguous row ranges of the stacked arrays
        levels: list[tuple[int, int]] = []
        for i, chain in enumerate(chains):
            if i and chain.constraint.priority == chains[i - 1].constraint.priority:
                levels[-1] = (levels[-1][0], 6 * i + 6)
            else:
                levels.append((6 * i, 6 * i + 6))
        self._levels = tuple(levels)
        self._level_members = tuple(
            tuple(i for i, c in enumerate(chains) if c.rows.start >= a and c.rows.stop <= b)
            for a, b in levels
        )

        # the stacked per-row arrays; after a fast evaluation they are written only when asked
        # for (``_values_current``, ``_arrays_current``)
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
        self._tool_pose = [np.eye(4) for _ in frame_ids]
        self._tool_jacobian = [np.zeros((6, nq)) for _ in frame_ids]
        self._forces: list[np.ndarray | None] = [None] * len(chains)
        # several levels or no damping: the general solver on the stacked arrays
        self._general = len(self._levels) > 1 or opts.damping == 0
        self._damping = opts.damping
        self._joint_limits = JointLimitAvoidance(
            self._q_lower, self._q_upper, opts.joint_limit_distance, opts.joint_limit_velocity
        )
        # per joint, as floats: the ends of the Eq. 4 bands, and how close to a limit a joint
        # must be for the position clamp to act at all (|q̇| <= v_max after the scaling)
        self._bands = tuple(
            zip(self._activation_lower.tolist(), self._activation_upper.tolist(), strict=True)
        )
        reach = self._v_max * opts.dt * (1.0 + 1e-6)
        self._limit_terms = tuple(
            zip(
                self._activation_lower.tolist(),
                self._q_lower.tolist(),
                self._q_upper.tolist(),
                self._joint_limits.activation_distance.tolist(),
                self._joint_limits._scale.tolist(),
                (self._q_lower + reach).tolist(),
                (self._q_upper - reach).tolist(),
                strict=True,
            )
        )
        # the clamp can act away from the bands too when one cycle at full speed is longer
        self._clamp_always = not bool((opts.joint_limit_distance >= reach).all())
        self._states: tuple[ChainState, ...] | None = None
        #: joint bounds and collision dampers (both modes); the chains' tools may touch their
        #: objects (and what those rest on)
        self.safety = SafeCommand(
            robot,
            scene,
            opts.dt,
            opts.dampers if opts.collisions else None,
            tuple((scene.robot_frame(c.tool), c.object) for c in step.chains),
            tuple(
                (scene.robot_frame(c.tool), surface.object)
                for c in step.chains
                if c.has_force
                for surface in scene.contacts
            ),
        )

    # -- one cycle ------------------------------------------------------------------------------
    def _kinematics(self, q: np.ndarray) -> None:
        # computeJointJacobians runs the forward kinematics of the joints; getFrameJacobian
        # places its frame (data.oMf[fid]) before it returns the frame's Jacobian
        model, data, oMf = self._model, self._data, self._oMf
        pin.computeJointJacobians(model, data, q)
        for slot, fid in enumerate(self._frame_ids):
            self._tool_jacobian[slot] = pin.getFrameJacobian(model, data, fid, _LWA)
            self._tool_pose[slot] = oMf[fid].homogeneous

    def _relative_pose(self, chain: _Chain) -> tuple[np.ndarray, np.ndarray]:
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
        """Eq. 4 at ``values`` [rad] (the arithmetic of ``JointLimitAvoidance``), and the joints
        within one full-speed cycle of a limit, with the velocity bounds [rad/s] of
        ``clamp_to_position_limits`` (the clamp cannot change any other joint)."""
        out = []
        clamp = []
        inverse_dt = self._inverse_dt
        for joint, (value, terms) in enumerate(zip(values, self._limit_terms, strict=True)):
            lower_band, lower, upper, d, scale, lowest, highest = terms
            below = lower_band - value  # (q_lo + d) − q
            below = 0.0 if below < 0.0 else (d if below > d else below)
            above = value - upper + d
            above = 0.0 if above < 0.0 else (d if above > d else above)
            out.append(scale * (below * below - above * above))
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

    # -- Eq. 7 ----------------------------------------------------------------------------------
    def rank_test(self, rng: np.random.Generator) -> tuple[RankFinding, ...]:
        """Eq. 7 for every pair of chains on different reference objects, at random q."""
        opts = self.options
        pairs = [
            (i, j)
            for i in range(len(self.chains))
            for j in range(i + 1, len(self.chains))
            if self.chains[i].constraint.object != self.chains[j].constraint.object
        ]
        if not pairs or opts.rank_samples == 0:
            return ()
        samples = [
            tuple(s.jacobian for s in self.evaluate(rng.uniform(self._q_lower, self._q_upper)))
            for _ in range(opts.rank_samples)
        ]
        findings = []
        for i, j in pairs:
            first, second = self.chains[i], self.chains[j]
            result = rank_conflict(
                [s[i] for s in samples],
                [s[j] for s in samples],
                tol=opts.rank_tolerance,
                weights_1=first.constraint.weights,
                weights_2=second.constraint.weights,
            )
            findings.append(
                RankFinding(
                    first=first.label,
                    second=second.label,
                    conflict=result.conflict,
                    conflict_fraction=result.conflict_fraction,
                    orthogonal=result.orthogonal,
                    samples=result.samples,
                )
            )
        return tuple(findings)

    def chain_reports(self) -> tuple[ChainReport, ...]:
        """Every chain's important axes at the last evaluated configuration."""
        reports = []
        for chain, state, force in zip(self.chains, self.states, self._forces, strict=True):
            c = chain.constraint
            axes = []
            for i, axis in enumerate(c.axes):
                if not c.weights[i]:
                    continue
                force_range = c.force_range(i)
                bounded = not force_range.is_unbounded
                axes.append(
                    AxisReport(
                        axis=axis,
                        value=float(state.values[i]),
                        range=c.position_range(i),
                        satisfied=bool(state.satisfied[i]),
                        force=(float(force[i]) if force is not None else 0.0) if bounded else None,
                        force_range=force_range if bounded else None,
                    )
                )
            reports.append(
                ChainReport(
                    label=chain.label,
                    tool=c.tool,
                    object=c.object,
                    linkage=c.linkage.value,
                    priority=c.priority,
                    axes=tuple(axes),
                )
            )
        return tuple(reports)


def _force_gains(constraint: LinkageConstraint, options: ExecutionOptions) -> np.ndarray:
    """K_F per axis: [m/N] on linear axes, [rad/(N m)] on angular ones."""
    return np.array(
        [
            options.gain_force_linear if axis in LINEAR_AXES else options.gain_force_angular
            for axis in constraint.axes
        ]
    )


# -- running steps ------------------------------------------------------------------------------
def start_configuration(
    robot: RobotModel, scene: Scene, q_start: Sequence[float] | np.ndarray | None = None
) -> np.ndarray:
    """``q_start`` or the scene's, or the robot's neutral one; checked against the limits."""
    if q_start is None:
        q_start = scene.q_start if scene.q_start is not None else robot.neutral
    q = np.asarray(q_start, dtype=float)
    if q.shape != (robot.nq,):
        raise ControllerError(
            f"start configuration has {q.size} values, robot {robot.name!r} has {robot.nq} joints"
            + (" (check the scene's robot.q_start)" if scene.q_start is not None else ""),
            expected=robot.nq,
        )
    if not np.isfinite(q).all():
        raise ControllerError(f"start configuration is not finite: {q.tolist()}")
    outside = [
        f"{name} = {value:.4g} not in [{lo:.4g}, {hi:.4g}]"
        for name, value, lo, hi in zip(
            robot.joint_names, q, robot.q_lower, robot.q_upper, strict=True
        )
        if not lo <= value <= hi
    ]
    if outside:
        raise ControllerError(
            "start configuration is outside the joint limits: " + "; ".join(outside)
        )
    return q.copy()


def execute_step(
    step: ConstraintSet,
    robot: RobotModel,
    scene: Scene,
    q: np.ndarray,
    options: ExecutionOptions | None = None,
    index: int = 0,
) -> StepReport:
    """Run one step from ``q`` [rad]; ``index`` seeds its rank test (with ``options.seed``)."""
    opts = options or ExecutionOptions()
    q = np.array(q, dtype=float)
    q_start = q.copy()
    monitor = StepMonitor(
        step.constraints, opts.linear_tolerance, opts.angular_tolerance, opts.force_tolerance
    )
    if not step.compatible:
        return StepReport(
            name=step.name,
            reached=False,
            time=0.0,
            reason=FailureReason.INCOMPATIBLE,
            cycles=0,
            chains=(),
            monitors=(),
            events=(),
            rank_findings=(),
            conflicts=step.conflicts,
            q_start=q_start,
            q_end=q_start.copy(),
        )
    controller = StepController(step, robot, scene, opts)
    findings = controller.rank_test(np.random.default_rng((opts.seed, index)))
    dampers = controller.safety.dampers
    distances = None if dampers is None else DistanceRecord(dampers.collisions)
    extra = _MonitorAdapter(controller, monitor, scene, robot, base=scene.base)

    dt = opts.dt
    max_cycles = math.ceil(opts.step_timeout / dt - 1e-9)
    record = opts.record_every is not None
    period_cycles = 1 if not record else max(1, round((opts.record_every or 0.0) / dt))
    times: list[float] = []
    joints: list[np.ndarray] = []
    values: list[list[np.ndarray]] = [[] for _ in controller.chains]
    q_lower, q_upper = robot.q_lower, robot.q_upper

    cycle = 0
    reached = False
    while True:
        qdot = controller.command(q)
        time = cycle * dt
        extra.observe(time, q)
        if distances is not None:
            distances.observe(time, controller.safety.distances)
        if record and cycle % period_cycles == 0:
            _sample(times, joints, values, time, q, controller)
        if controller.complete:
            reached = True
            break
        if cycle >= max_cycles:
            break
        if not np.isfinite(qdot).all():
            raise ControllerError(
                f"step {step.name!r}: the controller produced a non-finite joint velocity at "
                f"t = {time:.3f} s (q = {q.tolist()})"
            )
        q = np.clip(q + qdot * dt, q_lower, q_upper)
        cycle += 1
    if record and (not times or times[-1] != cycle * dt):
        _sample(times, joints, values, cycle * dt, q, controller)
    records, events = monitor.finish()
    events = events + _fallback_events(controller, dt)
    trajectory = None
    if record:
        trajectory = Trajectory(
            times=np.array(times),
            q=np.array(joints),
            values=tuple(np.array(v).reshape(-1, 6) for v in values),
            chains=tuple(c.label for c in controller.chains),
        )
    return StepReport(
        name=step.name,
        reached=reached,
        time=cycle * dt,
        reason=None if reached else FailureReason.TIMEOUT,
        cycles=cycle,
        chains=controller.chain_reports(),
        monitors=records,
        events=events,
        rank_findings=findings,
        conflicts=(),
        q_start=q_start,
        q_end=q,
        trajectory=trajectory,
        mode=opts.mode,
        min_distances=_min_distances(controller, distances),
        penetrations=tuple(
            PenetrationReport(p.pair[0], p.pair[1], p.depth, p.time)
            for p in (distances.penetrations if distances is not None else ())
        ),
    )


def execute(
    steps: Sequence[ConstraintSet] | Translation,
    robot: RobotModel,
    scene: Scene,
    options: ExecutionOptions | None = None,
    q_start: Sequence[float] | np.ndarray | None = None,
) -> ExecutionReport:
    """Execute ``steps`` in order from ``q_start`` (default: the scene's) and report each.

    A failed step (timeout or incompatible) does not stop the sequence: the next step starts
    from where the robot is.
    """
    opts = options or ExecutionOptions()
    if isinstance(steps, Translation):
        steps = steps.steps
    for index, step in enumerate(steps):
        if not isinstance(step, ConstraintSet):
            raise ControllerError(
                f"steps[{index}] must be a ConstraintSet, got {type(step).__name__}"
            )
    q = start_configuration(robot, scene, q_start)
    reports = []
    for index, step in enumerate(steps):
        report = execute_step(step, robot, scene, q, opts, index)
        reports.append(report)
        q = report.q_end
    return ExecutionReport(
        robot=robot.name,
        scene=scene.name,
        dt=opts.dt,
        steps=tuple(reports),
        q_final=q.copy(),
        mode=opts.mode,
    )


# -- helpers --------------------------------------------------------------------------------------
def _min_distances(
    controller: StepController, record: DistanceRecord | None
) -> tuple[PairDistance, ...]:
    """Per checked pair its smallest distance [m] over the step, closest first."""
    if record is None or controller.safety.dampers is None:
        return ()
    pairs = controller.safety.dampers.collisions.pairs
    found = [
        PairDistance(link_name(p.first), link_name(p.second), p.kind, float(d), p.safety_distance)
        for p, d in zip(pairs, record.minimum.tolist(), strict=True)
    ]
    return tuple(sorted(found, key=lambda d: d.distance))


def _fallback_events(controller: StepController, dt: float) -> tuple[MonitorEvent, ...]:
    """One event per run of consecutive cycles whose QP had no solution."""
    events = []
    last = None
    for cycle, level in controller.safety.fallbacks:
        if last is not None and cycle == last + 1:
            last = cycle
            continue
        last = cycle
        what = (
            "no joint velocity satisfies the hard constraints: zero velocity"
            if level == 0
            else (
                f"priority level {level} is infeasible under the hard constraints: the levels "
                "above it are kept"
            )
        )
        events.append(
            MonitorEvent(
                kind="fallback", constraint="controller", mode=None, time=cycle * dt, message=what
            )
        )
    return tuple(events)


def _sample(
    times: list[float],
    joints: list[np.ndarray],
    values: list[list[np.ndarray]],
    time: float,
    q: np.ndarray,
    controller: StepController,
) -> None:
    times.append(time)
    joints.append(q.copy())
    for index, store in enumerate(values):
        store.append(controller.chain_values(index).copy())


class _MonitorAdapter:
    """Feeds a :class:`StepMonitor` from the controller's states, computing any values the
    monitored constraints need that no chain provides (e.g. a constraint whose chain key
    differs from every merged chain's)."""

    def __init__(
        self,
        controller: StepController,
        monitor: StepMonitor,
        scene: Scene,
        robot: RobotModel,
        base: Pose,
    ) -> None:
        self.controller = controller
        self.monitor = monitor
        have = {chain.key for chain in controller.chains}
        self.missing = [key for key in monitor.keys if key not in have]
        self._extra: dict[ChainKey, tuple[int, Pose]] = {}
        base_inverse = base.inverse()
        for tool, obj, linkage in self.missing:
            fid = robot.frame_id(scene.robot_frame(tool))
            self._extra[(tool, obj, linkage)] = (
                fid,
                base_inverse.compose(scene.object_pose(obj)),
            )

    def observe(self, time: float, q: np.ndarray) -> None:
        controller = self.controller
        values = controller.values_by_key()
        forces = {
            chain.key: force
            for chain, force in zip(controller.chains, controller.forces, strict=True)
            if force is not None
        }
        if self._extra:
            model, data = controller._model, controller._data
            for key, (fid, (rotation, position)) in self._extra.items():
                pin.updateFramePlacement(model, data, fid)  # joints are placed by the cycle
                placement = data.oMf[fid]
                values[key] = linkage_values(
                    key[2],
                    rotation.T @ placement.rotation,
                    rotation.T @ (placement.translation - position),
                )
        self.monitor.observe(time, values, forces)
