"""A tighter one-cycle approach bound for the look-ahead, from the tool frames' own velocities.

The look-ahead (:meth:`.CollisionDampers.safe_fraction`) queries coal at ``q + dt q̇`` for every
pair whose approach bound over the cycle, ``R_p |q̇| dt`` (the broad phase's per-joint reaches
summed, so that no joint's motion may cancel another's), reaches its margin
``max(d − d_s, 0) + 1e-6`` [m] to the floor. For a pair whose first shape is rigidly attached to
one of the step's tool frames (whose pose ``(R_f, o_f)`` and Jacobian, ``(v_o; ω) = J_f q̇`` in
``LOCAL_WORLD_ALIGNED``, every cycle has computed already) and whose second shape is fixed (a
scene object), and on an arm of revolute joints only, a second rigorous bound on how far any
point x of the shape moves in one cycle, ``Δq = q̇ dt``:

    |Δx| <= (|v_o + ω × R_f c| + |ω| ρ) dt + 1.5 (L·|q̇|) (Σ_j |q̇_j|) dt²

with ``(c, ρ)`` the shape's bounding sphere (centre in the frame's coordinates, radius [m]) and
``L`` [m] the shape's per-joint reaches (:func:`.shape_reach.shape_reach`). The first term is the
motion at q's velocity; the second bounds how much that velocity changes along the straight
path ``q + s Δq``: the Jacobian column ``u_j = a_j × (x − c_j)`` of joint j changes at a rate of
at most ``2 L_j Σ|Δq| + L·|Δq|`` (its axis ``a_j`` turns with the joints before it; ``x − c_j``
turns with them and moves with the joints from j on), so ``|Δx − J_x Δq| <= ½ Σ_j |Δq_j| (2 L_j
Σ|Δq| + L·|Δq|) = 1.5 (L·|Δq|) Σ|Δq|``. The distance to a fixed shape changes by no more than
``|Δx|``, so a pair whose margin exceeds either bound cannot end the cycle below its floor and is
not queried: the look-ahead's outcome is the same, without the trial kinematics and coal call.
At ``dt`` = 0 the bound is the shape's speed, which bounds its damper row ``|G q̇| = |n · v_p1|``
whatever coal's witness point: ``damper_kernel.screen`` counts such a row as one the command
might violate only if the speed reaches its ``h``.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .jit import kernel
from .shape_reach import shape_reach

#: columns of the per-pair table of :func:`tool_terms`: the tool frame's slot (-1: none), the
#: bounding sphere's centre in that frame [m], its radius [m], then the first shape's reaches
SLOT, CENTRE, RADIUS, REACH = 0, 1, 4, 5


def tool_terms(
    model: pin.Model,
    geometry: pin.GeometryModel,
    frame_ids: tuple[int, ...],
    poses: np.ndarray,
    jacobians: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The terms of :func:`tool_approach` per checked pair of ``geometry`` (the dampers'
    :attr:`.CollisionDampers.tools`): ``(table, poses, jacobians)``, ``table`` (pairs, 5 + nv)
    with the columns ``SLOT`` … ``REACH``: the tool frame (index into ``frame_ids``, whose poses
    (k, 4, 4) and ``LOCAL_WORLD_ALIGNED`` Jacobians (k, 6, nv) ``poses`` and ``jacobians`` hold,
    updated in place by the caller at every cycle's q) that carries pair p's first shape, -1
    where the bound does not apply (shape 2 moves, no tool frame on shape 1's joint, or a
    joint other than revolute); the shape's bounding sphere; its reaches [m]."""
    pairs = geometry.collisionPairs
    table = np.zeros((len(pairs), REACH + model.nv))
    table[:, SLOT] = -1.0
    table[:, REACH:] = shape_reach(model, geometry)[[pair.first for pair in pairs]]
    revolute = all(
        model.joints[j].shortname().startswith("JointModelR") for j in range(1, model.njoints)
    )
    for p, pair in enumerate(pairs if revolute else ()):
        item = geometry.geometryObjects[pair.first]
        if geometry.geometryObjects[pair.second].parentJoint != 0 or item.parentJoint == 0:
            continue  # shape 2 moves, or shape 1 does not
        for slot, frame_id in enumerate(frame_ids):
            frame = model.frames[frame_id]
            if frame.parentJoint == item.parentJoint:
                shape = item.geometry
                shape.computeLocalAABB()
                centre = item.placement.act(np.asarray(shape.aabb_center))  # joint coordinates
                table[p, CENTRE : CENTRE + 3] = frame.placement.actInv(centre)
                table[p, RADIUS] = float(shape.aabb_radius)
                table[p, SLOT] = slot
                break
    return table, poses, jacobians


def no_tool_terms(size: int, nv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`tool_terms` where no pair has a tool frame (the bound is never used)."""
    table = np.zeros((size, REACH + nv))
    table[:, SLOT] = -1.0
    return table, np.zeros((0, 4, 4)), np.zeros((0, 6, nv))


@kernel
def tool_approach(
    pair: int,
    table: np.ndarray,
    poses: np.ndarray,
    jacobians: np.ndarray,
    qdot: np.ndarray,
    dt: float,
) -> float:
    """[m/s]: pair ``pair``'s first shape moves by at most this times ``dt`` [s] in one cycle of
    ``qdot`` [rad/s] (module docstring; ``table``, ``poses``, ``jacobians`` from
    :func:`tool_terms`); inf where the bound does not apply."""
    slot = int(table[pair, SLOT])
    if slot < 0:
        return np.inf
    jacobian, pose = jacobians[slot], poses[slot]
    v = np.zeros(6)
    moved, total = 0.0, 0.0
    for j in range(qdot.shape[0]):
        rate = qdot[j]
        for e in range(6):
            v[e] += jacobian[e, j] * rate
        moved += table[pair, REACH + j] * abs(rate)
        total += abs(rate)
    c = np.zeros(3)  # R_f c: the centre's offset from the frame's origin, world axes [m]
    for i in range(3):
        for k in range(3):
            c[i] += pose[i, k] * table[pair, CENTRE + k]
    ux = v[0] + v[4] * c[2] - v[5] * c[1]  # v_o + ω × R_f c
    uy = v[1] + v[5] * c[0] - v[3] * c[2]
    uz = v[2] + v[3] * c[1] - v[4] * c[0]
    spin = math.sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5])
    speed = math.sqrt(ux * ux + uy * uy + uz * uz) + spin * table[pair, RADIUS]
    return speed + 1.5 * moved * total * dt
