"""The tool's motion relative to an object: its pose and the Jacobian of its relative twist.

``relative_jacobian`` (the argument of :meth:`~.task.ChainTask.evaluate` by that name) maps the
joint velocity q̇ to the **twist of the tool frame T relative to the object frame O,
expressed in O**: ``[v; ω] = J_rel q̇`` with ``v = d/dt p_O_T`` [m/s] (the velocity of T's
origin seen from O, in O's axes) and ``ω`` [rad/s] the angular velocity of T relative to O in
O's axes (``Ṙ_O_T = [ω]× R_O_T``). From Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobians
``J_T``, ``J_O`` (6, nq; rows ``[linear; angular]``, linear = velocity of the frame's origin)::

    J_rel = blockdiag(R_W_Oᵀ, R_W_Oᵀ) · [ J_T,lin − J_O,lin + [p_W_T − p_W_O]× J_O,ang ;
                                           J_T,ang − J_O,ang ]

(:func:`relative_jacobian` computes exactly this; ``J_O = None`` for a static object.)
"""

from __future__ import annotations

import numpy as np

from .angles import as_matrix, as_vector


def relative_pose(
    rotation_world_object: np.ndarray,
    position_world_object: np.ndarray,
    rotation_world_tool: np.ndarray,
    position_world_tool: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``(R_O_T, p_O_T)`` from the world poses of O and T (rotations (3, 3), positions [m])."""
    r_wo = as_matrix("rotation_world_object", rotation_world_object, (3, 3))
    r_wt = as_matrix("rotation_world_tool", rotation_world_tool, (3, 3))
    p_wo = as_vector("position_world_object", position_world_object, 3)
    p_wt = as_vector("position_world_tool", position_world_tool, 3)
    return r_wo.T @ r_wt, r_wo.T @ (p_wt - p_wo)


def relative_jacobian(
    rotation_world_object: np.ndarray,
    position_world_object: np.ndarray,
    jacobian_object: np.ndarray | None,
    position_world_tool: np.ndarray,
    jacobian_tool: np.ndarray,
) -> np.ndarray:
    """The Jacobian (6, nq) of T's twist relative to O, expressed in O (module docstring).

    ``jacobian_tool`` and ``jacobian_object`` are ``LOCAL_WORLD_ALIGNED`` frame Jacobians
    (rows ``[linear [m/rad]; angular [rad/rad]]``, as ``pin.getFrameJacobian`` returns them);
    ``jacobian_object=None`` for an object that does not move with q. Positions in [m].
    """
    r_wo = as_matrix("rotation_world_object", rotation_world_object, (3, 3))
    p_wo = as_vector("position_world_object", position_world_object, 3)
    p_wt = as_vector("position_world_tool", position_world_tool, 3)
    j_t = as_matrix("jacobian_tool", jacobian_tool, (6, None))
    linear = j_t[:3].copy()
    angular = j_t[3:].copy()
    if jacobian_object is not None:
        j_o = as_matrix("jacobian_object", jacobian_object, (6, j_t.shape[1]))
        rx, ry, rz = p_wt - p_wo
        skew = np.array([[0.0, -rz, ry], [rz, 0.0, -rx], [-ry, rx, 0.0]])
        linear -= j_o[:3] - skew @ j_o[3:]
        angular -= j_o[3:]
    return np.vstack((r_wo.T @ linear, r_wo.T @ angular))
