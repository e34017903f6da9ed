"""coal's distance results read in place (controller/result_views.py): the same doubles as the
bindings return, or no view at all."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from symbolink.controller import DamperParameters
from symbolink.controller.collision import CollisionModel
from symbolink.controller.dampers import CollisionDampers
from symbolink.controller.pair_queries import BATCHED_QUERIES, PairQueries
from symbolink.controller.result_views import result_view


@pytest.fixture(scope="module")
def model(robot, scene):
    return CollisionModel(robot, scene, DamperParameters(), (("spatula.blade", "pancake"),))


def test_the_view_is_verified_on_the_first_measurement_and_reads_what_the_bindings_read(
    robot, model
):
    """No view before every pair holds a measurement; after all(), batches read through the
    view equal one computeDistance per pair bit for bit, and so do the witness points."""
    rng = np.random.default_rng(11)
    data = robot.model.createData()
    viewed, single = pin.GeometryData(model.geometry), pin.GeometryData(model.geometry)
    queries = PairQueries(model.geometry, viewed)
    assert queries.view is None
    size = len(model.pairs)
    got, expected = np.full(size, np.inf), np.full(size, np.inf)
    for trial in range(30):
        q = pin.randomConfiguration(robot.model)
        pin.forwardKinematics(robot.model, data, q)
        for geometry_data in (viewed, single):
            pin.updateGeometryPlacements(robot.model, data, model.geometry, geometry_data)
        if trial == 0:
            got[:] = queries.all()
            pin.computeDistances(model.geometry, single)
            assert queries.view is not None  # this build's layout: the view is used
            continue
        pairs = np.sort(rng.choice(size, min(BATCHED_QUERIES + trial % 20, size), replace=False))
        queries.some(pairs, got)
        for i in pairs:
            expected[i] = pin.computeDistance(model.geometry, single, int(i)).min_distance
        np.testing.assert_array_equal(got[pairs], expected[pairs])
        view, stride = queries.view, queries.stride
        for i in pairs:
            result = viewed.distanceResults[int(i)]
            start = int(i) * stride
            np.testing.assert_array_equal(view[start + 1 : start + 4], result.normal)
            np.testing.assert_array_equal(view[start + 4 : start + 7], result.getNearestPoint1())
            np.testing.assert_array_equal(view[start + 7 : start + 10], result.getNearestPoint2())


def test_the_dampers_witness_rows_equal_the_bindings(robot, model):
    """CollisionDampers.rows and .damped through the view equal them from the bindings' loop
    (every pair's rows; the projection of random commands where some pair is active)."""
    rng = np.random.default_rng(3)
    dampers = CollisionDampers(model, robot.model)
    queries = dampers._queries
    data = robot.model.createData()
    limits = (robot.q_lower, robot.q_upper, robot.velocity_limit, 200.0)
    pairs = np.arange(dampers.size)
    projected = 0
    for _ in range(3000):
        q = pin.randomConfiguration(robot.model)
        pin.computeJointJacobians(robot.model, data, q)
        dampers.measure(data)
        if not dampers.active:
            continue
        view = queries.view
        assert view is not None
        qdot = rng.uniform(-1.0, 1.0, robot.nq) * robot.velocity_limit
        viewed = dampers.rows(data, pairs)[0], dampers.damped(q, qdot, data, limits, 1e-12, 0.005)
        queries.view = None  # the bindings' loop
        bound = dampers.rows(data, pairs)[0], dampers.damped(q, qdot, data, limits, 1e-12, 0.005)
        queries.view = view
        np.testing.assert_array_equal(viewed[0], bound[0])
        np.testing.assert_array_equal(viewed[1][0], bound[1][0])
        assert viewed[1][1:] == bound[1][1:]
        projected += viewed[1][1] == 1
        if projected == 10:
            break
    assert projected == 10  # commands were projected


def test_no_view_where_the_results_are_not_in_the_vectors_order(robot, model):
    """Results not at one increasing stride (reversed, repeated) give no view; neither do
    results not yet measured (coal's defaults are not real values) nor none."""
    geometry_data = pin.GeometryData(model.geometry)
    results = list(geometry_data.distanceResults)
    assert result_view(results) is None
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, pin.neutral(robot.model))
    pin.updateGeometryPlacements(robot.model, data, model.geometry, geometry_data)
    pin.computeDistances(model.geometry, geometry_data)
    assert result_view(results) is not None
    assert result_view(results[::-1]) is None
    assert result_view([results[0], results[0], results[1]]) is None
    assert result_view([]) is None
