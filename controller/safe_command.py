"""The hard constraints of a control cycle: joint limits and collision dampers, in both modes.

* ``mode="dls"`` (the default, the paper's controller): the dead-zone damped least-squares
  command is kept when it satisfies every collision damper; otherwise it is replaced by the
  closest joint velocity that satisfies them and the joint bounds (:func:`.qp.project`; its
  certified closed form :func:`.qp.project_fast` first, and only the rows the command might
  violate), so the dampers act as the highest priority above the task hierarchy.
* ``mode="qp"``: the task levels are solved by :func:`.qp.solve_lexicographic` under the same
  hard constraints.

Bounds per joint [rad/s]: ``max(−v_max, (q_lo − q)/dt) <= q̇ <= min(v_max, (q_hi − q)/dt)``.
A QP without solution falls back (zero velocity, or the last feasible level's solution) and the
cycle is recorded in :attr:`SafeCommand.fallbacks`. Near a shape, the command is finally checked
one cycle ahead with coal and scaled down (½, ¼, … 0) until no pair drops below
``min(d, d_s)`` (:meth:`.CollisionDampers.safe_fraction`): the dampers are linear, a box's edge
sliding over a cylinder at full speed is not.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from .collision import CollisionModel
from .dampers import CollisionDampers
from .parameters import DamperParameters
from .projection import PROJECTED, UNCHANGED
from .qp import HardConstraints, project, project_fast, solve_lexicographic
from .qp_kernel import joint_bounds
from .robot_model import RobotModel
from .scene import Scene

#: Slack [m/s] within which a command is taken to satisfy a damper already.
_DAMPER_SLACK = 1e-12


class SafeCommand:
    """Hard constraints of one step: ``contacts`` = (robot frame, object) pairs it may touch,
    ``compliant`` = pairs left to the spring contact model (see :class:`.CollisionModel`).

    ``dampers`` None: no collision checking (a robot without ``<collision>`` shapes, or
    collisions switched off). ``fast`` (the default): the DLS command is checked against the
    rows it might violate only (:meth:`.CollisionDampers.needed`: every other row holds by the
    approach bound), projected onto them — by the certified closed form where it applies
    (:func:`.qp.project_fast`) — and onto more if the projection might violate those; the
    result is the projection onto all rows. False: every row within reach, projected by daqp.
    """

    def __init__(
        self,
        robot: RobotModel,
        scene: Scene,
        dt: float,
        parameters: DamperParameters | None,
        contacts: tuple[tuple[str, str], ...] = (),
        compliant: tuple[tuple[str, str], ...] = (),
        *,
        fast: bool = True,
    ) -> None:
        self._q_lower = robot.q_lower
        self._q_upper = robot.q_upper
        self._v_max = robot.velocity_limit
        self._inverse_dt = 1.0 / dt
        self._dt = dt
        #: the joint bounds' terms (q_lo, q_hi [rad], v_max [rad/s], 1/dt [1/s])
        self._limits = (self._q_lower, self._q_upper, self._v_max, self._inverse_dt)
        self.dampers: CollisionDampers | None = None
        if parameters is not None and robot.geometry.ngeoms:
            model = CollisionModel(robot, scene, parameters, contacts, compliant)
            if model.pairs:
                self.dampers = CollisionDampers(model, robot.model, dt)
        nq = robot.nq
        self._no_rows = (np.zeros((0, nq)), np.zeros(0))
        #: (cycle, level) of every cycle whose QP had no solution (level 0 = nothing feasible)
        self.fallbacks: list[tuple[int, int]] = []
        self.cycle = 0
        #: the DLS command's projection: the closed form where certified (fast) or daqp
        self._fast = fast
        self._project = project_fast if fast else project

    def hard(
        self,
        q: np.ndarray,
        data: pin.Data,
        measured: bool = False,
        rows: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> HardConstraints:
        """Bounds at ``q`` and the dampers of the pairs within their activation distance
        (``rows``: those dampers' ``(G, h)`` if the caller has them)."""
        lower, upper = joint_bounds(q, self._q_lower, self._q_upper, self._v_max, self._inverse_dt)
        if rows is None:
            rows = self._no_rows
            dampers = self.dampers
            if dampers is not None:
                if not measured:
                    dampers.measure(data, q)
                if dampers.active:
                    rows = dampers.rows(data)
        return HardConstraints(lower, upper, *rows)

    def filter(self, q: np.ndarray, qdot: np.ndarray, data: pin.Data) -> np.ndarray:
        """The DLS command ``qdot`` [rad/s] (already within the bounds) made to satisfy the
        dampers: unchanged when it does, else projected (:func:`.qp.project`)."""
        self.cycle += 1
        dampers = self.dampers
        if dampers is None:
            return qdot
        dampers.measure(data, q)
        if not dampers.active:
            return qdot
        if not self._fast:  # every damper row within reach
            rows, limits = dampers.rows(data)
            if rows.shape[0] and not (rows @ qdot <= limits + _DAMPER_SLACK).all():
                qdot = self._projected(q, qdot, data, rows, limits)
            return self._look_ahead(q, qdot)
        # compiled: the approach bounds, the rows qdot might violate, the look-ahead's pairs
        needed, near = dampers.screen(q, qdot, self._dt)
        if not needed:
            return self._scaled(q, qdot, near)
        x, outcome, near_x = dampers.damped(q, qdot, data, self._limits, _DAMPER_SLACK, self._dt)
        if outcome == UNCHANGED:
            return self._scaled(q, qdot, near)
        if outcome == PROJECTED:
            return self._scaled(q, x, near_x)
        # a projection neither the closed form nor the active set certifies: the loop with daqp
        pairs, needed_limits = dampers.needed(qdot)
        rows, limits = dampers.rows(data, pairs, needed_limits)
        command, chosen = qdot, pairs.tolist()
        while True:  # the projection onto the rows it might violate, until it violates no other
            qdot = self._projected(q, command, data, rows, limits)
            more = [p for p in dampers.needed(qdot)[0].tolist() if p not in chosen]
            if not more:
                return self._look_ahead(q, qdot)
            chosen += more
            rows, limits = dampers.rows(data, np.array(chosen))

    def _scaled(self, q: np.ndarray, qdot: np.ndarray, near: int) -> np.ndarray:
        """``qdot`` scaled by :meth:`.CollisionDampers.trial_fraction` of its ``near`` pairs."""
        alpha = self.dampers.trial_fraction(q, qdot, self._dt, near)
        return qdot if alpha == 1.0 else qdot * alpha

    def _projected(
        self, q: np.ndarray, qdot: np.ndarray, data: pin.Data, rows: np.ndarray, limits: np.ndarray
    ) -> np.ndarray:
        """``qdot`` projected onto the bounds and the rows ``G q̇ <= h`` (a fallback recorded
        when they cannot all hold)."""
        result = self._project(qdot, self.hard(q, data, rows=(rows, limits)))
        if not result.feasible:
            self.fallbacks.append((self.cycle - 1, 0))
        return result.velocity

    def _look_ahead(
        self, q: np.ndarray, qdot: np.ndarray, approach: np.ndarray | None = None
    ) -> np.ndarray:
        """``qdot`` scaled by :meth:`.CollisionDampers.safe_fraction` (1 when nothing is near);
        ``approach`` its approach bounds if known."""
        if self.dampers is None:
            return qdot
        alpha = self.dampers.safe_fraction(q, qdot, self._dt, approach)
        return qdot if alpha == 1.0 else qdot * alpha

    def solve(
        self,
        q: np.ndarray,
        levels: Sequence[tuple[np.ndarray, np.ndarray]],
        damping: float,
        secondary: np.ndarray | None,
        data: pin.Data,
        extra: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> np.ndarray:
        """The QP mode's command [rad/s] for the weighted ``levels`` ``(W J, W ẏ)``; ``extra``
        more hard rows ``G q̇ <= h`` (the plan's hard axis ranges, :mod:`.hard_ranges`)."""
        self.cycle += 1
        hard = self.hard(q, data)
        if extra is not None and extra[1].size:
            hard = hard._replace(
                G=np.vstack((hard.G, extra[0])), h=np.concatenate((hard.h, extra[1]))
            )
        result = solve_lexicographic(levels, hard, damping, secondary)
        if not result.feasible:
            self.fallbacks.append((self.cycle - 1, result.level or 0))
        if self.dampers is None or not self.dampers.active:
            return result.velocity
        return self._look_ahead(q, result.velocity)

    @property
    def distances(self) -> np.ndarray:
        """Signed distances [m] of the checked pairs at the last cycle (empty: none checked)."""
        return self.dampers.distances if self.dampers is not None else np.zeros(0)
