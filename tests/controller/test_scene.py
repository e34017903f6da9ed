"""Scene files: the bundled pancake scene, poses, parents, and the errors of bad files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from symbolink.controller import Pose, SceneError, load_scene, scene_from_dict
from symbolink.controller.scene_file import bundled_scene_path


def _minimal(**objects):
    return {
        "name": "t",
        "robot": {
            "base": {"position": [0, 0, 0]},
            "tool_frames": {"spatula.blade": "spatula.blade"},
        },
        "objects": objects,
    }


def test_bundled_scene_has_the_pancake_setup(scene, robot):
    assert set(scene.object_names) >= {"oven", "pancake", "world"}
    oven = scene.objects["oven"]
    assert oven.shape.kind == "cylinder"
    assert oven.shape.radius == pytest.approx(0.15) and oven.shape.height == pytest.approx(0.10)
    assert scene.objects["pancake"].shape.radius == pytest.approx(0.07)
    oven_rotation, oven_position = scene.object_pose("oven")
    _, pancake_position = scene.object_pose("pancake")
    world_rotation, world_position = scene.object_pose("world")
    # the pancake lies on the oven's top surface: oven half height + pancake half height
    np.testing.assert_allclose(pancake_position - oven_position, [0, 0, 0.05 + 0.005], atol=1e-12)
    # world is gravity aligned, at the oven's top surface
    np.testing.assert_allclose(world_rotation, np.eye(3), atol=1e-12)
    assert world_position[2] == pytest.approx(oven_position[2] + 0.05)
    np.testing.assert_allclose(oven_rotation[:, 2], [0, 0, 1], atol=1e-12)  # oven z up
    # the oven stands in front of the robot's base, within the arm's reach
    base_position = scene.base.translation
    reach = 0.3105 + 0.4 + 0.39 + 0.078 + 0.33
    assert oven_position[0] > base_position[0] + 0.3
    assert np.linalg.norm(oven_position - base_position) < reach
    # the start configuration is a valid one of the bundled robot
    q = np.array(scene.q_start)
    assert q.shape == (robot.nq,)
    assert np.all(q >= robot.q_lower) and np.all(q <= robot.q_upper)
    assert scene.robot_frame("spatula.blade") == "spatula.blade"
    assert scene.contacts and scene.contacts[0].object == "oven"


def test_moving_the_oven_moves_what_is_on_it(scene):
    rotation = Pose.from_rpy([0, 0, 0], [0, 0, 0.7]).rotation
    moved = scene.with_object_pose("oven", (rotation, np.array([0.7, -0.1, 1.0])))
    _, pancake = moved.object_pose("pancake")
    world_rotation, world = moved.object_pose("world")
    np.testing.assert_allclose(pancake, [0.7, -0.1, 1.055], atol=1e-12)
    np.testing.assert_allclose(world, [0.7, -0.1, 1.05], atol=1e-12)
    np.testing.assert_allclose(world_rotation, np.eye(3), atol=1e-12)  # still gravity aligned
    pancake_rotation, _ = moved.object_pose("pancake")
    np.testing.assert_allclose(pancake_rotation, rotation, atol=1e-12)  # turns with the oven
    # the original scene is unchanged
    oven_height = scene.object_pose("oven").translation[2]
    assert scene.object_pose("pancake").translation[2] == pytest.approx(oven_height + 0.055)


def test_moving_a_child_keeps_its_parent(scene):
    target = np.array([0.62, -0.18, 0.96])
    moved = scene.with_object_pose("pancake", (np.eye(3), target))
    np.testing.assert_allclose(moved.object_pose("pancake").translation, target, atol=1e-12)
    assert moved.objects["pancake"].parent == "oven"
    np.testing.assert_allclose(
        moved.object_pose("oven").translation, scene.object_pose("oven").translation
    )


def test_non_normalised_quaternion_is_an_error_naming_the_object():
    data = _minimal(oven={"position": [1, 0, 0], "quaternion": [0, 0, 0.5, 0.5]})
    with pytest.raises(SceneError) as info:
        scene_from_dict(data)
    message = str(info.value)
    assert "'oven'" in message and "not normalised" in message and "0.707107" in message


def test_quaternion_and_rpy_agree():
    angle = 0.83
    by_quaternion = Pose.from_quaternion(
        [0, 0, 0], [0, 0, math.sin(angle / 2), math.cos(angle / 2)]
    )
    by_rpy = Pose.from_rpy([0, 0, 0], [0, 0, angle])
    expected = np.array(
        [[math.cos(angle), -math.sin(angle), 0], [math.sin(angle), math.cos(angle), 0], [0, 0, 1]]
    )
    np.testing.assert_allclose(by_quaternion.rotation, expected, atol=1e-12)
    np.testing.assert_allclose(by_rpy.rotation, expected, atol=1e-12)
    # x then y then z: rpy (roll, pitch, yaw) = Rz(yaw) Ry(pitch) Rx(roll)
    pose = Pose.from_rpy([0, 0, 0], [math.pi / 2, 0, 0])
    np.testing.assert_allclose(pose.rotation @ [0, 0, 1], [0, -1, 0], atol=1e-12)


def test_quaternion_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        pose = Pose.from_quaternion([0, 0, 0], q)
        back = Pose.from_quaternion([0, 0, 0], pose.quaternion())
        np.testing.assert_allclose(back.rotation, pose.rotation, atol=1e-12)
        assert pose.quaternion()[3] >= 0


def test_pose_compose_and_inverse():
    a = Pose.from_rpy([0.1, 0.2, 0.3], [0.3, -0.4, 1.1])
    identity = a.compose(a.inverse())
    np.testing.assert_allclose(identity.rotation, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(identity.translation, np.zeros(3), atol=1e-12)
    with pytest.raises(SceneError, match="not a rotation"):
        Pose.of(np.diag([1.0, 1.0, -1.0]), np.zeros(3))


def test_unknown_object_lists_known_ones(scene):
    with pytest.raises(SceneError) as info:
        scene.object_pose("ovne")
    assert "did you mean 'oven'" in str(info.value)
    assert "'pancake'" in str(info.value)


def test_unknown_tool_frame_lists_known_ones(scene):
    with pytest.raises(SceneError) as info:
        scene.robot_frame("spoon")
    assert "'spatula.blade'" in str(info.value) and "spoon" in str(info.value)


def test_world_defaults_to_the_scene_origin():
    scene = scene_from_dict(_minimal(oven={"position": [1, 0, 0]}))
    rotation, position = scene.object_pose("world")
    np.testing.assert_allclose(rotation, np.eye(3))
    np.testing.assert_allclose(position, np.zeros(3))


@pytest.mark.parametrize(
    ("objects", "match"),
    [
        ({"pancake": {"position": [0, 0, 0], "on": "ovn"}}, "not in the scene"),
        (
            {"a": {"position": [0, 0, 0], "on": "b"}, "b": {"position": [0, 0, 0], "on": "a"}},
            "cycle",
        ),
        ({"a": {"position": [0, 0, 0], "rpy": [0, 0, 0], "quaternion": [0, 0, 0, 1]}}, "not both"),
        ({"a": {"position": [0, 0]}}, "objects.a.position"),
        ({"a": {"position": [0, 0, 0], "colour": "red"}}, "colour"),
        ({"a": {"position": [0, 0, 0], "shape": {"kind": "cylinder", "radius": 0.1}}}, "height"),
    ],
)
def test_invalid_objects(objects, match):
    with pytest.raises(SceneError, match=match):
        scene_from_dict(_minimal(**objects))


def test_contact_on_an_unknown_object_is_an_error():
    data = _minimal(oven={"position": [0, 0, 0]})
    data["contacts"] = [{"name": "top", "object": "stove", "point": [0, 0, 0], "normal": [0, 0, 1]}]
    with pytest.raises(SceneError, match=r"contact surface .top.*stove"):
        scene_from_dict(data)
    data["contacts"] = [{"name": "top", "object": "oven", "point": [0, 0, 0], "normal": [0, 0, 0]}]
    with pytest.raises(SceneError, match="normal"):
        scene_from_dict(data)


def test_contact_normal_is_normalised():
    data = _minimal(oven={"position": [0, 0, 0]})
    data["contacts"] = [{"name": "top", "object": "oven", "point": [0, 0, 0], "normal": [0, 0, 2]}]
    np.testing.assert_allclose(scene_from_dict(data).contacts[0].normal, [0, 0, 1])


def test_file_errors(tmp_path):
    with pytest.raises(SceneError, match="cannot read"):
        load_scene(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x",\n  "robot": ')
    with pytest.raises(SceneError, match=r"not JSON.*line 2"):
        load_scene(bad)


def test_scene_file_round_trip(tmp_path, scene):
    data = json.loads(bundled_scene_path().read_text())
    data["objects"]["oven"]["position"] = [0.5, 0.0, 0.8]
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    loaded = load_scene(path)
    np.testing.assert_allclose(loaded.object_pose("pancake").translation, [0.5, 0.0, 0.855])
    assert loaded.objects["pancake"].parent == "oven"


def test_with_robot_replaces_the_mount(scene):
    other = scene.with_robot(
        base=Pose.identity(), q_start=[0.0] * 7, tool_frames={"spatula.blade": "panda_hand_tcp"}
    )
    assert other.robot_frame("spatula.blade") == "panda_hand_tcp"
    assert other.q_start == (0.0,) * 7
    np.testing.assert_allclose(other.base.translation, np.zeros(3))
    assert scene.robot_frame("spatula.blade") == "spatula.blade"


def _stack(depth):
    objects = {"o0": {"position": [0, 0, 0]}}
    for i in range(1, depth + 1):
        objects[f"o{i}"] = {"on": f"o{i - 1}", "position": [0, 0, 0.001]}
    return _minimal(**objects)


def test_a_deep_support_chain_resolves_without_recursion():
    scene = scene_from_dict(_stack(900))
    _, position = scene.object_pose("o900")  # the top first: nothing resolved below it yet
    assert position[2] == pytest.approx(0.9)
    assert scene.object_pose("o450").translation[2] == pytest.approx(0.45)


def test_a_chain_deeper_than_the_limit_is_a_clear_error():
    with pytest.raises(SceneError, match="rests on a chain of 1001 objects"):
        scene_from_dict(_stack(3200))


def test_a_long_cycle_is_named():
    objects = {f"o{i}": {"on": f"o{(i + 1) % 500}", "position": [0, 0, 0]} for i in range(500)}
    with pytest.raises(SceneError, match=r"cycle: o0 -> o1 -> .* -> o499 -> o0"):
        scene_from_dict(_minimal(**objects))


@pytest.mark.parametrize(
    "pose, match",
    [
        ({"position": [0, 0, 0], "quaternion": [1e308, 1e308, 0, 0]}, "magnitude at most 1"),
        ({"position": [1e308, 0, 0]}, "within"),
        ({"position": [0, 0, 1e5]}, "within"),
    ],
)
def test_huge_numbers_in_poses_are_scene_errors(pose, match):
    with pytest.raises(SceneError, match=match):
        scene_from_dict(_minimal(box=pose))
