"""The look-ahead's tool-frame bound (controller/tool_motion.py): rigorous, and tighter."""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
from symbolink.controller import StepController
from symbolink.controller.tool_motion import SLOT, no_tool_terms, tool_approach
from symbolink.core import ConstraintSet, Linkage, Mode


def _corners(shape) -> np.ndarray:
    """(8, 3): the corners of a coal box in its own frame [m]."""
    half = np.asarray(shape.halfSide)
    return np.array([half * np.array(signs) for signs in itertools.product((-1, 1), repeat=3)])


def _placed(robot, geometry, q: np.ndarray, index: int, points: np.ndarray) -> np.ndarray:
    data, geometry_data = robot.model.createData(), pin.GeometryData(geometry)
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, geometry, geometry_data)
    placement = geometry_data.oMg[index]
    return points @ placement.rotation.T + placement.translation


def test_the_bound_holds_the_blade_corners_motion_and_is_tighter_than_the_reach(
    make_pancake_steps, robot, scene
):
    """At random configurations and commands (up to 3x the velocity limits, cycles up to 40 ms,
    where the second-order term matters), no corner of the blade box moves further than
    ``tool_approach · dt``; at the controller's cycle (5 ms, within the velocity limits) the
    bound is below the broad phase's ``R |q̇|`` nearly always."""
    controller = StepController(make_pancake_steps()[0], robot, scene)
    dampers = controller.safety.dampers
    geometry = dampers.collisions.geometry
    slots = dampers.tools[0][:, SLOT]
    pairs = [p for p in range(dampers.size) if slots[p] >= 0]
    blade = [p for p in pairs if geometry.geometryObjects[geometry.collisionPairs[p].first].name
             == "spatula.blade_0"]  # fmt: skip
    assert pairs and blade
    rng = np.random.default_rng(3)
    tighter = checked = 0
    for _ in range(200):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        scale, dt = float(rng.choice([1.0, 3.0])), float(rng.choice([0.005, 0.01, 0.04]))
        qdot = rng.uniform(-scale, scale, robot.nq) * robot.velocity_limit
        controller.evaluate(q)  # the tool frame's pose and Jacobian at q
        for p in blade:
            first = geometry.collisionPairs[p].first
            corners = _corners(geometry.geometryObjects[first].geometry)
            moved = np.linalg.norm(
                _placed(robot, geometry, q + dt * qdot, first, corners)
                - _placed(robot, geometry, q, first, corners),
                axis=1,
            ).max()
            bound = tool_approach(p, *dampers.tools, qdot, dt) * dt
            assert moved <= bound + 1e-12
            if dt == 0.005 and scale == 1.0:
                tighter += bound < dampers.pair_reach[p] @ np.abs(qdot) * dt
                checked += 1
    assert checked > 20 and tighter >= 0.9 * checked


def test_without_tool_frames_the_bound_is_not_used():
    """``no_tool_terms``: every pair's bound is inf (the look-ahead keeps R |q̇| alone)."""
    tools = no_tool_terms(3, 7)
    assert all(tool_approach(p, *tools, np.ones(7), 0.005) == np.inf for p in range(3))


def _approach_next_to_the_pancake(chain):
    """bench/controller.py's step: the blade next to the pancake, close above the oven."""
    cyl = Linkage.CYLINDRICAL
    return ConstraintSet.build(
        "approach",
        [
            chain(cyl, "oven", {"pitch": (-0.2, 0.2)}, mode=Mode.KEEP),
            chain(cyl, "world", {"roll": (-0.05, 0.05), "yaw": (-0.05, 0.05)}, mode=Mode.KEEP),
            chain(cyl, "pancake", {"height": (0.0, 0.01), "distance": (0.10, 0.12)}),
        ],
    )


def test_the_look_ahead_queries_fewer_pairs_with_the_same_commands(robot, scene, make_chain):
    """Along executions from perturbed starts of a step that brings the blade close above the
    oven, the DLS commands with the tool-frame bound equal those without it (bit for bit),
    with fewer look-ahead queries and fewer cycles that fetch witness points and check the
    damper rows (the tool's speed bound proves them)."""
    step = _approach_next_to_the_pancake(make_chain)
    with_bound = StepController(step, robot, scene)
    without = StepController(step, robot, scene)
    without.safety.dampers.tools = no_tool_terms(without.safety.dampers.size, robot.nq)
    checks = {}
    for name, controller in (("with", with_bound), ("without", without)):
        dampers, checks[name] = controller.safety.dampers, [0]

        def counted(*args, damped=dampers.damped, count=checks[name]):
            count[0] += 1
            return damped(*args)

        dampers.damped = counted
    dt = with_bound.options.dt
    rng = np.random.default_rng(0)
    for _ in range(3):
        start = np.array(scene.q_start) + rng.normal(0.0, 0.15, robot.nq)
        q = np.clip(start, robot.q_lower, robot.q_upper)
        for _ in range(300):
            a, b = with_bound.command(q), without.command(q)
            np.testing.assert_array_equal(a, b)
            q = np.clip(q + dt * a, robot.q_lower, robot.q_upper)
    assert with_bound.safety.dampers.queries < without.safety.dampers.queries
    assert checks["with"][0] < checks["without"][0]
