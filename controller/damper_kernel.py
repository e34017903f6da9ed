"""The collision dampers' per-cycle arithmetic between coal's distance queries, compiled.

What :class:`~.dampers.CollisionDampers` computes each cycle besides the queries themselves
(see :mod:`.dampers` for the broad phase and the damper's form): the pairs whose motion bound
has used up their slack, the pairs within their activation distance, the approach bounds
``R |q̇|`` [m/s] and the damper limits ``h = ξ (d − d_s) / (d_i − d_s)`` [m/s], and the rows
``G = nᵀ (J_p1 − J_p2)`` [m/rad] from the witness points. One copy each: the reference and the
fast path of :class:`~.safe_command.SafeCommand` both call these.
"""

from __future__ import annotations

import numpy as np

from .jit import kernel
from .tool_motion import tool_approach

#: [m/s] a tool frame's speed bound must stay below a damper's h by this to prove its row
#: (more than the rounding of the row's own product)
TOOL_SLACK = 1e-12


@kernel
def due_pairs(
    pair_reach: np.ndarray, q: np.ndarray, last: np.ndarray, moved: np.ndarray, slack: np.ndarray
) -> np.ndarray:
    """The pairs to measure again at ``q`` [rad]: ``moved += R |q − last|`` [m] (in place),
    ``last[:] = q``; the pairs with ``moved >= slack``, their ``moved`` reset to 0."""
    pairs, nv = pair_reach.shape
    step = np.abs(q - last)
    last[:] = q
    due = np.empty(pairs, dtype=np.intp)
    count = 0
    for p in range(pairs):
        total = moved[p]
        for j in range(nv):
            total += pair_reach[p, j] * step[j]
        if total >= slack[p]:
            due[count] = p
            count += 1
            total = 0.0
        moved[p] = total
    return due[:count]


@kernel
def pair_map(pairs: np.ndarray, ends: np.ndarray, out: np.ndarray) -> None:
    """``out`` (geometries, geometries) bool: True exactly at ``(a, b)``, a < b, of each of
    ``pairs`` (indices; ``ends`` (all pairs, 2) their two geometries): Pinocchio's collision
    map of the pairs to compute (``GeometryData.setActiveCollisionPairs``, upper triangle)."""
    out[:, :] = False
    for i in range(pairs.shape[0]):
        a, b = ends[pairs[i], 0], ends[pairs[i], 1]
        if a < b:
            out[a, b] = True
        else:
            out[b, a] = True


@kernel
def active_pairs(distances: np.ndarray, activation: np.ndarray, slack: np.ndarray) -> np.ndarray:
    """``slack = d − d_a`` [m] (in place) and the pairs with ``slack < 0`` (indices)."""
    n = distances.shape[0]
    active = np.empty(n, dtype=np.intp)
    count = 0
    for p in range(n):
        slack[p] = distances[p] - activation[p]
        if slack[p] < 0.0:
            active[count] = p
            count += 1
    return active[:count]


@kernel
def approach_bounds(pair_reach: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    """[m/s] per pair: ``R |q̇|``, no faster do its two shapes approach under ``qdot``."""
    out = np.empty(pair_reach.shape[0])
    approach_into(pair_reach, qdot, out)
    return out


@kernel
def approach_into(pair_reach: np.ndarray, qdot: np.ndarray, out: np.ndarray) -> None:
    """:func:`approach_bounds` written into ``out`` (pairs,) [m/s]."""
    pairs, nv = pair_reach.shape
    for p in range(pairs):
        total = 0.0
        for j in range(nv):
            total += pair_reach[p, j] * abs(qdot[j])
        out[p] = total


@kernel
def damper_limits(
    pairs: np.ndarray, distances: np.ndarray, safety: np.ndarray, gain_per_span: np.ndarray
) -> np.ndarray:
    """``h`` [m/s] of the dampers of ``pairs``: ξ (d − d_s) / (d_i − d_s)."""
    out = np.empty(pairs.shape[0])
    for i in range(pairs.shape[0]):
        p = pairs[i]
        out[i] = damper_limit(distances[p], safety[p], gain_per_span[p])
    return out


@kernel
def damper_limit(distance: float, safety: float, gain_per_span: float) -> float:
    """``h`` [m/s] of one damper: ξ (d − d_s) / (d_i − d_s) (``gain_per_span`` ξ / (d_i − d_s))."""
    return (distance - safety) * gain_per_span


@kernel
def needed_pairs(
    active: np.ndarray,
    approach: np.ndarray,
    distances: np.ndarray,
    safety: np.ndarray,
    gain_per_span: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The ``active`` pairs whose approach bound [m/s] exceeds their ``h``, and those ``h``."""
    limits = damper_limits(active, distances, safety, gain_per_span)
    keep = approach[active] > limits
    return active[keep], limits[keep]


@kernel
def near_pairs(
    distances: np.ndarray,
    safety: np.ndarray,
    approach: np.ndarray,
    dt: float,
    tolerance: float,
    q: np.ndarray,
    qdot: np.ndarray,
    near: np.ndarray,
    floors: np.ndarray,
    trial: np.ndarray,
    table: np.ndarray,
    poses: np.ndarray,
    jacobians: np.ndarray,
) -> int:
    """How many pairs have ``max(d − d_s, 0) + tolerance <= approach · dt`` [m] and, where
    ``table``, ``poses``, ``jacobians`` (:func:`.tool_motion.tool_terms`) give one and
    ``d >= 0``, ``<=`` the tool frame's bound :func:`.tool_motion.tool_approach` ``· dt`` too
    (only these can end a cycle of ``dt`` [s] below ``min(d, d_s) − tolerance``): their
    indices written into ``near``, those floors ``min(d, d_s) − tolerance`` [m] into
    ``floors`` and, when there is one, the configuration one full cycle ahead ``q + dt · q̇``
    [rad] into ``trial``."""
    n = distances.shape[0]
    count = 0
    for p in range(n):
        margin = max(distances[p] - safety[p], 0.0) + tolerance
        if margin <= approach[p] * dt and (
            distances[p] < 0.0 or margin <= tool_approach(p, table, poses, jacobians, qdot, dt) * dt
        ):
            near[count] = p
            floors[count] = min(distances[p], safety[p]) - tolerance
            count += 1
    if count:
        for j in range(q.shape[0]):
            trial[j] = q[j] + dt * qdot[j]
    return count


@kernel
def damper_rows(
    normals: np.ndarray,
    points: np.ndarray,
    jacobian: np.ndarray,
    masks: np.ndarray,
    pairs: np.ndarray,
    static_second: np.ndarray,
) -> np.ndarray:
    """``G`` (pairs, nv) [m/rad]: per pair ``[n, p₁ × n] J ⊙ m₁ − [n, p₂ × n] J ⊙ m₂`` (the
    second term only where shape 2 moves with some joint, ``static_second`` False).
    ``normals`` (pairs, 3) the unit normals n from shape 1 to shape 2, ``points`` (2·pairs, 3)
    the witness points [m] p₁, p₂ of each pair, ``jacobian`` (6, nv) the joints' Jacobians
    ``[v at the origin; ω]`` in the world frame side by side, ``masks`` (all pairs, 2, nv) the
    supports of each pair's shapes."""
    count = pairs.shape[0]
    nv = jacobian.shape[1]
    out = np.zeros((count, nv))
    w = np.empty(6)
    for row in range(count):
        pair = pairs[row]
        nx, ny, nz = normals[row, 0], normals[row, 1], normals[row, 2]
        for point in range(1 if static_second[pair] else 2):
            px, py, pz = (
                points[2 * row + point, 0],
                points[2 * row + point, 1],
                points[2 * row + point, 2],
            )
            w[0], w[1], w[2] = nx, ny, nz
            w[3], w[4], w[5] = py * nz - pz * ny, pz * nx - px * nz, px * ny - py * nx
            sign = 1.0 if point == 0 else -1.0
            for j in range(nv):
                if masks[pair, point, j] != 0.0:
                    total = 0.0
                    for e in range(6):
                        total += w[e] * jacobian[e, j]
                    out[row, j] += sign * total * masks[pair, point, j]
    return out


@kernel
def screen(
    active: np.ndarray,
    pair_reach: np.ndarray,
    qdot: np.ndarray,
    distances: np.ndarray,
    safety: np.ndarray,
    gain_per_span: np.ndarray,
    dt: float,
    tolerance: float,
    q: np.ndarray,
    approach: np.ndarray,
    near: np.ndarray,
    floors: np.ndarray,
    trial: np.ndarray,
    table: np.ndarray,
    poses: np.ndarray,
    jacobians: np.ndarray,
) -> tuple[int, int]:
    """The DLS command's first look at the dampers, in one call: ``approach`` set to
    :func:`approach_into` of ``qdot``; how many ``active`` pairs it might violate (approach
    above their ``h``, as :func:`needed_pairs`, and, for a pair on a tool frame, its shape's
    speed bound :func:`.tool_motion.tool_approach` at ``dt`` = 0 above ``h`` less
    :data:`TOOL_SLACK`: the row's ``|G q̇| = |n · v_p1|`` is no larger), and :func:`near_pairs`'
    count for it (cycle ``dt`` [s], ``tolerance`` [m], at ``q`` [rad], the tool terms; writing
    ``near``, ``floors``, ``trial``). 0 needed: every row of the rows :func:`needed_pairs` picks
    holds (``damped_command`` would return it unchanged)."""
    approach_into(pair_reach, qdot, approach)
    needed = 0
    for i in range(active.shape[0]):
        p = active[i]
        h = damper_limit(distances[p], safety[p], gain_per_span[p])
        if approach[p] > h and not (
            tool_approach(p, table, poses, jacobians, qdot, 0.0) <= h - TOOL_SLACK
        ):
            needed += 1
    count = near_pairs(
        distances, safety, approach, dt, tolerance, q, qdot, near, floors, trial, table, poses,
        jacobians,
    )  # fmt: skip
    return needed, count
