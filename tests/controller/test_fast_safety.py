"""The fast collision path equals the full one: damper rows only where the command might violate
them, the certified closed-form projection, and no cyclic garbage collection inside a step."""

from __future__ import annotations

import gc

import numpy as np
import pinocchio as pin
import pytest
from symbolink.controller import DamperParameters, ExecutionOptions, StepController, execute, qp
from symbolink.controller.collision import CollisionModel
from symbolink.controller.dampers import CollisionDampers
from symbolink.controller.qp import HardConstraints, project, project_fast
from symbolink.controller.realtime import without_cyclic_gc
from symbolink.controller.safe_command import SafeCommand
from symbolink.controller.step_setup import contact_pairs, spring_pairs


def _path(robot, scene, steps) -> np.ndarray:
    """The configurations of the executed approach and under steps (close to the pancake)."""
    options = ExecutionOptions(step_timeout=1.5, record_every=0.0)
    report = execute(steps, robot, scene, options)
    return np.vstack([s.trajectory.q for s in report.steps])


def test_the_needed_rows_filter_equals_the_every_row_filter(robot, scene, make_pancake_steps):
    """Along the executed approach and under path, with the approach step's DLS command and
    that command at 3x (clipped to the bounds, so that the dampers bind more), the fast filter
    (rows of the pairs with R |q̇| > h only, closed-form projection) returns what the filter
    with every row within reach and daqp returns; some cycles leave rows out, some project."""
    steps = make_pancake_steps()[:2]
    controller = StepController(steps[0], robot, scene)
    dt = controller.options.dt

    def safety(fast: bool) -> SafeCommand:
        return SafeCommand(
            robot,
            scene,
            dt,
            DamperParameters(),
            contact_pairs(steps[0], scene),
            spring_pairs(steps[0], scene),
            fast=fast,
        )

    fast, full = safety(True), safety(False)
    skipped = projected = 0
    for q in _path(robot, scene, steps):
        controller.evaluate(q)
        command = controller.cycle.fast(q, controller.rows)
        lower = np.maximum(-robot.velocity_limit, (robot.q_lower - q) / dt)
        upper = np.minimum(robot.velocity_limit, (robot.q_upper - q) / dt)
        for scale in (1.0, 3.0):
            qdot = np.clip(scale * command, lower, upper)
            got = fast.filter(q, qdot, controller.data)
            expected = full.filter(q, qdot, controller.data)
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
            dampers = fast.dampers
            if dampers.active:
                skipped += int(dampers.needed(qdot)[0].size < dampers.active_count)
            projected += int(not np.array_equal(got, qdot))
    assert skipped > 0 and projected > 0
    assert fast.fallbacks == full.fallbacks


def _random_problem(rng) -> tuple[np.ndarray, HardConstraints]:
    k = int(rng.integers(1, 5))
    rows = rng.normal(size=(k, 7)) * rng.uniform(0.05, 1.0, (k, 1))
    qdot = rng.normal(size=7)
    limits = rows @ qdot - rng.uniform(0.0, 0.5, k) * (rng.random(k) < 0.7)
    bound = rng.uniform(0.3, 3.0)  # small bounds: the closed form is not always the answer
    return qdot, HardConstraints(np.full(7, -bound), np.full(7, bound), rows, limits)


def test_the_certified_closed_form_projection_equals_daqps(monkeypatch):
    """On random problems (1-4 rows, bounds that sometimes bind) project_fast equals daqp's
    project; both the closed form and the fallback to daqp are taken."""
    calls = {"daqp": 0}

    def counted(qdot, hard):
        calls["daqp"] += 1
        return project(qdot, hard)

    monkeypatch.setattr(qp, "project", counted)
    rng = np.random.default_rng(3)
    trials = 2000
    for _ in range(trials):
        qdot, hard = _random_problem(rng)
        got, expected = project_fast(qdot, hard), project(qdot, hard)
        assert got.feasible == expected.feasible
        np.testing.assert_allclose(got.velocity, expected.velocity, rtol=0, atol=1e-9)
        assert not got.feasible or (hard.G @ got.velocity <= hard.h + 1e-9).all()
    assert 0 < calls["daqp"] < trials  # some by the closed form, some fall back


def test_the_control_loop_runs_without_the_cyclic_collector(robot, scene, make_pancake_steps):
    """During a step's control cycles the collector is off; after the run it is on again."""
    seen: list[bool] = []
    original = StepController.command

    def command(self, q):
        seen.append(gc.isenabled())
        return original(self, q)

    assert gc.isenabled()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(StepController, "command", command)
        execute(make_pancake_steps()[:1], robot, scene, ExecutionOptions(step_timeout=0.2))
    assert seen and not any(seen)
    assert gc.isenabled()


def test_the_collector_pause_restores_its_state_also_on_error():
    @without_cyclic_gc
    def fails():
        assert not gc.isenabled()
        raise ValueError("inside")

    assert gc.isenabled()
    with pytest.raises(ValueError, match="inside"):
        fails()
    assert gc.isenabled()
    gc.disable()
    try:
        with pytest.raises(ValueError):
            fails()
        assert not gc.isenabled()  # it was off before: it stays off
    finally:
        gc.enable()


def test_rows_of_object_pairs_alone_equal_those_among_self_pairs(robot, scene):
    """A damper row of a robot-object pair is the same whether it is computed alone (the
    object's witness point has no Jacobian term) or together with self-collision pairs."""
    model = CollisionModel(robot, scene, DamperParameters())
    dampers = CollisionDampers(model, robot.model)
    kinds = np.array([p.kind for p in model.pairs])
    objects, selves = np.flatnonzero(kinds == "object"), np.flatnonzero(kinds == "self")
    data = robot.model.createData()
    rng = np.random.default_rng(8)
    for _ in range(20):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        pin.computeJointJacobians(robot.model, data, q)
        dampers.measure(data)
        alone, _ = dampers.rows(data, objects)
        mixed, _ = dampers.rows(data, np.concatenate((objects, selves[:3])))
        np.testing.assert_allclose(alone, mixed[: objects.size], rtol=0, atol=1e-12)
        assert np.abs(alone).max() > 0  # the rows are not trivially zero


def test_the_broad_phase_finds_the_pairs_within_reach_on_random_walks(robot, scene):
    """On random joint-space walks at up to the velocity limits (200 Hz, a new direction now
    and then, a jump between walks), the pairs the broad phase has within d_i + step_reach are
    those that measuring every pair finds there (up to coal's 1e-5 m between calls), with their
    fresh distances."""
    model = CollisionModel(robot, scene, DamperParameters(), (("spatula.blade", "pancake"),))
    culled, full = CollisionDampers(model, robot.model), CollisionDampers(model, robot.model)
    reach = DamperParameters().influence_distance + culled.step_reach
    data = robot.model.createData()
    rng = np.random.default_rng(21)
    step = robot.velocity_limit * 0.005
    within = 0
    for _ in range(6):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        direction = rng.uniform(-1.0, 1.0, robot.nq)
        for _ in range(250):
            if rng.random() < 0.05:
                direction = rng.uniform(-1.0, 1.0, robot.nq)
            q = np.clip(q + direction * step, robot.q_lower, robot.q_upper)
            pin.computeJointJacobians(robot.model, data, q)
            fast = culled.measure(data, q)
            exact = full.measure(data)
            inside = exact < reach - 1e-5
            assert (fast[inside] < reach[inside]).all()
            np.testing.assert_allclose(fast[inside], exact[inside], rtol=0, atol=1e-5)
            assert (exact[fast < reach] < reach[fast < reach] + 1e-5).all()
            within += int(inside.sum())
    assert within > 0
    assert culled.queries < 0.5 * full.queries
