"""The executor: convergence, timeouts, reports, other robots (priorities and the rank test:
test_executor_priorities.py)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from symbolink.controller import (
    ControllerError,
    ExecutionOptions,
    FailureReason,
    Pose,
    SceneError,
    StepController,
    execute,
    load_panda,
)
from symbolink.core import ConstraintSet, Linkage, Translation
from symbolink.service.report_answers import ExecutionReportOut, StepReportOut

CYL = Linkage.CYLINDRICAL
CART = Linkage.CARTESIAN
INF = math.inf


def _blade_in(robot, scene, q, obj):
    """The blade's pose in object ``obj``'s frame, from forward kinematics (not the controller)."""
    rotation_base, position_base = robot.frame_pose(q, "spatula.blade")
    rotation_world, position_world = scene.base.compose((rotation_base, position_base))
    rotation_object, position_object = scene.object_pose(obj)
    return (
        rotation_object.T @ rotation_world,
        rotation_object.T @ (position_world - position_object),
    )


def test_convergence_from_random_starts(make_chain, robot, scene):
    """A box in front of the oven, blade horizontal: reached from random configurations."""
    box = make_chain(CART, "oven", {"x": (-0.25, -0.2), "y": (-0.05, 0.05), "z": (0.15, 0.2)})
    level = make_chain(CART, "world", {"roll": (-0.05, 0.05), "yaw": (-0.05, 0.05)})
    step = ConstraintSet.build("box", [box, level])
    rng = np.random.default_rng(11)
    reached = 0
    for _ in range(8):
        q0 = rng.uniform(robot.q_lower * 0.6, robot.q_upper * 0.6)
        report = execute([step], robot, scene, ExecutionOptions(step_timeout=10.0), q_start=q0)
        result = report.steps[0]
        if not result.reached:
            continue
        reached += 1
        rotation, position = _blade_in(robot, scene, report.q_final, "oven")
        assert -0.25 - 0.015 <= position[0] <= -0.2 + 0.015
        assert -0.05 - 0.015 <= position[1] <= 0.05 + 0.015
        assert 0.15 - 0.015 <= position[2] <= 0.2 + 0.015
        # horizontal blade: its normal (z) is vertical, within the angular tolerance
        assert abs(rotation[2, 2]) >= math.cos(0.05 * math.sqrt(2) + 0.1)
        assert all(axis.satisfied for chain in result.chains for axis in chain.axes)
    assert reached >= 7


def test_pancake_steps_succeed_on_the_bundled_scene(make_pancake_steps, robot, scene):
    # without geometry (the paper's kinematic set-up) every step is reached
    report = execute(make_pancake_steps(), robot, scene, ExecutionOptions(collisions=False))
    assert [s.name for s in report.steps] == ["approach", "under", "lift", "flip"]
    assert report.reached, [(s.name, s.reason) for s in report.steps]
    assert ExecutionReportOut.wire_of(report)["steps"][0]["min_distances"] == []
    _, over_oven = _blade_in(robot, scene, report.q_final, "oven")
    assert over_oven[2] > 0.15 - 0.015  # keep over: height > 0.15 above the oven's centre
    assert np.hypot(over_oven[0], over_oven[1]) < 0.15 + 0.015
    rotation, _ = _blade_in(robot, scene, report.q_final, "world")
    # flipped: the blade's face normal turned 0.6π about its pointing axis
    assert rotation[2, 2] == pytest.approx(math.cos(0.6 * math.pi), abs=0.15)


@pytest.mark.parametrize("mode", ["dls", "qp"])
def test_with_collisions_no_pancake_step_enters_an_object(mode, make_pancake_steps, robot, scene):
    """'under' asks for the blade between the oven's top and the pancake's centre plane: with
    geometry every step is reached — the blade may touch the oven (contact distance 1 mm) but
    not enter it, the offset handle stays clear — and no checked shape ever enters another."""
    options = ExecutionOptions(mode=mode, step_timeout=4.0)
    report = execute(make_pancake_steps(), robot, scene, options)
    reached = {s.name: s.reached for s in report.steps}
    assert reached == {"approach": True, "under": True, "lift": True, "flip": True}
    assert report.penetrations == ()
    under = report.step("under")
    blade_oven = next(d for d in under.min_distances if d.pair == ("spatula.blade", "oven"))
    assert blade_oven.safety_distance == pytest.approx(0.001)
    assert 0.0 < blade_oven.distance < 0.01  # the blade ends just above the oven's top
    assert all(d.distance >= d.safety_distance - 1e-3 for d in under.min_distances)
    wire = ExecutionReportOut.wire_of(report)
    assert wire["controller"] == mode and wire["penetrations"] == 0
    assert wire["steps"][1]["min_distances"][0]["distance"] == pytest.approx(
        under.min_distances[0].distance
    )


def test_moved_oven_is_still_handled(make_pancake_steps, robot, scene):
    position = scene.object_pose("oven").translation + np.array([0.1, 0.1, -0.15])
    moved = scene.with_object_pose("oven", Pose.from_rpy(position, [0, 0, 0.4]))
    report = execute(make_pancake_steps(), robot, moved, ExecutionOptions(collisions=False))
    assert report.reached, [(s.name, s.reason) for s in report.steps]


def test_an_unreachable_step_ends_in_a_timeout(make_chain, robot, scene):
    far = make_chain(CYL, "oven", {"distance": (5.0, 6.0)})
    reachable = make_chain(CYL, "world", {"height": (0.2, 0.3)})
    options = ExecutionOptions(step_timeout=0.5)
    report = execute(
        [ConstraintSet.build("far", [far]), ConstraintSet.build("up", [reachable])],
        robot,
        scene,
        options,
    )
    first, second = report.steps
    assert not first.reached and first.reason is FailureReason.TIMEOUT
    assert first.time == pytest.approx(0.5)
    assert first.cycles == 100
    (distance,) = first.chains[0].axes
    assert distance.axis == "distance" and not distance.satisfied and distance.value < 5.0
    # the next step starts where the robot is
    np.testing.assert_array_equal(second.q_start, first.q_end)
    assert second.reached
    assert not report.reached
    assert StepReportOut.wire_of(first)["reason"] == "timeout"


def test_an_incompatible_step_is_not_executed(make_chain, robot, scene):
    low = make_chain(CYL, "world", {"height": (0.0, 0.1)}, action="keep low")
    high = make_chain(CYL, "world", {"height": (0.3, 0.4)}, action="lift")
    bad = ConstraintSet.build("bad", [low, high])
    assert not bad.compatible
    ok = ConstraintSet.build("ok", [high])
    report = execute([bad, ok], robot, scene)
    first, second = report.steps
    assert not first.reached and first.reason is FailureReason.INCOMPATIBLE
    assert first.cycles == 0 and first.conflicts
    np.testing.assert_array_equal(first.q_end, first.q_start)
    assert StepReportOut.wire_of(first)["conflicts"][0]["axis"] == "height"
    assert second.reached
    with pytest.raises(ControllerError, match="incompatible"):
        StepController(bad, robot, scene)


def test_fast_path_matches_the_reference_functions(make_pancake_steps, robot, scene):
    rng = np.random.default_rng(5)
    for step in make_pancake_steps():
        fast = StepController(step, robot, scene)
        reference = StepController(step, robot, scene, fast=False)
        for _ in range(40):
            q = rng.uniform(robot.q_lower, robot.q_upper)
            q[rng.random(robot.nq) < 0.2] = robot.q_upper[0] * 0.99  # some joints near limits
            q = np.clip(q, robot.q_lower, robot.q_upper)
            np.testing.assert_allclose(fast.command(q), reference.command(q), rtol=1e-6, atol=1e-6)
            for a, b in zip(fast.states, reference.states, strict=True):
                for field in a._fields:
                    np.testing.assert_allclose(getattr(a, field), getattr(b, field), atol=1e-12)
            assert fast.complete == reference.complete


def test_execution_is_deterministic(make_pancake_steps, robot, scene):
    first = execute(make_pancake_steps(), robot, scene)
    second = execute(make_pancake_steps(), robot, scene)
    np.testing.assert_array_equal(first.q_final, second.q_final)
    assert [s.cycles for s in first.steps] == [s.cycles for s in second.steps]
    assert ExecutionReportOut.wire_of(first) == ExecutionReportOut.wire_of(second)


def test_report_is_json_with_a_trajectory(make_pancake_steps, robot, scene):
    options = ExecutionOptions(record_every=0.05)
    report = execute(Translation(tuple(make_pancake_steps())), robot, scene, options)
    wire = ExecutionReportOut.wire_of(report)
    text = json.dumps(wire, allow_nan=False)
    assert '"reached": true' in text
    step = wire["steps"][0]
    assert step["name"] == "approach" and step["time"] > 0
    trajectory = step["trajectory"]
    assert len(trajectory["times"]) == len(trajectory["q"]) >= 2
    assert trajectory["times"][1] == pytest.approx(0.05)
    assert len(trajectory["chains"]) == len(step["chains"])
    axes = {a["axis"]: a for c in step["chains"] for a in c["axes"]}
    assert axes["pitch"]["range"] == [-0.2, 0.2]
    assert set(axes) == {"pitch", "roll", "yaw", "height", "distance"}
    assert len(wire["q_final"]) == 7
    assert report.step("lift").reached
    with pytest.raises(Exception, match="unknown step"):
        report.step("jump")


@pytest.mark.parametrize("record_every", [1e308, 1e6])
def test_a_sampling_period_longer_than_the_step_records_its_start_and_end(
    record_every, make_pancake_steps, robot, scene
):
    # 1e308 / dt overflows to inf: the period is capped, not an OverflowError
    options = ExecutionOptions(record_every=record_every)
    report = execute(Translation(tuple(make_pancake_steps())[:1]), robot, scene, options)
    trajectory = report.steps[0].trajectory
    assert trajectory is not None and trajectory.times[0] == 0.0
    assert list(trajectory.times) == [0.0, report.steps[0].time]


def test_unbounded_range_ends_are_null_on_the_wire(make_chain, robot, scene):
    lift = make_chain(CYL, "world", {"height": (0.2, INF)})
    wire = ExecutionReportOut.wire_of(execute([ConstraintSet.build("lift", [lift])], robot, scene))
    assert wire["steps"][0]["chains"][0]["axes"][0]["range"] == [0.2, None]


def test_panda_runs_a_step(make_chain, scene):
    panda = load_panda()
    q_start = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    panda_scene = scene.with_robot(
        base=Pose.from_rpy([0.0, -0.2, 0.75], [0, 0, 0]),
        q_start=q_start,
        tool_frames={"spatula.blade": "panda_hand_tcp"},
    )
    over = make_chain(CYL, "oven", {"distance": (0.0, 0.1), "height": (0.2, 0.25)})
    report = execute([ConstraintSet.build("over", [over])], panda, panda_scene)
    step = report.steps[0]
    assert step.reached, step.chains
    assert np.all(report.q_final >= panda.q_lower) and np.all(report.q_final <= panda.q_upper)
    rotation, position = panda.frame_pose(report.q_final, "panda_hand_tcp")
    world = panda_scene.base.compose((rotation, position)).translation
    oven = panda_scene.object_pose("oven").translation
    assert np.hypot(*(world - oven)[:2]) <= 0.1 + 0.015
    assert 0.2 - 0.015 <= (world - oven)[2] <= 0.25 + 0.015


def test_unknown_tool_frame_is_a_scene_error(make_chain, robot, scene):
    spoon = make_chain(CYL, "oven", {"height": (0.1, 0.2)}, tool="spoon")
    with pytest.raises(SceneError, match="spoon"):
        execute([ConstraintSet.build("s", [spoon])], robot, scene)
    shelf = make_chain(CYL, "shelf", {"height": (0.1, 0.2)})
    with pytest.raises(SceneError, match="shelf"):
        execute([ConstraintSet.build("s", [shelf])], robot, scene)


def test_bad_inputs(make_chain, robot, scene):
    step = ConstraintSet.build("s", [make_chain(CYL, "oven", {"height": (0.1, 0.2)})])
    with pytest.raises(ControllerError, match="outside the joint limits"):
        execute([step], robot, scene, q_start=robot.q_upper + 0.1)
    with pytest.raises(ControllerError, match="7 joints"):
        execute([step], robot, scene, q_start=[0.0, 0.0])
    with pytest.raises(ControllerError, match="ConstraintSet"):
        execute(["approach"], robot, scene)
    for bad in (dict(dt=0.0), dict(step_timeout=-1.0), dict(gain=float("nan"))):
        with pytest.raises(ControllerError, match=next(iter(bad))):
            ExecutionOptions(**bad)
    with pytest.raises(ControllerError, match="record_every"):
        ExecutionOptions(record_every=-0.1)
    with pytest.raises(ControllerError, match=r"dt must be >= 1e-06 s"):
        ExecutionOptions(dt=1e-320)  # 1 / dt would overflow to inf


def test_empty_step_is_complete_at_once(robot, scene):
    report = execute([ConstraintSet.build("nothing", [])], robot, scene)
    assert report.steps[0].reached and report.steps[0].cycles == 0


def test_step_controller_checks_its_configuration(make_chain, robot, scene):
    step = ConstraintSet.build("s", [make_chain(CYL, "oven", {"height": (0.1, 0.2)})])
    controller = StepController(step, robot, scene)
    with pytest.raises(ControllerError, match="7 joint values"):
        controller.command(np.zeros(3))
    with pytest.raises(ControllerError, match="NaN"):
        controller.command(np.full(7, np.nan))
    qdot = controller.command([0.0, 0.3, 0.0, -1.2, 0.0, 0.6, 0.0])  # a list is converted
    assert qdot.shape == (7,) and np.isfinite(qdot).all()
