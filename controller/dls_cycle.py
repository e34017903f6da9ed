"""The dead-zone mode's solve (the paper's): damped least squares by priority level.

The chains' rows are stacked by priority level (0 = highest) and solved with joint-limit
avoidance (Eq. 4) in the null space (Eq. 5, :func:`~.solver.solve`); the joint velocity is
then scaled to the velocity limits and clamped to the position limits. The collision dampers
act afterwards (:class:`~.safe_command.SafeCommand`).

:meth:`DlsCycle.fast` does the arithmetic of :func:`~.solver.solve`,
:func:`~.joint_limits.scale_to_velocity_limits` and
:func:`~.joint_limits.clamp_to_position_limits` without re-validating their inputs every
cycle, in compiled kernels (:mod:`.dls_kernel`): one priority level with damping > 0 is solved
by the kernel of :func:`~.solver.solve_rows` through the smaller Gram matrix (its
eigen-decomposition only while some joint is inside an Eq. 4 band), Eq. 4, the scaling and the
clamp in the same call. Several levels, or damping 0, go through :func:`~.solver.solve`.
:meth:`DlsCycle.reference` calls the checked reference functions as they are.
"""

from __future__ import annotations

import numpy as np

from .chain_rows import ChainRows
from .dls_kernel import dls_command, limit_velocity, limited
from .joint_limits import (
    clamp_to_position_limits,
    joint_limit_velocity,
    scale_to_velocity_limits,
)
from .options import ExecutionOptions
from .posture import posture_rows
from .robot_model import RobotModel
from .solver import TaskLevel, solve
from .step_setup import LimitTerms


class DlsCycle:
    """The DLS solve of one step: ``levels`` are the priority levels' row ranges ``(a, b)``."""

    def __init__(
        self,
        robot: RobotModel,
        options: ExecutionOptions,
        levels: tuple[tuple[int, int], ...],
    ) -> None:
        self.options = options
        self.levels = levels
        self.nq = robot.nq
        self._q_lower, self._q_upper = robot.q_lower, robot.q_upper
        self._v_max = robot.velocity_limit
        self._inverse_dt = 1.0 / options.dt
        self._damping = options.damping
        #: the posture task's rows (:mod:`.posture`), below the lowest level's; None: none
        self.posture = posture_rows(options.posture, robot.nq)
        #: several levels or no damping: the general solver on the stacked arrays
        self.general = len(levels) > 1 or options.damping == 0
        limits = LimitTerms(robot, options)
        avoidance = limits.avoidance
        #: dls_command's per-joint arrays (limits, Eq. 4's d and h/d², 1/v_max) and 1/dt
        self._kernel_terms = (
            self._q_lower,
            self._q_upper,
            avoidance.activation_distance,
            avoidance.scale,
            1.0 / self._v_max,
            self._inverse_dt,
        )
        #: the terms of a fused evaluation and solve (:meth:`.ChainRows.evaluate_command`)
        self.solve_terms = (self._damping, *self._kernel_terms)
        #: one full-speed cycle is longer than the Eq. 4 band: the clamp may act anywhere
        self.clamp_always = limits.clamp_always

    def _task_levels(self, rows: ChainRows, q: np.ndarray) -> list[TaskLevel]:
        levels = [
            TaskLevel(rows.jacobian[a:b], rows.velocity[a:b], rows.weights[a:b])
            for a, b in self.levels
        ]
        if self.posture is not None and levels:
            levels[-1] = self.posture.level(levels[-1], q)
        return levels

    def fast(self, q: np.ndarray, rows: ChainRows) -> np.ndarray:
        """q̇ [rad/s] at ``q`` [rad] from the rows of a fast evaluation (fused arithmetic)."""
        if self.general:
            rows.fill_arrays()
            secondary = self.fast_secondary(q)
            qdot = solve(self._task_levels(rows, q), self.nq, secondary, self._damping)
            terms = self._kernel_terms
            return limited(q, qdot, terms[0], terms[1], terms[4], terms[5])
        # the one level's rows of weight > 0, A = W J and b = W ẏ, solved through the smaller
        # Gram matrix (solver.solve_rows equals solver.solve here), in one compiled kernel
        if rows.force_chains:
            weights = rows.weights
            active = np.flatnonzero(weights)
            matrix = rows.jacobian[active] * weights[active, None]
            target = weights[active] * rows.velocity[active]
        else:
            matrix, target = rows.batch.rows, rows.batch.targets
        if self.posture is not None:
            matrix, target = self.posture.append(matrix, target, q)
        return dls_command(matrix, target, self._damping, q, *self._kernel_terms)

    def fast_secondary(self, q: np.ndarray) -> np.ndarray | None:
        """Eq. 4's velocity [rad/s] at ``q`` (unchecked, as :meth:`fast`; compiled,
        :func:`.dls_kernel.limit_velocity`); None where it is 0 (no joint inside its band)."""
        secondary, in_band = limit_velocity(q, *self._kernel_terms[:4])
        return secondary if in_band else None

    def secondary(self, q: np.ndarray) -> np.ndarray:
        """Eq. 4's joint-limit avoidance velocity [rad/s] at ``q`` (checked reference)."""
        opts = self.options
        return joint_limit_velocity(
            q, self._q_lower, self._q_upper, opts.joint_limit_distance, opts.joint_limit_velocity
        )

    def reference(self, q: np.ndarray, rows: ChainRows) -> np.ndarray:
        """The cycle through the checked reference functions (``fast=False``)."""
        opts = self.options
        qdot = solve(self._task_levels(rows, q), self.nq, self.secondary(q), opts.damping)
        qdot = scale_to_velocity_limits(qdot, self._v_max)
        return clamp_to_position_limits(q, qdot, self._q_lower, self._q_upper, opts.dt)
