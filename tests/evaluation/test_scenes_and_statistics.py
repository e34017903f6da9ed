"""Named scenes, tool mounts and the Wilson intervals of the evaluation (issue 10)."""

from __future__ import annotations

import numpy as np
import pytest
from symbolink.controller.tool_mount import mount_tool, rotation_from_quaternion
from symbolink.evaluation.protocol import EvaluationError
from symbolink.evaluation.runner import EvaluationConfig, run_evaluation
from symbolink.evaluation.scenes import HANDLE_CRANK, MOUNTS, choose_scene, load_choice
from symbolink.evaluation.statistics import wilson_interval


def test_wilson_interval_matches_published_values():
    # Wilson 95 % for 15 of 30 is 0.3315 .. 0.6685; 0 of 30 has upper bound 0.1135.
    np.testing.assert_allclose(wilson_interval(15, 30), (0.33154, 0.66846), atol=1e-4)
    np.testing.assert_allclose(wilson_interval(0, 30), (0.0, 0.11351), atol=1e-4)
    lo, hi = wilson_interval(30, 30)
    assert hi == pytest.approx(1.0) and lo == pytest.approx(1 - 0.11351, abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson_interval(4, 3)


def _relative(robot, q, frame):
    r_f, p_f = robot.frame_pose(q, "lwr_flange")
    r_t, p_t = robot.frame_pose(q, frame)
    return r_f.T @ r_t, r_f.T @ (p_t - p_f)


@pytest.mark.parametrize("name", sorted(MOUNTS))
def test_every_mount_puts_the_blade_where_it_says(robot, name):
    mount = MOUNTS[name]
    mounted = mount.apply(robot)
    q = np.linspace(-0.5, 0.5, robot.nq)
    rotation, position = _relative(mounted, q, "spatula.blade")
    wire = mount.to_wire(mounted)
    np.testing.assert_allclose(position, wire["position_m"], atol=1e-6)
    np.testing.assert_allclose(
        rotation, rotation_from_quaternion(wire["quaternion_xyzw"]), atol=1e-5
    )
    if mount.position_m is not None:
        np.testing.assert_allclose(position, mount.position_m, atol=1e-9)
    # the grip is 0.25 m behind the blade along a handle cranked 30° up out of the blade's plane
    _, grip = _relative(mounted, q, "spatula")
    back = grip - position
    assert np.linalg.norm(back) == pytest.approx(0.25)
    in_blade = rotation.T @ back / 0.25  # in the blade's frame: x (handle), z (face normal)
    expected = [-np.cos(HANDLE_CRANK), 0.0, np.sin(HANDLE_CRANK)]
    np.testing.assert_allclose(in_blade, expected, atol=1e-9)


def test_mounting_moves_the_tool_collision_shapes_with_the_frames(robot):
    import pinocchio as pin

    mounted = MOUNTS["authors"].apply(robot)
    q = np.zeros(robot.nq)
    data, geometry_data = mounted.model.createData(), pin.GeometryData(mounted.geometry)
    pin.framesForwardKinematics(mounted.model, data, q)
    pin.updateGeometryPlacements(mounted.model, data, mounted.geometry, geometry_data)
    names = [g.name for g in mounted.geometry.geometryObjects]
    blade_shape = geometry_data.oMg[names.index("spatula.blade_0")]
    blade_frame = data.oMf[mounted.model.getFrameId("spatula.blade")]
    np.testing.assert_allclose(blade_shape.translation, blade_frame.translation, atol=1e-9)


def test_mounting_copies_the_robot(robot):
    before = robot.frame_pose(np.zeros(robot.nq), "spatula.blade")[1]
    mount_tool(robot, (0.1, 0.2, 0.3), (0, 0, 0, 1))
    np.testing.assert_allclose(robot.frame_pose(np.zeros(robot.nq), "spatula.blade")[1], before)


def test_authors_mount_is_about_a_third_of_a_metre_out_and_not_on_the_axis():
    position = np.asarray(MOUNTS["authors"].position_m)
    assert np.linalg.norm(position) == pytest.approx(0.32, abs=0.005)
    assert np.linalg.norm(position[:2]) > 0.25  # mostly sideways: a flip is not a wrist roll


def test_paper_scene_puts_the_oven_top_where_the_released_script_does(robot):
    choice = choose_scene(None)
    assert (choice.name, choice.mount.name) == ("paper", "authors")
    _, scene = load_choice(choice, robot)
    oven = scene.object_pose("oven").translation
    np.testing.assert_allclose(oven + np.array([0, 0, 0.05]), [1.150, 0.0, 0.763], atol=1e-9)


def test_scene_choices_and_bad_names(tmp_path):
    assert choose_scene("onaxis").mount.name == "onaxis"
    assert choose_scene("paper", "hand").mount.name == "hand"
    with pytest.raises(EvaluationError, match="neither a named scene"):
        choose_scene("kitchen")
    with pytest.raises(EvaluationError, match="unknown tool mount"):
        choose_scene("paper", "teeth")


def test_seeds_multiply_trials_and_each_seed_has_its_own_targets(pancake_translation, robot):
    robot_mounted, scene = load_choice(choose_scene("paper"), robot)
    config = EvaluationConfig(trials=1, seed=2, seeds=2, constraint_timeout=5, pose_timeout=2)
    evaluation = run_evaluation(pancake_translation, robot_mounted, scene, config)
    assert [(t.seed, t.index) for t in evaluation.trials] == [(2, 0), (3, 0)]
    assert set(evaluation.pose_targets) == {2, 3}
    assert evaluation.trials[0].offset != evaluation.trials[1].offset
    ci = evaluation.intervals("constraint")
    counts = evaluation.counts("constraint")
    assert ci["total"] == [round(v, 4) for v in wilson_interval(counts["total"], 8)]


def test_sweep_has_one_row_per_mount_and_box(pancake_translation, robot, tmp_path):
    from symbolink.evaluation.protocol import Box
    from symbolink.evaluation.sweep import format_sweep, run_sweep, sweep_chart

    _, scene = load_choice(choose_scene("paper"), robot)
    config = EvaluationConfig(trials=1, constraint_timeout=5, pose_timeout=2)
    boxes = {"tiny": Box((0.01, 0.01, 0.01))}
    rows = run_sweep(pancake_translation, robot, scene, config, ("authors", "onaxis"), boxes)
    assert [(r["mount"], r["box"]) for r in rows] == [("authors", "tiny"), ("onaxis", "tiny")]
    for row in rows:
        assert row["cells"] == 4
        assert 0 <= row["constraint"]["total"] <= 4 and 0 <= row["pose"]["total"] <= 4
    assert "authors" in format_sweep(rows)
    assert sweep_chart(tmp_path / "s.png", rows, "t").stat().st_size > 5_000
