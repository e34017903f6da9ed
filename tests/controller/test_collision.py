"""Collision geometry, checked pairs, the velocity damper's rows and the penetration record."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from symbolink.controller import DamperParameters, ExecutionOptions, execute
from symbolink.controller.collision import CollisionModel
from symbolink.controller.dampers import CollisionDampers, DistanceRecord


@pytest.fixture(scope="module")
def model(robot, scene):
    return CollisionModel(robot, scene, DamperParameters(), (("spatula.blade", "pancake"),))


def test_the_bundled_robot_has_collision_shapes_with_the_blades_thickness(robot):
    names = [g.name for g in robot.geometry.geometryObjects]
    assert "spatula.blade_0" in names and "spatula_0" in names and "lwr_link_4_0" in names
    blade = robot.geometry.geometryObjects[robot.geometry.getGeometryId("spatula.blade_0")]
    assert 2 * blade.geometry.halfSide == pytest.approx([0.10, 0.08, 0.003])


def test_checked_pairs(model):
    pairs = {(p.first, p.second): p for p in model.pairs}
    # every robot shape against every scene object with a shape (oven, pancake; world has none)
    assert ("lwr_link_3_0", "oven") in pairs and ("spatula_0", "pancake") in pairs
    assert not any("world" in key for key in pairs)
    # self pairs only more than two joints apart: link 2 / link 5 yes, link 2 / link 3 no
    assert ("lwr_link_2_0", "lwr_link_5_0") in pairs
    assert ("lwr_link_2_0", "lwr_link_3_0") not in pairs
    assert ("lwr_link_4_0", "lwr_link_6_0") not in pairs
    # intended contact: the blade (the chain's tool frame) on what the pancake rests on; the
    # blade-pancake pair itself is one the bundled scene allows (sliding under it is the task)
    contact = {key for key, p in pairs.items() if p.safety_distance == pytest.approx(0.001)}
    assert contact == {("spatula.blade_0", "oven")}
    assert ("spatula.blade_0", "pancake") not in pairs


def test_allowed_collisions_are_left_out(robot, scene):
    from dataclasses import replace

    allowed = replace(scene, allowed_collisions=(("spatula", "oven"), ("lwr_link_2", "lwr_link_5")))
    pairs = {(p.first, p.second) for p in CollisionModel(robot, allowed, DamperParameters()).pairs}
    assert ("spatula_0", "oven") not in pairs and ("lwr_link_2_0", "lwr_link_5_0") not in pairs
    assert ("spatula.blade_0", "oven") in pairs


def test_damper_rows_are_the_distance_derivative(robot, scene, model):
    """G q̇ = −ḋ: each row against central differences of coal's distance."""
    dampers = CollisionDampers(model, robot.model)
    data = robot.model.createData()
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(2000):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        pin.computeJointJacobians(robot.model, data, q)
        distances = dampers.measure(data).copy()
        near = np.flatnonzero((distances < 0.05) & (distances > 0.005))
        if not near.size:
            continue
        rows, limits = dampers.rows(data)
        active = np.flatnonzero(distances < 0.05 + dampers.step_reach)
        for k, index in enumerate(active):
            if index not in near:
                continue
            step = 1e-3  # coal's GJK distance is exact to about 1e-6 m
            numeric = np.zeros(robot.nq)
            for j in range(robot.nq):
                for sign in (1, -1):
                    shifted = q.copy()
                    shifted[j] += sign * step
                    pin.computeJointJacobians(robot.model, data, shifted)
                    numeric[j] += sign * dampers.measure(data)[index] / (2 * step)
            np.testing.assert_allclose(rows[k], -numeric, atol=3e-3)
            safety = model.pairs[index].safety_distance
            assert limits[k] == pytest.approx(0.5 * (distances[index] - safety) / (0.05 - safety))
            checked += 1
        if checked >= 6:
            break
    assert checked >= 3


def test_distance_record_keeps_minima_and_one_entry_per_penetration(model):
    record = DistanceRecord(model)
    n = len(model.pairs)
    far = np.full(n, 0.3)
    inside = far.copy()
    inside[2] = -0.002
    deeper = far.copy()
    deeper[2] = -0.004
    for time, distances in enumerate([far, inside, deeper, far, inside]):
        record.observe(0.1 * time, distances)
    assert record.minimum[2] == pytest.approx(-0.004) and record.minimum[0] == pytest.approx(0.3)
    assert [(p.depth, p.time) for p in record.penetrations] == [
        (pytest.approx(0.004), pytest.approx(0.1)),
        (pytest.approx(0.002), pytest.approx(0.4)),
    ]


def test_the_broad_phase_measures_fewer_pairs_and_never_misses_a_near_one(
    robot, scene, model, make_pancake_steps
):
    """Along the executed approach and under steps (the blade comes within millimetres of the
    pancake), pairs skipped by the motion bound were farther than d_i, and every pair within
    d_i has its exact distance (compared with measuring all pairs every cycle)."""
    options = ExecutionOptions(step_timeout=1.5, record_every=0.0)
    report = execute(make_pancake_steps()[:2], robot, scene, options)
    path = np.vstack([s.trajectory.q for s in report.steps])
    culled = CollisionDampers(model, robot.model)
    full = CollisionDampers(model, robot.model)
    data = robot.model.createData()
    near_seen = 0
    for q in path:
        pin.computeJointJacobians(robot.model, data, q)
        fast = culled.measure(data, q).copy()
        exact = full.measure(data).copy()
        near = exact < 0.05 + culled.step_reach
        near_seen += int(near.sum())
        np.testing.assert_allclose(fast[near], exact[near], rtol=0, atol=1e-5)  # GJK precision
        assert (fast[~near] >= (0.05 + culled.step_reach)[~near]).all()
    assert near_seen > 0  # the path does come close to something
    assert culled.queries < 0.5 * full.queries


def test_a_pairs_reach_bounds_how_fast_its_distance_can_fall(robot, model):
    """The broad phase's premise: no pair's distance drops by more than R_p |Δq| [m] (random
    configurations and joint moves of up to 0.3 rad, every pair, coal's distances)."""
    dampers = CollisionDampers(model, robot.model)
    data = robot.model.createData()
    rng = np.random.default_rng(11)
    tightest = 0.0
    for _ in range(150):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        move = rng.uniform(-0.3, 0.3, robot.nq) * (rng.random(robot.nq) < 0.5)
        pin.forwardKinematics(robot.model, data, q)
        before = dampers.measure(data).copy()
        pin.forwardKinematics(robot.model, data, np.clip(q + move, robot.q_lower, robot.q_upper))
        after = dampers.measure(data).copy()
        bound = dampers.pair_reach @ np.abs(move)
        assert (before - after <= bound + 1e-5).all()  # coal's GJK: ~1e-6 m between calls
        tightest = max(tightest, float(np.max((before - after) / np.maximum(bound, 1e-9))))
    assert tightest > 0.2  # the bound is not vacuous: some pair comes that close to it


def test_batched_pair_queries_equal_one_query_per_pair(robot, model):
    """PairQueries.some: from BATCHED_QUERIES pairs on one masked computeDistances, the same
    distances as one computeDistance per pair (bit for bit, warm starts and all); all() after a
    batch measures every pair again."""
    from symbolink.controller.pair_queries import BATCHED_QUERIES, PairQueries

    rng = np.random.default_rng(5)
    data = robot.model.createData()
    batched, single = pin.GeometryData(model.geometry), pin.GeometryData(model.geometry)
    queries = PairQueries(model.geometry, batched)
    size = len(model.pairs)
    got, expected = np.full(size, np.inf), np.full(size, np.inf)
    for trial in range(40):
        q = pin.randomConfiguration(robot.model)
        pin.forwardKinematics(robot.model, data, q)
        for geometry_data in (batched, single):
            pin.updateGeometryPlacements(robot.model, data, model.geometry, geometry_data)
        count = BATCHED_QUERIES + trial % 9 if trial % 3 else 1 + trial % BATCHED_QUERIES
        pairs = np.sort(rng.choice(size, min(count, size), replace=False))
        queries.some(pairs, got)
        for i in pairs:
            expected[i] = pin.computeDistance(model.geometry, single, int(i)).min_distance
        np.testing.assert_array_equal(got, expected)
    every = queries.all()
    pin.computeDistances(model.geometry, single)
    np.testing.assert_array_equal(every, [r.min_distance for r in single.distanceResults])
    assert np.isfinite(every).all() and every.shape == (size,)
