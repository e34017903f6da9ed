"""A proof that a step of a Table I trial is out of the arm's reach: a relaxation of the arm with
its shoulder, elbow and wrist limits, decided by branch and bound.

The arm (the bundled LWR on the paper scene's mount) seen as three points: the shoulder ``s``
(A2's origin, fixed), the elbow ``e`` (A4's origin) and the wrist centre ``w`` (A6's origin, on
A7's axis, so fixed in the blade's frame at ``t``). Every configuration satisfies

* ``|e − s| = L1`` (0.4 m) and ``|w − e| = L2`` (0.39 m);
* ∠(e − s, z1) = |q2| ≤ Q2 (120°), z1 = A1's axis (the arm is straight along it at q = 0);
* ∠(w − e, R f0) = |q6| ≤ Q6 (120°), R the blade's orientation and ``f0`` the forearm's
  direction in the blade's frame at q6 = 0 (A6 turns the forearm away from A7's axis);

(``tests/scripts/test_reach_relaxation.py`` checks these at random configurations). A3, A5, A7, A1's
limits, A4's limit and collisions are dropped: the relaxation accepts more than the arm can do,
so "no point of it passes the step" proves that no configuration does.

The step accepts the blade's pose in the pancake's cylindrical linkage (``docs/controller.md``):
distance ``d`` and height ``h`` within their ranges, heading ``ψ = θ + π + pitch`` (θ the
blade's angle about the pancake's axis, any), roll and yaw, each widened by the completion
tolerance (0.015 m, 0.05 rad); ``R = Rz(ψ) Ry(roll) Rx(yaw)``. Branch and bound over boxes of
(θ, d, h, pitch, roll, yaw): over a box the wrist stays within ``ε`` of the box centre's
``w_c`` and ``R f0`` within ``γ`` [rad] of its ``F_c`` (``_Box.spread``), so a feasible point
in the box needs an elbow on the cap ``K2`` (``|e − s| = L1``, ∠(e − s, z1) ≤ Q2) with
dist(w_c − e, L2 · cap(F_c, Q6 + γ)) ≤ ε. That distance is 1-Lipschitz in ``e``; a second branch
and bound over cells of ``K2`` shows it exceeds ``ε`` everywhere (``_box_excluded``), or the
box is split. UNREACHABLE: every box excluded. POSSIBLE: a box with ``ε`` < 0.5 mm is not
(the relaxation, not the arm, has a configuration there). UNDECIDED: the box budget ran out.

:func:`relaxation_seeds` turns a witness into starts for the controller's reach look-ahead
(``Lookahead.seeds``): joint angles that put the blade and the elbow where the witness has
them. ``scripts/reach_bound.py`` prints the verdicts per trial.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares

COMPLETION = (0.015, 0.05)  # [m], [rad]: the completion test's tolerances
#: the steps' accepted ranges before widening: distance [m], height [m] from the pancake's centre
#: plane, pitch [rad] (point towards the oven), roll and yaw [rad] (keep horizontal)
STEPS = {
    "approach": ((0.14, 0.16), (0.0, 0.0), (-0.2, 0.2), (-0.05, 0.05), (-0.05, 0.05)),
    "under": ((0.0, 0.0), (-0.0035, 0.0), (-0.2, 0.2), (-0.05, 0.05), (-0.05, 0.05)),
}
SMALLEST = 5e-4  # [m]: a box this tight that is not excluded counts as possible


@dataclass(frozen=True)
class Arm:
    """The relaxation's constants, in the scene's frame: ``s``, ``z1`` (unit), ``t`` and ``f0``
    (unit; the blade's frame), ``l1``, ``l2`` [m], ``q2``, ``q6`` [rad]."""

    s: np.ndarray
    z1: np.ndarray
    t: np.ndarray
    f0: np.ndarray
    l1: float
    l2: float
    q2: float
    q6: float


def arm_of(robot, scene) -> Arm:
    """The relaxation's constants of the mounted ``robot`` in ``scene`` (read at q = 0)."""
    model, data = robot.model, robot.model.createData()
    pin.forwardKinematics(model, data, np.zeros(robot.nq))
    pin.updateFramePlacements(model, data)
    blade = data.oMf[robot.frame_id(scene.robot_frame("spatula"))]
    shoulder, elbow, wrist = (data.oMi[j].translation for j in (2, 4, 6))
    base = scene.base
    forearm = wrist - elbow
    return Arm(
        s=base.rotation @ shoulder + base.translation,
        z1=base.rotation @ data.oMi[1].rotation[:, 2],
        t=blade.rotation.T @ (wrist - blade.translation),
        f0=blade.rotation.T @ forearm / np.linalg.norm(forearm),
        l1=float(np.linalg.norm(elbow - shoulder)),
        l2=float(np.linalg.norm(forearm)),
        q2=float(robot.q_upper[1]),
        q6=float(robot.q_upper[5]),
    )


def _rotation(psi: float, roll: float, yaw: float) -> np.ndarray:
    return pin.utils.rotate("z", psi) @ pin.utils.rotate("y", roll) @ pin.utils.rotate("x", yaw)


@dataclass(frozen=True)
class _Box:
    """A box of (θ, d, h, pitch, roll, yaw): ``low``, ``high`` (6,) [rad, m, m, rad, rad, rad]."""

    low: np.ndarray
    high: np.ndarray

    def spread(self, reach: float) -> tuple[float, float, np.ndarray]:
        """(ε [m], γ [rad], per axis its share of ε [m]) over the box; ``reach`` = |t| [m]."""
        half = (self.high - self.low) / 2
        turn = half[0] + half[3] + half[4] + half[5]  # bounds the rotation's angle to the centre
        shares = half * np.array([self.high[1] + reach, 1, 1, reach, reach, reach])
        return float(half[1] + self.high[1] * half[0] + half[2] + reach * turn), turn, shares

    def split(self, axis: int) -> tuple[_Box, _Box]:
        middle = (self.low[axis] + self.high[axis]) / 2
        high, low = self.high.copy(), self.low.copy()
        high[axis], low[axis] = middle, middle
        return _Box(self.low, high), _Box(low, self.high)


def _cap_distance(x: np.ndarray, axis: np.ndarray, angle: float, radius: float) -> np.ndarray:
    """Distance [m] from each row of ``x`` (n, 3) to the cap {radius · u : ∠(u, axis) ≤ angle}."""
    norm = np.linalg.norm(x, axis=1)
    off = np.arccos(np.clip(x @ axis / np.maximum(norm, 1e-12), -1, 1))
    beyond = np.maximum(off - angle, 0)
    return np.sqrt(np.maximum(norm**2 + radius**2 - 2 * norm * radius * np.cos(beyond), 0))


def _box_excluded(arm: Arm, w: np.ndarray, f: np.ndarray, eps: float, gamma: float):
    """None if no elbow on the cap K2 is within ``eps`` of reaching (module docstring), else
    (an elbow [m] that may be: the cell centre nearest to reaching, its distance [m])."""
    helper = np.array([1.0, 0, 0]) if abs(arm.z1[0]) < 0.9 else np.array([0, 1.0, 0])
    x1 = np.cross(arm.z1, helper)
    x1 /= np.linalg.norm(x1)
    y1 = np.cross(arm.z1, x1)
    a, b = np.meshgrid(
        (np.arange(24) + 0.5) * arm.q2 / 24, (np.arange(72) + 0.5) * 2 * np.pi / 72 - np.pi
    )
    a, b = a.ravel(), b.ravel()
    da, db = arm.q2 / 48, np.pi / 72
    for _ in range(40):
        e = arm.s + arm.l1 * (
            np.outer(np.sin(a) * np.cos(b), x1)
            + np.outer(np.sin(a) * np.sin(b), y1)
            + np.outer(np.cos(a), arm.z1)
        )
        h = _cap_distance(w - e, f, arm.q6 + gamma, arm.l2)
        if h.min() <= eps:
            return e[int(np.argmin(h))], float(h.min())
        keep = h - arm.l1 * (da + db) <= eps
        if not keep.any():
            return None
        if keep.sum() > 500_000:
            return e[int(np.argmin(h))], float(h.min())
        a, b, da, db = a[keep], b[keep], da / 2, db / 2
        a = np.concatenate([a - da, a - da, a + da, a + da])
        b = np.concatenate([b - db, b + db, b - db, b + db])
    return e[int(np.argmin(h))], float(h.min())


def decide(arm: Arm, centre: np.ndarray, step: str, budget: int = 20000):
    """(UNREACHABLE | POSSIBLE | UNDECIDED, boxes examined, witness) for ``step`` with the
    pancake's centre at ``centre`` [m] (the scene's frame, z vertical); the witness (POSSIBLE
    only, else None) is (the blade's position [m] and rotation, the elbow [m])."""
    tolerance = np.array([COMPLETION[1], *[COMPLETION[0]] * 2, *[COMPLETION[1]] * 3])
    ranges = np.array([(-np.pi, np.pi), *STEPS[step]])
    low = np.maximum(ranges[:, 0] - tolerance, [-np.pi, 0, -np.inf, -np.pi, -np.pi, -np.pi])
    high = ranges[:, 1] + tolerance
    low[0], high[0] = -np.pi, np.pi
    queue = [(0.0, 0, _Box(low, high))]  # best first: the parent's nearest elbow [m]
    reach = float(np.linalg.norm(arm.t))
    examined = pushed = 0
    while queue:
        if examined == budget:
            return "UNDECIDED", examined, None
        box = heapq.heappop(queue)[2]
        examined += 1
        theta, d, h, pitch, roll, yaw = (box.low + box.high) / 2
        rotation = _rotation(theta + np.pi + pitch, roll, yaw)
        position = centre + np.array([d * np.cos(theta), d * np.sin(theta), h])
        eps, gamma, shares = box.spread(reach)
        near = _box_excluded(arm, position + rotation @ arm.t, rotation @ arm.f0, eps, gamma)
        if near is None:
            continue
        if eps < SMALLEST:
            return "POSSIBLE", examined, (position, rotation, near[0])
        for child in box.split(int(np.argmax(shares))):
            pushed += 1
            heapq.heappush(queue, (near[1], pushed, child))
    return "UNREACHABLE", examined, None


def witness_starts(robot, scene, witness, count: int) -> list[np.ndarray]:
    """Configurations [rad] within the joint limits that put the blade and the elbow where
    ``witness`` (position [m], rotation, elbow [m]; :func:`decide`) has them, the closest first
    (least squares from ``count`` seeded random starts)."""
    position, rotation, elbow = witness
    model, data = robot.model, robot.model.createData()
    blade = robot.frame_id(scene.robot_frame("spatula"))
    base = scene.base

    def pose_error(q: np.ndarray) -> np.ndarray:
        pin.forwardKinematics(model, data, q)
        frame = pin.updateFramePlacement(model, data, blade)
        here = base.rotation @ frame.translation + base.translation
        turn = base.rotation @ frame.rotation
        knee = base.rotation @ data.oMi[4].translation + base.translation
        return np.concatenate([here - position, 0.3 * (turn - rotation).ravel(), knee - elbow])

    rng = np.random.default_rng(1)
    lower, upper = robot.q_lower, robot.q_upper
    found = []
    for _ in range(count):
        result = least_squares(
            pose_error, rng.uniform(lower, upper), bounds=(lower, upper), max_nfev=200
        )
        found.append((float(np.abs(result.fun).max()), result.x))
    return [q for _, q in sorted(found, key=lambda item: item[0])]


def _premises_hold(robot, scene, arm: Arm) -> bool:
    """Whether ``robot`` is an arm the relaxation describes (checked at three configurations)."""
    if robot.nq != 7:
        return False
    model, data = robot.model, robot.model.createData()
    blade = robot.frame_id(scene.robot_frame("spatula"))
    rng = np.random.default_rng(2)
    for _ in range(3):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        pin.forwardKinematics(model, data, q)
        frame = pin.updateFramePlacement(model, data, blade)
        e, w = data.oMi[4].translation, data.oMi[6].translation
        s = data.oMi[2].translation
        lengths = (np.linalg.norm(e - s) - arm.l1, np.linalg.norm(w - e) - arm.l2)
        fixed = frame.rotation.T @ (w - frame.translation) - arm.t
        if max(abs(v) for v in lengths) > 1e-9 or np.abs(fixed).max() > 1e-9:
            return False
    return True


def relaxation_seeds(step, robot, scene, q_start: np.ndarray) -> list[np.ndarray]:
    """``Lookahead.seeds`` for the pancake plan's approach and under steps: the witness's
    configurations [rad] (:func:`witness_starts`, 4 of them), none for other steps, for an
    arm the relaxation does not describe, or where it proves the step out of reach."""
    if step.name not in STEPS or "pancake" not in scene.objects:
        return []
    arm = arm_of(robot, scene)
    if not _premises_hold(robot, scene, arm):
        return []
    _, _, witness = decide(arm, scene.object_pose("pancake").translation, step.name, 2000)
    return [] if witness is None else witness_starts(robot, scene, witness, 4)


def with_relaxation(lookahead):
    """``lookahead`` (a :class:`~symbolink.controller.reach_lookahead.Lookahead` or None) with
    :func:`relaxation_seeds` as its seeds unless it has some: how the evaluation runs it."""
    if lookahead is None or lookahead.seeds is not None:
        return lookahead
    return replace(lookahead, seeds=relaxation_seeds)
