"""Per cycle: coal's distances of the checked pairs, their velocity dampers, and what a step saw.

See :mod:`.collision` for the pairs and the damper's form. Distances are signed [m] (negative:
penetration depth); the damper rows are ``G q̇ <= h`` with ``G`` (k, nq) [m/rad] and ``h`` (k,)
[m/s], one row per pair closer than the influence distance.

Which pairs are measured each cycle (a conservative broad phase): no point of a shape moves
further than ``Σ_j L_j |Δq_j|`` when the joints move by ``Δq``, with ``L_j`` [m] a bound on
the distance from joint j to any point of that shape (0 for a joint that does not carry it;
segment lengths + the distance to the centre of the shape's bounding sphere and its radius,
configuration-independent). Two
shapes therefore approach by at most ``Σ_j R_pj |Δq_j|`` with ``R_pj = L_j(a) + L_j(b)`` the
pair's reach (a (pairs, nv) matrix, computed once). A pair measured at distance ``d`` is
measured again only once its accumulated motion bound reaches ``d − d_a``, with
``d_a = d_i + step_reach`` its activation distance (``step_reach`` = ``R_p · v_max dt``, the
largest approach of that pair in one cycle at the velocity limits); until then it cannot be
inside ``d_a``. Pairs inside ``d_a`` are measured every cycle, so every damper acts on a fresh
distance and every penetration is seen; a pair farther away keeps its last measured value.
Damper rows are set up for the pairs within ``d_a`` (a handful: the others cannot come within
``d_i`` in one cycle), and of those only for the ones a command might violate
(:meth:`CollisionDampers.needed`: ``|G_p q̇| <= R_p |q̇|``, so ``R_p |q̇| <= h_p`` satisfies the
row whatever the witness points).

The damper rows are computed from the joint Jacobians of ``computeJointJacobians`` (world =
base frame) in one vectorised product: for a witness point ``p`` on a shape carried by joint
``a``, ``nᵀ J_p = (nᵀ J_lin + (p × n)ᵀ J_ang) ⊙ m_a`` with ``m_a`` the mask of the joints that
move joint ``a`` (its support). A scene object's witness point moves with no joint: the rows
of robot-object pairs need witness point 1 only.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .collision import PENETRATION_TOLERANCE, CollisionModel
from .damper_kernel import (
    active_pairs,
    approach_bounds,
    damper_limits,
    damper_rows,
    due_pairs,
    near_pairs,
    needed_pairs,
    screen,
)
from .distance_record import DistanceRecord as DistanceRecord  # re-exported (run.py)
from .pair_queries import PairQueries
from .projection import damped_command
from .shape_reach import shape_reach, support_masks
from .tool_motion import no_tool_terms

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_NO_VIEW = np.zeros(1)  # damped_command's view argument where there is none (stride 0)
_NO_VIEW.flags.writeable = False


class CollisionDampers:
    """Distances and damper rows of a :class:`CollisionModel` on a Pinocchio model."""

    def __init__(self, collisions: CollisionModel, model: pin.Model, dt: float = 0.005) -> None:
        self.collisions = collisions
        self._model = model
        self._geometry = collisions.geometry
        self._geometry_data = pin.GeometryData(collisions.geometry)
        parameters = collisions.parameters
        self._influence = parameters.influence_distance
        self._safety = collisions.safety
        #: ξ / (d_i − d_s) [1/s] per pair: h = ξ (d − d_s) / (d_i − d_s)
        self._gain_per_span = parameters.gain / np.maximum(
            parameters.influence_distance - collisions.safety, 1e-9
        )
        self._no_rows = np.zeros((0, model.nv))
        self._no_rows.flags.writeable = False
        self.size = len(collisions.pairs)
        #: the signed distances [m] of the last :meth:`measure`, per pair
        self.distances = np.full(self.size, np.inf)
        shapes = shape_reach(model, collisions.geometry)
        joints = np.array(collisions.joints, dtype=np.intp).reshape(-1, 2)
        pair_ids = [(c.first, c.second) for c in collisions.geometry.collisionPairs]
        #: R (pairs, nv) [m]: two shapes approach by at most R |Δq| (module docstring)
        self.pair_reach = np.array([shapes[i] + shapes[j] for i, j in pair_ids]).reshape(
            self.size, model.nv
        )
        #: the look-ahead's tool-frame bound's terms (:func:`.tool_motion.tool_terms`; none yet)
        self.tools = no_tool_terms(self.size, model.nv)
        #: [m] per pair, the largest approach in one cycle of ``dt`` [s] at the velocity limits;
        #: a damper row is set up for every pair closer than d_i plus this, so that no pair can
        #: pass from outside the rows into a penetration between two cycles
        self.step_reach = self.pair_reach @ np.asarray(model.velocityLimit) * dt
        self._activation = self._influence + self.step_reach
        support = support_masks(model)
        #: (pairs, 2, nv): 1 on the joints that move shape 1, shape 2 of each pair
        self._masks = np.stack((support[joints[:, 0]], support[joints[:, 1]]), axis=1)
        #: per pair: its second shape moves with no joint (a scene object; G has no J_p2 term)
        self._static_second = ~self._masks[:, 1].any(axis=1)
        self._last_q: np.ndarray | None = None
        self._moved = np.zeros(self.size)  # motion bound [m] since each pair's measurement
        self._slack = np.zeros(self.size)  # d − d_a [m] at that measurement
        self._active = np.zeros(0, dtype=np.intp)  # the pairs with d < d_a
        self._active_count = 0
        #: how many pair distances were computed (the broad phase's work), for tests and benches
        self.queries = 0
        self._normals = np.zeros((self.size, 3))  # rows()'s buffers
        self._points = np.zeros((2 * self.size, 3))
        self._trial_data = model.createData()  # the look-ahead of safe_fraction, its buffers
        self._trial_q = np.zeros(model.nq)
        self._near = np.zeros(self.size, dtype=np.intp)
        self._floors = np.zeros(self.size)
        self._approach = np.zeros(self.size)  # screen()'s approach bounds [m/s]
        self._trial_geometry = pin.GeometryData(collisions.geometry)
        self._queries = PairQueries(collisions.geometry, self._geometry_data)

    def measure(self, data: pin.Data, q: np.ndarray | None = None) -> np.ndarray:
        """Every pair's signed distance [m] at the joint placements in ``data`` (``oMi`` set).

        With ``q`` [rad] (the configuration of ``data``), only the pairs the broad phase flags
        are computed (module docstring); without it, all of them.
        """
        if not self.size:
            return self.distances
        last = self._last_q
        if q is None or last is None:
            pin.updateGeometryPlacements(self._model, data, self._geometry, self._geometry_data)
            self.distances = self._queries.all()
            self._moved[:] = 0.0
            self.queries += self.size
        else:  # the broad phase (compiled): moved += R |q − last|, due where moved >= slack
            due = due_pairs(self.pair_reach, q, last, self._moved, self._slack)
            count = due.shape[0]
            if not count:  # no distance changed: the active pairs and slacks are the last ones
                return self.distances
            pin.updateGeometryPlacements(self._model, data, self._geometry, self._geometry_data)
            self._queries.some(due, self.distances)
            self.queries += count
        self._active = active_pairs(self.distances, self._activation, self._slack)
        self._active_count = self._active.shape[0]
        if q is None:
            self._last_q = None
        elif last is None:
            self._last_q = q.copy()
        return self.distances

    @property
    def active_count(self) -> int:
        """How many pairs are within their activation distance d_i + :attr:`step_reach`."""
        return self._active_count

    @property
    def active_pairs(self) -> np.ndarray:
        """The pairs (indices) within d_i + :attr:`step_reach` at the last :meth:`measure`."""
        return self._active

    @property
    def active(self) -> bool:
        """Whether some pair is within d_i + :attr:`step_reach` (its damper row is set up)."""
        return self._active_count > 0

    def safe_fraction(
        self, q: np.ndarray, qdot: np.ndarray, dt: float, approach: np.ndarray | None = None
    ) -> float:
        """The largest α of 1, ½, ¼, …, 1/16 (else 0) such that after ``q + α q̇ dt`` every pair
        the command can reach keeps ``d' >= min(d, d_s) − 1e-6`` [m], measured by coal at that
        configuration (the damper rows are linear; near a shape's edge or at full speed the
        true distance can drop faster than they predict). Scaling q̇ keeps every bound.
        ``approach``: :meth:`approach_bound` of ``qdot`` [m/s] if the caller has it."""
        # only a pair closer to its floor than the command's rigorous one-cycle approach bound
        # (R |Δq|, chords included) can end below it: d − floor = max(d − d_s, 0) + 1e-6
        if approach is None:
            approach = self.approach_bound(qdot)
        count = near_pairs(
            self.distances, self._safety, approach, dt, PENETRATION_TOLERANCE, q, qdot,
            self._near, self._floors, self._trial_q, *self.tools,
        )  # fmt: skip
        return self.trial_fraction(q, qdot, dt, count)

    def trial_fraction(self, q: np.ndarray, qdot: np.ndarray, dt: float, count: int) -> float:
        """:meth:`safe_fraction` once its ``count`` near pairs, their floors and the trial
        configuration ``q + dt q̇`` [rad] are in the buffers (``near_pairs``, :meth:`screen`)."""
        if not count:
            return 1.0
        model, data, trial_q = self._model, self._trial_data, self._trial_q
        geometry, trial, compute = self._geometry, self._trial_geometry, pin.computeDistance
        alpha, tests = 1.0, 5  # α = 1, ½, …, 1/16
        if count == 1:  # the common case: one pair, its first test without lists
            pair, floor = int(self._near[0]), float(self._floors[0])
            pin.forwardKinematics(model, data, trial_q)
            pin.updateGeometryPlacements(model, data, geometry, trial)
            self.queries += 1
            if compute(geometry, trial, pair).min_distance >= floor:
                return 1.0
            pairs, floors, alpha, tests = [pair], [floor], 0.5, 4
            trial_q = q + (alpha * dt) * qdot
        else:
            pairs, floors = self._near[:count].tolist(), self._floors[:count].tolist()
        for _ in range(tests):  # trial_q = q + α dt q̇ (α = 1: set by near_pairs)
            pin.forwardKinematics(model, data, trial_q)
            pin.updateGeometryPlacements(model, data, geometry, trial)
            after = [compute(geometry, trial, i).min_distance for i in pairs]
            self.queries += count
            if all(d >= floor for d, floor in zip(after, floors, strict=True)):
                return alpha
            alpha *= 0.5
            trial_q = q + (alpha * dt) * qdot
        return 0.0

    def screen(self, q: np.ndarray, qdot: np.ndarray, dt: float) -> tuple[int, int]:
        """How many active pairs' dampers ``qdot`` [rad/s] might violate (:meth:`needed`'s
        count) and how many pairs it brings near their floor within ``dt`` [s] (ready for
        :meth:`trial_fraction`), in one compiled call (``damper_kernel.screen``)."""
        return screen(
            self._active, self.pair_reach, qdot, self.distances, self._safety,
            self._gain_per_span, dt, PENETRATION_TOLERANCE, q, self._approach, self._near,
            self._floors, self._trial_q, *self.tools,
        )  # fmt: skip

    def damped(
        self,
        q: np.ndarray,
        qdot: np.ndarray,
        data: pin.Data,
        limits: tuple,
        slack: float,
        dt: float,
    ) -> tuple:
        """:func:`.projection.damped_command` ``(x, outcome, near)`` of ``qdot`` [rad/s] at ``q``
        [rad] on every active pair's row (``limits`` the joint bounds' terms, ``slack`` [m/s],
        ``dt`` [s]); the witness points from this cycle's coal results (read in the same call
        where :mod:`.result_views` has a view), the joint Jacobians from ``data``."""
        view, stride = self._queries.view, self._queries.stride
        if view is None:
            self._witnesses(self._active)
            view, stride = _NO_VIEW, 0
        return damped_command(
            qdot, view, stride, self._normals, self._points, data.J, self._masks,
            self._static_second, self._active, self.distances, self._safety, self._gain_per_span,
            self.pair_reach,
            q, *limits, slack, dt, PENETRATION_TOLERANCE, self._near, self._floors,
            self._trial_q, self._approach, *self.tools,
        )  # fmt: skip

    def approach_bound(self, qdot: np.ndarray) -> np.ndarray:
        """[m/s] per pair: its two shapes approach no faster than this under ``qdot``."""
        return approach_bounds(self.pair_reach, qdot)

    def limits(self, pairs: np.ndarray) -> np.ndarray:
        """``h`` [m/s] of the dampers of ``pairs`` (indices): ξ (d − d_s) / (d_i − d_s)."""
        return damper_limits(pairs, self.distances, self._safety, self._gain_per_span)

    def needed(
        self, qdot: np.ndarray, approach: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The pairs within d_i + :attr:`step_reach` whose damper ``qdot`` [rad/s] might
        violate, and their ``h`` [m/s].

        ``|G_p q̇| <= R_p |q̇|`` (each column of a witness point's Jacobian is at most as long
        as the point's distance from that joint's axis, bounded by ``L_j``; module docstring),
        so a pair with ``R_p |q̇| <= h_p`` satisfies its row whatever the witness points are;
        only the others need their row. ``approach``: :meth:`approach_bound` of ``qdot``.
        """
        if approach is None:
            approach = self.approach_bound(qdot)
        return needed_pairs(
            self._active, approach, self.distances, self._safety, self._gain_per_span
        )

    def rows(
        self, data: pin.Data, pairs: np.ndarray | None = None, limits: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(G, h)`` of the dampers of ``pairs`` (indices; None: every pair within
        d_i + :attr:`step_reach`, see :mod:`.collision`; beyond d_i a row allows more than ξ and
        binds only a pair that could otherwise jump inside); needs the joint Jacobians in
        ``data`` (``computeJointJacobians``) and the pairs' distances of this cycle; ``limits``
        their ``h`` if the caller has them.
        """
        if pairs is None:
            pairs = self._active
        if limits is None:
            limits = self.limits(pairs)
        if not pairs.shape[0]:
            return self._no_rows, limits
        self._witnesses(pairs)
        # data.J: world (= base) frame, [v at the origin; ω] per joint; masked per shape's joint
        rows = damper_rows(
            self._normals, self._points, data.J, self._masks, pairs, self._static_second
        )
        return rows, limits

    def _witnesses(self, pairs: np.ndarray) -> None:
        """Coal's normal n (shape 1 to 2) and witness points p₁, p₂ [m] of ``pairs`` (indices)
        at this cycle's measurement, into the row buffers (p₂ only where shape 2 moves)."""
        self._queries.witnesses(pairs, self._static_second, self._normals, self._points)
