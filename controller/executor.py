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
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from symbolink.core import LINEAR_AXES, ConstraintSet, LinkageConstraint, Translation

from .contact import SpringContact, chain_forces
from .errors import ControllerError
from .joint_limits import JointLimitAvoidance, joint_limit_velocity
from .linkage import linkage_values, linkage_values_and_jacobian
from .monitoring import ChainKey, StepMonitor, constraint_label
from .range_control import range_spec
from .rank_test import rank_conflict
from .report import (
    AxisReport,
    ChainReport,
    ExecutionReport,
    FailureReason,
    RankFinding,
    StepReport,
    Trajectory,
)
from .robot_model import RobotModel
from .scene import Pose, Scene
from .solver import TaskLevel, _keep, clamp_to_position_limits, scale_to_velocity_limits, solve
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
    * ``contact_stiffness`` k [N/m] of contact surfaces that give none.
    * ``seed`` of the rank test's random configurations; ``rank_samples`` per step (0 = off);
      ``rank_tolerance`` its relative singular-value threshold.
    * ``record_every`` [s]: trajectory sampling period (None = no trajectory, 0 = every cycle).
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

    def __post_init__(self) -> None:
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

    Chains are stored by priority level (level 0 first); their rows are stacked into
    preallocated arrays. Pinocchio's kinematics run once per cycle
    (``computeJointJacobians`` + ``updateFramePlacements``, then ``getFrameJacobian`` per tool
    frame); frame ids, object poses and rotation blocks are precomputed.

    ``fast=True`` (the default) evaluates the chains and the solver in a fused form that does
    the same arithmetic as :meth:`symbolink.controller.task.ChainTask.evaluate`,
    :func:`~symbolink.controller.solver.solve` (single level, no active joint-limit term),
    :func:`~symbolink.controller.solver.scale_to_velocity_limits` and
    :func:`~symbolink.controller.solver.clamp_to_position_limits` without re-validating their
    inputs every cycle (inputs are checked once, here). ``fast=False`` calls those functions
    as they are — the reference the tests compare the fast path against. Chains with a force
    range always go through ``ChainTask.evaluate``.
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

        rows = 6 * len(chains)
        self._values = np.zeros(rows)
        self._jacobian = np.zeros((rows, nq))
        self._velocity = np.zeros(rows)
        self._weights = np.zeros(rows)
        self._satisfied = np.ones(rows, dtype=bool)
        self._offset = np.zeros(rows)
        self._complete = rows == 0
        self._tool_rotation = [np.eye(3) for _ in frame_ids]
        self._tool_position = [np.zeros(3) for _ in frame_ids]
        self._tool_jacobian = [np.zeros((6, nq)) for _ in frame_ids]
        self._forces: list[np.ndarray | None] = [None] * len(chains)
        if chains:
            # the chains' ranges stacked into one checked RangeSpec (margins already effective)
            tasks = [c.task for c in chains]
            self._spec = range_spec(
                np.concatenate([t.spec.lo for t in tasks]),
                np.concatenate([t.spec.hi for t in tasks]),
                np.concatenate([t.spec.margin for t in tasks]),
                np.concatenate([t.spec.angular for t in tasks]),
            )
            self._importance = np.concatenate([t.importance for t in tasks])
            self._gain = np.concatenate([t.gain for t in tasks]) * self._importance
            tolerance = np.concatenate(
                [np.where(t.spec.angular, t.angular_tolerance, t.linear_tolerance) for t in tasks]
            )
            self._satisfied_lo = self._spec.lo - tolerance
            self._satisfied_hi = self._spec.hi + tolerance
            self._unimportant = self._importance <= 0
        self._joint_limits = JointLimitAvoidance(
            self._q_lower, self._q_upper, opts.joint_limit_distance, opts.joint_limit_velocity
        )
        self._states: tuple[ChainState, ...] | None = None

    # -- one cycle ------------------------------------------------------------------------------
    def _kinematics(self, q: np.ndarray) -> None:
        model, data = self._model, self._data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for slot, fid in enumerate(self._frame_ids):
            placement = data.oMf[fid]
            self._tool_rotation[slot] = placement.rotation
            self._tool_position[slot] = placement.translation
            self._tool_jacobian[slot] = pin.getFrameJacobian(model, data, fid, _LWA)

    def _measure_force(self, index: int, rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
        chain = self.chains[index]
        if not chain.contacts:
            return np.zeros(6)
        position_base = self._tool_position[chain.slot]
        force_base = np.zeros(3)
        for contact in chain.contacts:
            force_base -= contact.force_on_tool(position_base)
        if not force_base.any():
            return np.zeros(6)
        return chain_forces(
            chain.constraint.linkage, rotation, position, chain.rotation_t.T, force_base
        )

    def _evaluate_reference(self) -> None:
        for index, chain in enumerate(self.chains):
            rotation = chain.rotation_t @ self._tool_rotation[chain.slot]
            position = chain.rotation_t @ (self._tool_position[chain.slot] - chain.position)
            jacobian = chain.block @ self._tool_jacobian[chain.slot]
            has_force = chain.constraint.has_force
            force = self._measure_force(index, rotation, position) if has_force else None
            self._forces[index] = force
            self._store(chain.rows, chain.task.evaluate(rotation, position, jacobian, force))
        self._complete = bool(self._satisfied.all())

    def _evaluate_fast(self) -> None:
        values, jacobian = self._values, self._jacobian
        tool_rotation, tool_position = self._tool_rotation, self._tool_position
        tool_jacobian = self._tool_jacobian
        for chain in self.chains:
            slot = chain.slot
            rotation = chain.rotation_t @ tool_rotation[slot]
            position = chain.rotation_t @ (tool_position[slot] - chain.position)
            chain_values, linkage_jacobian = linkage_values_and_jacobian(
                chain.task.linkage, rotation, position
            )
            values[chain.rows] = chain_values
            np.matmul(linkage_jacobian, chain.block @ tool_jacobian[slot], out=jacobian[chain.rows])
        # Eq. 2a/2b and the completion test over all stacked axes at once (as ChainTask.evaluate)
        spec = self._spec
        measured = spec.measure(values)
        self._velocity[:] = spec.velocity(measured, self._gain)
        np.multiply(spec.weight(measured), self._importance, out=self._weights)
        satisfied = self._satisfied
        np.logical_and(
            measured >= self._satisfied_lo, measured <= self._satisfied_hi, out=satisfied
        )
        np.logical_or(satisfied, self._unimportant, out=satisfied)
        if self._force_chains:
            for index in self._force_chains:
                chain = self.chains[index]
                rotation = chain.rotation_t @ tool_rotation[chain.slot]
                position = chain.rotation_t @ (tool_position[chain.slot] - chain.position)
                force = self._measure_force(index, rotation, position)
                self._forces[index] = force
                relative = chain.block @ tool_jacobian[chain.slot]
                self._store(chain.rows, chain.task.evaluate(rotation, position, relative, force))
        self._complete = bool(satisfied.all())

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

    def evaluate(self, q: np.ndarray) -> tuple[ChainState, ...]:
        """Every chain's state at ``q`` [rad] (values, task Jacobian, desired ẏ, weights)."""
        q = self._checked(q)
        self._kinematics(q)
        self._states = None
        if not self.chains:
            self._complete = True
        elif self.fast:
            self._evaluate_fast()
        else:
            self._evaluate_reference()
        return self.states

    def command(self, q: np.ndarray) -> np.ndarray:
        """One control cycle: the joint velocity q̇ [rad/s] (nq,) to apply for ``dt`` at ``q``.

        Within the velocity limits, and such that ``q + q̇ dt`` stays within the position
        limits. After the call, :attr:`states` and :attr:`complete` describe ``q``.
        """
        q = self._checked(q)
        self._kinematics(q)
        self._states = None
        opts = self.options
        if not self.chains:
            self._complete = True
        elif self.fast:
            self._evaluate_fast()
        else:
            self._evaluate_reference()
        if not self.fast:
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

        near_limit = (q < self._activation_lower).any() or (q > self._activation_upper).any()
        if len(self._levels) == 1 and opts.damping > 0:
            # solve() for one level, damped: q̇ = (AᵀA + λ²I)⁻¹ Aᵀ W ẏ with A = W J, plus the
            # joint-limit term projected into the null space of A (Eq. 5, solver's projector)
            weights = self._weights
            rows = weights[:, None] * self._jacobian
            damping_sq = opts.damping * opts.damping
            if not rows.any():
                qdot = self._joint_limits(q) if near_limit else np.zeros(self.nq)
            elif not near_limit:
                hessian = rows.T @ rows
                hessian.flat[:: self.nq + 1] += damping_sq
                qdot = np.linalg.solve(hessian, rows.T @ (weights * self._velocity))
            else:
                eigenvalues, vectors = np.linalg.eigh(rows.T @ rows)
                target = vectors.T @ (rows.T @ (weights * self._velocity))
                keep = _keep(eigenvalues, opts.damping)
                secondary = vectors.T @ self._joint_limits(q)
                qdot = vectors @ (target / (eigenvalues + damping_sq) + keep * secondary)
        else:
            levels = [
                TaskLevel(self._jacobian[a:b], self._velocity[a:b], self._weights[a:b])
                for a, b in self._levels
            ]
            secondary = self._joint_limits(q) if near_limit else None
            qdot = solve(levels, self.nq, secondary, opts.damping)
        # scale_to_velocity_limits, then clamp_to_position_limits
        ratio = (np.abs(qdot) * self._inverse_v_max).max()
        if ratio > 1.0:
            qdot = qdot / ratio
        lowest = np.minimum((self._q_lower - q) * self._inverse_dt, 0.0)
        highest = np.maximum((self._q_upper - q) * self._inverse_dt, 0.0)
        return np.minimum(np.maximum(qdot, lowest), highest)

    # -- what the last cycle saw ------------------------------------------------------------------
    @property
    def states(self) -> tuple[ChainState, ...]:
        """The chains' states at the configuration last evaluated (copies, in chain order)."""
        if self._states is None:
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
        return self._values[self.chains[index].rows]

    def values_by_key(self) -> dict[ChainKey, np.ndarray]:
        """The last values of each chain by (tool, object, linkage), for monitoring."""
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
        robot=robot.name, scene=scene.name, dt=opts.dt, steps=tuple(reports), q_final=q.copy()
    )


# -- helpers --------------------------------------------------------------------------------------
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
            data = controller._data
            for key, (fid, (rotation, position)) in self._extra.items():
                placement = data.oMf[fid]
                values[key] = linkage_values(
                    key[2],
                    rotation.T @ placement.rotation,
                    rotation.T @ (placement.translation - position),
                )
        self.monitor.observe(time, values, forces)
