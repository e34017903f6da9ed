"""ChainTask: a linkage constraint evaluated as a controller task; force offset; closed loop."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from symbolink.controller.angles import ControllerInputError
from symbolink.controller.linkage import linkage_jacobian, linkage_pose
from symbolink.controller.relative_motion import relative_jacobian, relative_pose
from symbolink.controller.solver import solve
from symbolink.controller.task import (
    ChainTask,
    angular_mask,
    force_offset,
)
from symbolink.core import Linkage, LinkageConstraint

INF = math.inf
FREE = (-INF, INF)


def constraint(positions, weights, forces=None, linkage=Linkage.CYLINDRICAL) -> LinkageConstraint:
    forces = np.tile(FREE, (6, 1)) if forces is None else np.array(forces, dtype=float)
    return LinkageConstraint(
        linkage, "spatula", "oven", np.array(positions, dtype=float), forces, np.array(weights)
    )


#: "point towards" + "keep horizontal" + a distance/height window (an approach-like step)
APPROACH = constraint(
    [FREE, (0.25, 0.35), (0.05, 0.15), (-0.05, 0.05), (-0.2, 0.2), (-0.05, 0.05)],
    [0, 1, 1, 1, 1, 1],
)


def test_no_motion_when_every_axis_is_inside_its_dead_zone():
    task = ChainTask.from_constraint(APPROACH, gain=3.0)
    rotation, translation = linkage_pose(Linkage.CYLINDRICAL, [2.0, 0.3, 0.1, 0.0, 0.1, 0.0])
    state = task.evaluate(rotation, translation, np.eye(6))
    np.testing.assert_array_equal(state.velocity, np.zeros(6))
    np.testing.assert_array_equal(state.weights, np.zeros(6))
    assert state.complete and state.satisfied.all()
    np.testing.assert_array_equal(state.offset, np.zeros(6))
    assert solve([state.level], 6).tolist() == [0.0] * 6


def test_axes_outside_their_range_are_pushed_in_and_weighted():
    task = ChainTask.from_constraint(APPROACH, gain=3.0, margin_linear=0.01)
    values = np.array([2.0, 0.5, 0.1, 0.0, 0.1, 0.0])  # distance 0.5 > 0.35
    rotation, translation = linkage_pose(Linkage.CYLINDRICAL, values)
    relative = np.random.default_rng(0).normal(size=(6, 7))
    state = task.evaluate(rotation, translation, relative)
    assert state.velocity[1] == pytest.approx(3.0 * (0.34 - 0.5))
    assert state.weights[1] == 1.0
    assert not state.satisfied[1] and not state.complete
    np.testing.assert_allclose(state.values, values)
    np.testing.assert_allclose(
        state.jacobian, linkage_jacobian(Linkage.CYLINDRICAL, rotation, translation) @ relative
    )
    # the angle axis is free: no velocity, no weight, always satisfied
    assert state.velocity[0] == 0.0 and state.weights[0] == 0.0 and state.satisfied[0]


def test_importance_zero_silences_a_bounded_axis():
    bounded_but_free = constraint([(0.0, 0.1)] + [FREE] * 5, [0, 0, 0, 0, 0, 0])
    task = ChainTask.from_constraint(bounded_but_free)
    rotation, translation = linkage_pose(Linkage.CYLINDRICAL, [3.0, 0.3, 0.0, 0, 0, 0])
    state = task.evaluate(rotation, translation, np.eye(6))
    assert state.velocity[0] == 0.0 and state.weights[0] == 0.0 and state.complete


def test_flip_range_is_reached_the_short_way():
    flip = constraint(
        [FREE, FREE, FREE, (-0.15, 0.15), FREE, (0.6 * math.pi - 0.1, 0.6 * math.pi + 0.1)],
        [0, 0, 0, 1, 0, 1],
    )
    task = ChainTask.from_constraint(flip, gain=1.0)
    rotation, translation = linkage_pose(Linkage.CYLINDRICAL, [0.0, 0.3, 0.0, 0.0, 0.0, -2.5])
    state = task.evaluate(rotation, translation, np.eye(6))
    assert state.velocity[5] < 0  # −2.5 rad → down through −π to 1.98 rad, not up by 4.2 rad


def kinematic_loop(task, values, steps, dt=0.01, force=None):
    """A free-flying tool: q̇ is the twist itself (relative Jacobian = identity)."""
    rotation, translation = linkage_pose(task.linkage, values)
    for _ in range(steps):
        state = task.evaluate(
            rotation, translation, np.eye(6), force(translation) if force else None
        )
        if state.complete and not state.offset.any():
            return state, rotation, translation
        twist = solve([state.level], 6)
        rotation = pin.exp3(twist[3:] * dt) @ rotation
        translation = translation + twist[:3] * dt
    return state, rotation, translation


def test_closed_loop_reaches_the_ranges_from_random_starts():
    rng = np.random.default_rng(3)
    task = ChainTask.from_constraint(APPROACH, gain=4.0)
    for _ in range(10):
        start = np.array(
            [
                rng.uniform(-math.pi, math.pi),
                rng.uniform(0.1, 0.8),
                rng.uniform(-0.3, 0.5),
                rng.uniform(-0.8, 0.8),
                rng.uniform(-2.5, 2.5),
                rng.uniform(-2.5, 2.5),
            ]
        )
        state, _, _ = kinematic_loop(task, start, 2000)
        assert state.complete, (start, state.values)


def test_force_offset_aims_a_margin_inside_the_force_range():
    forces = np.tile(FREE, (6, 1))
    forces[2] = (-INF, -5.0)  # press down with at least 5 N
    forces[3] = (-1.0, 1.0)
    pressing = constraint([FREE] * 6, [0, 0, 1, 1, 0, 0], forces)
    # force_margin 0: the nearest end of the range (Eq. 3 as printed)
    offset = force_offset([0, 0, 0.0, 3.0, 0, 0], pressing, 0.002, force_margin=0.0)
    np.testing.assert_allclose(offset, [0, 0, 0.002 * (-5.0 - 0.0), 0.002 * (1.0 - 3.0), 0, 0])
    # the default margin of 1 N: 1 N inside the range, at most its midpoint (0 on [-1, 1])
    offset = force_offset([0, 0, 0.0, 3.0, 0, 0], pressing, 0.002)
    np.testing.assert_allclose(offset, [0, 0, 0.002 * (-6.0 - 0.0), 0.002 * (0.0 - 3.0), 0, 0])
    # no offset once the force is a margin inside, nor on unbounded or unimportant axes
    np.testing.assert_array_equal(force_offset([9, 9, -7.0, 0.0, 9, 9], pressing, 0.002), 0.0)
    assert force_offset([0, 0, -5.5, 0, 0, 0], pressing, 0.002)[2] == pytest.approx(-0.001)
    with pytest.raises(ControllerInputError, match="gain_force"):
        force_offset(np.zeros(6), pressing, -1.0)
    with pytest.raises(ControllerInputError, match="force_margin"):
        force_offset(np.zeros(6), pressing, 0.002, force_margin=-1.0)


def test_force_moves_until_contact_and_the_position_range_keeps_priority():
    forces = np.tile(FREE, (6, 1))
    forces[2] = (-INF, -5.0)
    positions = [FREE, (0.0, 0.1), (0.02, 0.3), FREE, FREE, FREE]
    press = constraint(positions, [0, 1, 1, 0, 0, 0], forces)
    task = ChainTask.from_constraint(press, gain=4.0, gain_force=0.002)
    assert task.has_force

    def surface(height):  # a spring surface at height, 1000 N/m
        return lambda p: np.array([0, 0, -1000.0 * max(height - p[2], 0.0), 0, 0, 0])

    state, _, translation = kinematic_loop(task, [0, 0.05, 0.2, 0, 0, 0], 3000, force=surface(0.1))
    assert state.complete
    # it aims 1 N (the force margin) inside (-inf, -5]: 6 N into a 1000 N/m spring
    assert translation[2] == pytest.approx(0.1 - 0.006, abs=1e-4)
    # a surface in the range's margin band [0.02, 0.03] (outside the dead zone) is still
    # reached and pressed: the offset acts in the whole allowed range
    state, _, translation = kinematic_loop(
        task, [0, 0.05, 0.2, 0, 0, 0], 3000, force=surface(0.027)
    )
    assert state.complete
    assert translation[2] == pytest.approx(0.027 - 0.006, abs=1e-4)
    # no surface within the position range: it presses down to the range's border and stops
    state, _, translation = kinematic_loop(task, [0, 0.05, 0.2, 0, 0, 0], 3000, force=surface(-1))
    assert translation[2] == pytest.approx(0.02, abs=1e-4)
    assert translation[2] >= 0.02 - 1e-9  # never past it
    assert not state.complete  # the force was never reached: reported, not faked
    assert state.satisfied[1] and not state.satisfied[2]  # height: in range, but no force
    assert state.offset[2] == pytest.approx(0.0, abs=1e-9)  # the offset ends at the border


def _sample_arm_frames():
    """Pinocchio's sample manipulator, its data and a function of q [rad] giving the world
    poses and LOCAL_WORLD_ALIGNED Jacobians of a moving "object" frame and the tool frame."""
    model = pin.buildSampleModelManipulator()
    data = model.createData()
    tool = model.getFrameId("effector_body")
    obj = model.getFrameId("upperarm_body")  # a moving "object": exercises the J_O terms
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def pose_and_jacobians(q):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        return (
            data.oMf[obj].copy(),
            data.oMf[tool].copy(),
            pin.getFrameJacobian(model, data, obj, lwa),
            pin.getFrameJacobian(model, data, tool, lwa),
        )

    return model, pose_and_jacobians


def _numeric_relative_jacobian(model, pose_and_jacobians, q, step=1e-6):
    """The relative Jacobian [m/rad; rad/rad] of the tool in the object's frame by forward
    differences of ``relative_pose`` (angular part from log3 of Ṙ = [ω]× R, ω in O)."""
    world_object, world_tool, _, _ = pose_and_jacobians(q)
    rotation, translation = relative_pose(
        world_object.rotation, world_object.translation, world_tool.rotation, world_tool.translation
    )
    numeric = np.zeros((6, model.nv))
    for i in range(model.nv):
        dq = np.zeros(model.nv)
        dq[i] = step
        wo, wt, _, _ = pose_and_jacobians(pin.integrate(model, q, dq))
        r2, p2 = relative_pose(wo.rotation, wo.translation, wt.rotation, wt.translation)
        numeric[:3, i] = (p2 - translation) / step
        numeric[3:, i] = pin.log3(r2 @ rotation.T) / step
    return numeric


def test_relative_jacobian_matches_pinocchio_finite_differences():
    model, pose_and_jacobians = _sample_arm_frames()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rng.uniform(-math.pi, math.pi, model.nq)
        world_object, world_tool, j_object, j_tool = pose_and_jacobians(q)
        frames = (world_object.rotation, world_object.translation)
        analytic = relative_jacobian(*frames, j_object, world_tool.translation, j_tool)
        numeric = _numeric_relative_jacobian(model, pose_and_jacobians, q)
        np.testing.assert_allclose(analytic, numeric, atol=1e-5)
        # a static object: J_O = None is the same as a zero Jacobian
        np.testing.assert_allclose(
            relative_jacobian(*frames, None, world_tool.translation, j_tool),
            relative_jacobian(*frames, np.zeros_like(j_object), world_tool.translation, j_tool),
        )


def test_angular_mask_per_linkage():
    assert angular_mask(Linkage.CYLINDRICAL).tolist() == [True, False, False, True, True, True]
    assert angular_mask(Linkage.CARTESIAN).tolist() == [False, False, False, True, True, True]


def test_bad_input_is_reported():
    with pytest.raises(ControllerInputError, match="LinkageConstraint"):
        ChainTask.from_constraint("approach")
    with pytest.raises(ControllerInputError, match="margins"):
        ChainTask.from_constraint(APPROACH, margin_linear=-0.1)
    with pytest.raises(ControllerInputError, match="gain"):
        ChainTask.from_constraint(APPROACH, gain=[1.0, 2.0])
    task = ChainTask.from_constraint(APPROACH)
    with pytest.raises(ControllerInputError, match="relative_jacobian"):
        task.evaluate(np.eye(3), np.array([0.3, 0, 0]), np.eye(5))
    with pytest.raises(ControllerInputError, match="rotation"):
        task.evaluate(np.eye(2), np.array([0.3, 0, 0]), np.eye(6))
