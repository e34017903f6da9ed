"""The broad phase's configuration-independent bounds (see :mod:`.dampers`): which joints move
each joint, and how far any point of a shape lies from the axes of the joints that carry it."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def support_masks(model: pin.Model) -> np.ndarray:
    """(njoints, nv): 1 on the velocity indices of the joints that move joint j (0: none)."""
    masks = np.zeros((model.njoints, model.nv))
    for joint in range(1, model.njoints):
        for ancestor in model.supports[joint]:
            if ancestor > 0:
                first = model.joints[ancestor].idx_v
                masks[joint, first : first + model.joints[ancestor].nv] = 1.0
    return masks


def shape_reach(model: pin.Model, geometry: pin.GeometryModel) -> np.ndarray:
    """(ngeoms, nv) [m]: ``L_j`` per shape and joint velocity index, a bound on how far any
    point of the shape lies from joint j's axis (0 if j does not carry it; prismatic joints:
    1 + that, for the translation itself)."""
    prismatic = np.zeros(model.nv, dtype=bool)
    for joint in range(1, model.njoints):
        if model.joints[joint].shortname().startswith("JointModelP"):  # PX, PY, PZ, Prismatic…
            prismatic[model.joints[joint].idx_v] = True
    reach = np.zeros((geometry.ngeoms, model.nv))
    for index, item in enumerate(geometry.geometryObjects):
        joint = item.parentJoint
        if joint == 0:
            continue
        shape = item.geometry
        shape.computeLocalAABB()
        # every point of the shape is within the bounding sphere (centre, radius) of its AABB
        centre = item.placement.act(np.asarray(shape.aabb_center))
        span = float(np.linalg.norm(centre)) + float(shape.aabb_radius)
        while joint > 0:  # up the chain: the shape is within span of this joint's origin
            velocity_index = model.joints[joint].idx_v
            reach[index, velocity_index] = span + (1.0 if prismatic[velocity_index] else 0.0)
            span += float(np.linalg.norm(model.jointPlacements[joint].translation))
            joint = model.parents[joint]
    return reach
