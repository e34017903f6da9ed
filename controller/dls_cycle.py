"""The dead-zone mode's solve (the paper's): damped least squares by priority level.

The chains' rows are stacked by priority level (0 = highest) and solved with joint-limit
avoidance (Eq. 4) in the null space (Eq. 5, :func:`~.solver.solve`); the joint velocity is
then scaled to the velocity limits and clamped to the position limits. The collision dampers
act afterwards (:class:`~.safe_command.SafeCommand`).

:meth:`DlsCycle.fast` does the arithmetic of :func:`~.solver.solve`,
:func:`~.solver.scale_to_velocity_limits` and :func:`~.solver.clamp_to_position_limits` without
re-validating their inputs every cycle, in a fused form: one priority level with damping > 0
is solved by :func:`~.solver.solve_rows` through the smaller Gram matrix (its
eigen-decomposition only while some joint is inside an Eq. 4 band); the position clamp runs
only on joints within one full-speed cycle of a limit (it cannot change any other). Several
levels, or damping 0, go through :func:`~.solver.solve`. :meth:`DlsCycle.reference` calls the
checked reference functions as they are.
"""

from __future__ import annotations

import operator

import numpy as np

from .chain_rows import ChainRows
from .dls_kernel import dls_command
from .joint_limits import (
    clamp_to_position_limits,
    joint_limit_term,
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
        self._inverse_v_max_list = (1.0 / self._v_max).tolist()
        self._inverse_dt = 1.0 / options.dt
        self._damping = options.damping
        #: the posture task's rows (:mod:`.posture`), below the lowest level's; None: none
        self.posture = posture_rows(options.posture, robot.nq)
        #: several levels or no damping: the general solver on the stacked arrays
        self.general = len(levels) > 1 or options.damping == 0
        limits = LimitTerms(robot, options)
        self._bands = limits.bands
        self._limit_terms = limits.terms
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
            values = q.tolist()
            secondary, clamp = None, ()
            if self._in_band(values):
                secondary, clamp = self._limit_velocity(values)
            rows.fill_arrays()
            qdot = solve(self._task_levels(rows, q), self.nq, secondary, self._damping)
            return self._limited(q, qdot, clamp)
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

    def _limited(
        self, q: np.ndarray, qdot: np.ndarray, clamp: list[tuple[int, float, float]] | tuple
    ) -> np.ndarray:
        """scale_to_velocity_limits, then clamp_to_position_limits: the clamp can only act on
        the joints within one full-speed cycle of a limit (``clamp``: index, lowest, highest
        [rad/s])."""
        ratio = max(map(operator.mul, map(abs, qdot.tolist()), self._inverse_v_max_list))
        if ratio > 1.0:
            qdot /= ratio
        if self.clamp_always:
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

    def _in_band(self, values: list[float]) -> bool:
        """Whether some joint at ``values`` [rad] is inside its Eq. 4 band."""
        for value, (lower, upper) in zip(values, self._bands, strict=True):
            if value < lower or value > upper:
                return True
        return False

    def fast_secondary(self, q: np.ndarray) -> np.ndarray | None:
        """Eq. 4's velocity [rad/s] at ``q`` (unchecked, as :meth:`fast`); None where it is 0
        (no joint inside its band)."""
        values = q.tolist()
        return self._limit_velocity(values)[0] if self._in_band(values) else None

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
