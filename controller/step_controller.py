"""One step's controller: :meth:`StepController.command` is one control cycle.

For every step (a :class:`symbolink.core.ConstraintSet`) one :class:`~.task.ChainTask` is built
per chain (:mod:`.step_setup`). Every control cycle of ``dt`` [s]:

1. the chains are evaluated at ``q`` as stacked rows (:mod:`.chain_rows`: kinematics once, each
   tool pose in its object's frame, Eq. 2a/2b per axis);
2. the rows are solved — in the dead-zone mode (the default, the paper's) by damped least
   squares per priority level with joint-limit avoidance in the null space, scaled to the
   velocity limits and clamped to the position limits (:mod:`.dls_cycle`); in QP mode by a
   lexicographic QP under hard joint and collision constraints (:mod:`.qp`);
3. the command is made to satisfy the joint bounds and collision dampers
   (:mod:`.safe_command`). Joint limits are never crossed and velocity limits never exceeded.

Kinematics are computed in the robot's base frame; the scene's object poses and contact
surfaces are moved into that frame once per step (the scene's ``base`` pose mounts the robot).
"""

from __future__ import annotations

import math

import numpy as np
from symbolink.core import ConstraintSet

from .chain_rows import ChainRows
from .dls_cycle import DlsCycle
from .errors import ControllerError
from .hard_ranges import HardRanges
from .monitoring import ChainKey
from .options import ExecutionOptions
from .report import ChainReport, RankFinding
from .robot_model import RobotModel
from .safe_command import SafeCommand
from .scene import Scene
from .step_reports import chain_reports, rank_findings
from .step_setup import build_chains, contact_pairs, priority_levels, spring_pairs
from .task import ChainState
from .tool_motion import tool_terms

_FLOAT64 = np.dtype(np.float64)  # numpy's dtype objects of the builtin types are singletons


class StepController:
    """The controller of one step: :meth:`command` is one control cycle.

    Chains are stored by priority level (level 0 first); their rows are stacked
    (:attr:`rows`, a :class:`~.chain_rows.ChainRows`). ``fast=True`` (the default) evaluates
    all chains in one batch pass and solves with the fused arithmetic of
    :meth:`~.dls_cycle.DlsCycle.fast` (inputs checked once, here); ``fast=False`` calls the
    reference functions as they are — what the tests compare the fast path against.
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
        self.options = opts = options or ExecutionOptions()
        self.fast = fast
        #: the robot's model and this controller's own Pinocchio data (placed by each cycle)
        self.model = robot.model
        self.data = robot.model.createData()
        self.nq = robot.nq
        self._q_shape = (robot.nq,)
        chains, frame_ids = build_chains(step, robot, scene, opts)
        self.chains = chains
        self.rows = ChainRows(self.model, self.data, chains, frame_ids)
        #: the dead-zone mode's solve (levels as row ranges)
        self.cycle = DlsCycle(robot, opts, priority_levels(chains))
        self._qp_rows = self._qp_level_rows()
        #: the common dead-zone cycle (one level, no posture, no force rows, compiled kinds):
        #: the rows and their solve in one compiled call
        self._fused = (
            fast
            and opts.mode != "qp"
            and bool(chains)
            and not self.rows.force_chains
            and self.rows.batch.compiled
            and not self.cycle.general
            and self.cycle.posture is None
        )
        #: the plan's hard axis ranges (QP mode only)
        self.hard_ranges = HardRanges(chains, opts.dt)
        self._states: tuple[ChainState, ...] | None = None
        #: joint bounds and collision dampers (both modes); the chains' tools may touch their
        #: objects (and what those rest on)
        self.safety = self._safety(scene)

    def _safety(self, scene: Scene) -> SafeCommand:
        """The joint bounds and collision dampers of this step; the tool frames' motion bounds
        the dampers' look-ahead (.tool_motion)."""
        opts, step = self.options, self.step
        safety = SafeCommand(
            self.robot,
            scene,
            opts.dt,
            opts.dampers if opts.collisions else None,
            contact_pairs(step, scene),
            spring_pairs(step, scene),
            fast=self.fast,
        )
        dampers = safety.dampers
        if dampers is not None:
            rows = self.rows
            dampers.tools = tool_terms(
                self.model, dampers.collisions.geometry, rows.frame_ids, rows.tool_pose,
                rows.tool_jacobian,
            )  # fmt: skip
        return safety

    def _qp_level_rows(self) -> list[np.ndarray | None]:
        """Per priority level, the batch's rows (indices) that belong to it; ``[None]`` when
        one level takes all of them (no copy each cycle)."""
        important = self.rows.batch.important  # the stacked row of each of the batch's rows
        rows: list[np.ndarray | None] = [
            np.flatnonzero((important >= a) & (important < b)) for a, b in self.cycle.levels
        ]
        if len(rows) == 1 and rows[0].size == important.size:
            return [None]
        return rows

    # -- one cycle ------------------------------------------------------------------------------
    def _checked(self, q: np.ndarray) -> np.ndarray:
        """``q`` if it is a finite float array of shape (nq,); else converted or refused."""
        # q·q is finite only if every entry is (NaN and ±inf propagate; a huge finite q whose
        # square overflows takes the checked path, which accepts it)
        if (
            q.__class__ is np.ndarray
            and q.shape == self._q_shape
            and q.dtype is _FLOAT64
            and math.isfinite(q.dot(q))
        ):
            return q
        return self.robot.check_configuration(q)

    def _evaluate(self, q: np.ndarray) -> np.ndarray:
        q = self._checked(q)
        self._states = None
        self.rows.evaluate(q, self.fast)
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
        if self._fused:
            q = self._checked(q)
            self._states = None
            qdot = self.rows.evaluate_command(q, self.cycle.solve_terms)
            return self.safety.filter(q, qdot, self.data)
        q = self._evaluate(q)
        if self.options.mode == "qp":
            return self._command_qp(q)
        if not self.fast:
            return self.safety.filter(q, self.cycle.reference(q, self.rows), self.data)
        return self.safety.filter(q, self.cycle.fast(q, self.rows), self.data)

    def _command_qp(self, q: np.ndarray) -> np.ndarray:
        """The QP mode's cycle: the levels' weighted rows under the hard constraints."""
        rows = self.rows
        if self.fast and not rows.force_chains:  # the batch's rows of the important axes
            matrix, target = rows.batch.rows, rows.batch.targets
            levels = [
                (matrix, target) if index is None else (matrix[index], target[index])
                for index in self._qp_rows
            ]
        else:
            rows.fill_arrays()
            weights = rows.weights
            levels = [
                (weights[a:b, None] * rows.jacobian[a:b], weights[a:b] * rows.velocity[a:b])
                for a, b in self.cycle.levels
            ]
        if self.cycle.posture is not None and levels:  # below the lowest level's rows
            levels[-1] = self.cycle.posture.append(*levels[-1], q)
        secondary = self.cycle.fast_secondary(q) if self.fast else self.cycle.secondary(q)
        extra = self.hard_ranges.rows(rows) if self.hard_ranges else None
        return self.safety.solve(q, levels, self.options.damping, secondary, self.data, extra)

    # -- what the last cycle saw ------------------------------------------------------------------
    @property
    def states(self) -> tuple[ChainState, ...]:
        """The chains' states at the configuration last evaluated (copies, in chain order)."""
        if self._states is None:
            self._states = self.rows.states()
        return self._states

    @property
    def complete(self) -> bool:
        """Whether every important axis of every chain held at the last evaluated configuration."""
        return self.rows.complete

    @property
    def forces(self) -> tuple[np.ndarray | None, ...]:
        """Measured forces (6,) on each chain's virtual joints (None: chain without force)."""
        return tuple(self.rows.forces)

    def chain_values(self, index: int) -> np.ndarray:
        """The six values [m]/[rad] of chain ``index`` at the last evaluated configuration."""
        return self.rows.chain_values(index)

    def values_by_key(self) -> dict[ChainKey, np.ndarray]:
        """The last values of each chain by (tool, object, linkage), for monitoring."""
        return self.rows.values_by_key()

    # -- reports ----------------------------------------------------------------------------
    def rank_test(self, rng: np.random.Generator) -> tuple[RankFinding, ...]:
        """Eq. 7 for every pair of chains on different reference objects, at random q."""
        return rank_findings(self, rng)

    def chain_reports(self) -> tuple[ChainReport, ...]:
        """Every chain's important axes at the last evaluated configuration."""
        return chain_reports(self)
