"""scripts/physics_rake_lever.py: a slow flip that lands upside down on the oven in the physics
check's model (docs/evaluation.md, "Physics")."""

from __future__ import annotations

import numpy as np
import pytest
from symbolink.evaluation.scenes import choose_scene, load_choice


@pytest.fixture(scope="module")
def rake(physics_script):
    return physics_script("physics_rake_lever")


@pytest.fixture(scope="module")
def paper(robot):
    return load_choice(choose_scene("paper"), robot)[1]


def test_raking_moves_the_pancake_back_and_the_lever_turns_it_over_onto_the_oven(rake, paper):
    normal_z, on_oven, flipped, off_axis, seen = rake.outcome(paper, rake.RakeLever())
    axis_x = paper.object_pose("oven").translation[0]
    moved = axis_x - seen["raked"][0]
    assert moved == pytest.approx(0.065 - rake.RAKE_SHORTFALL, abs=0.005)  # back, not pushed
    assert normal_z < -0.99 and on_oven and flipped
    assert off_axis < 0.13  # inside the oven's 0.15 m radius, not on its edge


def test_without_the_rake_the_same_lever_drops_it_off_the_oven(rake, paper):
    # no rake (drawn back 0 m): the far rim, the pivot, stays 0.07 m from the oven's axis
    unraked = rake.RakeLever(back=0.0, rim=-0.07, pivot=0.07)
    _, on_oven, flipped, off_axis, _ = rake.outcome(paper, unraked)
    assert not flipped and not on_oven and off_axis > 0.15


def test_a_lever_below_90_degrees_and_a_push_flips_it_too(rake, paper):
    short = rake.RakeLever(angle=np.radians(80), push=0.04)  # roll stays below pi / 2
    assert rake.outcome(paper, short)[2]
    assert not rake.outcome(paper, rake.RakeLever(angle=np.radians(80)))[2]  # falls back


def test_the_lever_as_controller_steps_needs_more_than_one_chord(rake, paper):
    assert not rake.outcome(paper, rake.RakeLever(waypoints=1))[2]  # thrown off
    assert rake.outcome(paper, rake.RakeLever(waypoints=3))[2]
