"""scripts/physics_slow_flips.py: what a slower arm could do in the physics check's model
(docs/evaluation.md, "Physics")."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from symbolink.evaluation.scenes import choose_scene, load_choice


@pytest.fixture(scope="module")
def flips(physics_script):
    return physics_script("physics_slow_flips")


@pytest.fixture(scope="module")
def scene_top(robot):
    _, scene = load_choice(choose_scene("paper"), robot)
    return scene, scene.object_pose("oven").translation[2] + 0.05


def test_a_blade_tilted_tip_down_gets_under_at_half_the_speed(flips, scene_top):
    scene, top = scene_top
    _, _, flat = flips.wedge(scene, tilt=0.0, speed=0.5)
    _, _, tilted = flips.wedge(scene, tilt=np.radians(15), speed=0.5)
    assert flat["after lift"][2] < top + 0.02  # pushed, left on the oven
    assert tilted["after lift"][2] > top + 0.15  # on the blade, lifted with it


def test_tipping_it_off_the_blade_flips_it_only_at_a_toss_speed(flips, scene_top):
    scene, _ = scene_top
    slow = flips.tilt_off(scene, lift=0.2, axis="y", angle=1.2, turn=0.6)  # 2 rad/s
    fast = flips.tilt_off(scene, lift=0.2, axis="y", angle=1.2, turn=0.3)  # 4 rad/s
    assert slow[0] > 0.99 and slow[1]  # right side up on the oven
    assert fast[0] < -0.99 and fast[1]  # flipped


def test_a_lever_flip_stands_the_pancake_up_and_drops_it_off_the_oven(flips, scene_top):
    scene, top = scene_top
    normal_z, on_oven, seen = flips.lever(scene)
    assert seen["standing"][2] > top + 0.05  # on its rim, its centre 6 cm up
    assert normal_z < 0 and not on_oven  # over the far rim and past the oven's edge


def test_the_lever_figure_is_drawn(flips, tmp_path, monkeypatch):
    path = tmp_path / "lever.png"
    monkeypatch.setattr(sys, "argv", ["physics_slow_flips.py", "--figure", str(path)])
    flips.main()
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
