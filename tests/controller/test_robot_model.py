"""The bundled LWR4+ model: dimensions, limits from the datasheet, kinematics, errors."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from symbolink.controller import RobotModelError, load_panda, load_robot
from symbolink.controller.robot_model import bundled_urdf_path
from symbolink.core import SymbolinkError

# LBR 4+ figures (the URDF's header comment): joint limits and velocity limits in degrees.
POSITION_LIMITS_DEG = [170, 120, 170, 120, 170, 120, 170]
VELOCITY_LIMITS_DEG = [110, 110, 128, 128, 204, 184, 184]
FLANGE_HEIGHT = 0.3105 + 0.4 + 0.39 + 0.078  # [m] base -> flange, arm straight up


def test_dimensions_and_frames(robot):
    assert robot.nq == 7
    assert len(robot.joint_names) == 7
    for frame in ("lwr_flange", "spatula", "spatula.blade"):
        assert frame in robot.frame_names
        assert isinstance(robot.frame_id(frame), int)


def test_limits_match_the_datasheet(robot):
    np.testing.assert_allclose(robot.q_upper, np.radians(POSITION_LIMITS_DEG), atol=1e-9)
    np.testing.assert_allclose(robot.q_lower, -np.radians(POSITION_LIMITS_DEG), atol=1e-9)
    np.testing.assert_allclose(robot.velocity_limit, np.radians(VELOCITY_LIMITS_DEG), atol=1e-9)
    assert np.all(robot.neutral >= robot.q_lower) and np.all(robot.neutral <= robot.q_upper)


def test_straight_up_puts_the_flange_at_the_summed_link_lengths(robot):
    rotation, position = robot.frame_pose(np.zeros(7), "lwr_flange")
    np.testing.assert_allclose(position, [0.0, 0.0, FLANGE_HEIGHT], atol=1e-12)
    np.testing.assert_allclose(rotation, np.eye(3), atol=1e-12)


def test_spatula_frames_follow_the_convention(robot):
    """Blade x along the handle (flange z, pointing away), blade z normal to the face."""
    q = np.zeros(7)
    _, flange = robot.frame_pose(q, "lwr_flange")
    grip_rotation, grip = robot.frame_pose(q, "spatula")
    blade_rotation, blade = robot.frame_pose(q, "spatula.blade")
    np.testing.assert_allclose(blade_rotation[:, 0], [0, 0, 1], atol=1e-9)  # x = flange z
    np.testing.assert_allclose(blade_rotation[:, 2], [1, 0, 0], atol=1e-9)  # z = flange x
    np.testing.assert_allclose(grip_rotation, blade_rotation, atol=1e-12)
    assert np.linalg.det(blade_rotation) == pytest.approx(1.0)
    # the blade lies further out along the handle than the grip, which lies beyond the flange
    assert flange[2] < grip[2] < blade[2]
    np.testing.assert_allclose(blade - grip, [0, 0, 0.25], atol=1e-9)


def test_bending_the_shoulder_moves_the_flange_in_a_circle(robot):
    """Only A2 bent by 90°: the arm above the shoulder lies horizontal at shoulder height."""
    q = np.zeros(7)
    q[1] = math.pi / 2
    _, position = robot.frame_pose(q, "lwr_flange")
    np.testing.assert_allclose(position[2], 0.3105, atol=1e-9)
    np.testing.assert_allclose(np.hypot(position[0], position[1]), 0.4 + 0.39 + 0.078, atol=1e-9)


@pytest.mark.parametrize("frame", ["spatula.blade", "lwr_flange"])
def test_jacobian_matches_finite_differences(robot, frame):
    rng = np.random.default_rng(7)
    step = 1e-6
    for _ in range(5):
        q = robot.random_configuration(rng, shrink=0.1)
        jacobian = robot.frame_jacobian(q, frame)
        numeric = np.zeros((6, robot.nq))
        for i in range(robot.nq):
            dq = np.zeros(robot.nq)
            dq[i] = step
            r_plus, p_plus = robot.frame_pose(q + dq, frame)
            r_minus, p_minus = robot.frame_pose(q - dq, frame)
            numeric[:3, i] = (p_plus - p_minus) / (2 * step)
            numeric[3:, i] = pin.log3(r_plus @ r_minus.T) / (2 * step)
        np.testing.assert_allclose(jacobian, numeric, atol=1e-6)


def test_mounted_robot_reports_world_poses(robot):
    base_rotation = pin.rpy.rpyToMatrix(0.3, -0.2, 1.0)
    base_position = np.array([0.1, -0.4, 0.9])
    mounted = robot.with_base(base_rotation, base_position)
    q = np.array([0.2, 0.5, -0.3, -1.2, 0.4, 0.8, 0.1])
    r_base, p_base = robot.frame_pose(q, "spatula.blade")
    r_world, p_world = mounted.frame_pose(q, "spatula.blade")
    np.testing.assert_allclose(r_world, base_rotation @ r_base, atol=1e-12)
    np.testing.assert_allclose(p_world, base_rotation @ p_base + base_position, atol=1e-12)
    j_base = robot.frame_jacobian(q, "spatula.blade")
    j_world = mounted.frame_jacobian(q, "spatula.blade")
    np.testing.assert_allclose(j_world[:3], base_rotation @ j_base[:3], atol=1e-12)
    np.testing.assert_allclose(j_world[3:], base_rotation @ j_base[3:], atol=1e-12)


def test_unknown_frame_lists_the_known_ones(robot):
    with pytest.raises(RobotModelError) as info:
        robot.frame_id("spatual.blade")
    message = str(info.value)
    assert "spatual.blade" in message and "'spatula.blade'" in message and "lwr_flange" in message
    assert isinstance(info.value, SymbolinkError)


def test_bad_configuration_is_refused(robot):
    with pytest.raises(RobotModelError, match="7 joint values"):
        robot.frame_pose(np.zeros(6), "spatula")
    with pytest.raises(RobotModelError, match="NaN"):
        robot.frame_pose(np.full(7, np.nan), "spatula")


def test_robot_file_outside_the_allowed_directory_is_refused(tmp_path):
    allowed = tmp_path / "robots"
    allowed.mkdir()
    with pytest.raises(RobotModelError, match="outside the allowed directory"):
        load_robot(bundled_urdf_path(), allowed_dir=allowed)
    sneaky = allowed / ".." / "elsewhere.urdf"
    with pytest.raises(RobotModelError, match="outside the allowed directory"):
        load_robot(sneaky, allowed_dir=allowed)
    inside = allowed / "lwr.urdf"
    inside.write_text(bundled_urdf_path().read_text())
    assert load_robot(inside, allowed_dir=allowed).nq == 7


def test_missing_and_broken_files_raise_clear_errors(tmp_path):
    with pytest.raises(RobotModelError, match="does not exist"):
        load_robot(tmp_path / "nope.urdf")
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'/><joint")
    with pytest.raises(RobotModelError, match="cannot read robot file"):
        load_robot(broken)


def test_a_directory_is_named_as_such(tmp_path):
    with pytest.raises(RobotModelError, match="is a directory, not a URDF file") as info:
        load_robot(tmp_path)
    assert "does not exist" not in str(info.value)
    assert info.value.details["path"] == str(tmp_path)


@pytest.mark.parametrize(
    ("content", "needles"),
    [
        ("this is not XML\n", ("not well-formed XML at line 1, column 1", "syntax error")),
        ("<robot name='x'>\n  <link name='a'/>\n</robobo>", ("line 3, column 3", "mismatched")),
        ("<html><body/></html>", ("root element is <html>, not <robot>",)),
        ("  \n", ("the file is empty",)),
    ],
    ids=["text", "mismatched-tag", "wrong-root", "empty"],
)
def test_a_file_that_is_not_urdf_xml_is_refused_before_the_urdf_parser(
    tmp_path, capfd, content, needles
):
    """Checked in Python first: one message with the XML error's line and (1-based) column, and
    nothing from urdfdom on file descriptor 2 (capfd sees what C++ code writes there)."""
    path = tmp_path / "robot.urdf"
    path.write_text(content)
    with pytest.raises(RobotModelError, match="cannot read robot file") as info:
        load_robot(path)
    for needle in needles:
        assert needle in str(info.value)
    assert str(path) in str(info.value)
    assert capfd.readouterr().err == ""


def test_a_namespaced_robot_root_still_reaches_the_urdf_parser(tmp_path):
    path = tmp_path / "one.urdf"
    path.write_text(_one_joint_urdf("revolute").replace("<robot ", "<robot xmlns='urn:x' ", 1))
    assert load_robot(path).nq == 1


def _one_joint_urdf(joint: str) -> str:
    return (
        "<robot name='one'><link name='base'/><link name='tip'/>"
        f"<joint name='j' type='{joint}'><parent link='base'/><child link='tip'/>"
        "<axis xyz='0 0 1'/>"
        + ("<limit lower='-1' upper='1' velocity='1' effort='1'/>" if joint == "revolute" else "")
        + "</joint></robot>"
    )


def test_continuous_joints_are_refused(tmp_path):
    path = tmp_path / "continuous.urdf"
    path.write_text(_one_joint_urdf("continuous"))
    with pytest.raises(RobotModelError, match="continuous") as info:
        load_robot(path)
    assert info.value.details["joints"] == ["j"]


def test_a_small_valid_robot_loads(tmp_path):
    path = tmp_path / "one.urdf"
    path.write_text(_one_joint_urdf("revolute"))
    model = load_robot(path)
    assert model.nq == 1
    np.testing.assert_allclose(model.q_upper, [1.0])


def test_panda_from_example_robot_data():
    panda = load_panda()
    assert panda.nq == 7  # the two finger joints are locked
    assert "panda_hand_tcp" in panda.frame_names
    assert panda.velocity_limit.min() > 0
    rotation, position = panda.frame_pose(panda.neutral, "panda_hand_tcp")
    assert np.isfinite(position).all() and np.linalg.det(rotation) == pytest.approx(1.0)


def test_locking_an_unknown_joint_lists_the_joints():
    from symbolink.controller.robot_model import example_robot_data_urdf

    with pytest.raises(RobotModelError, match="panda_joint1"):
        load_robot(example_robot_data_urdf("panda"), locked_joints=["panda_fnger_joint1"])
