"""examples/pancake_lever.plan through the controller (dls, collision avoidance on) at the
paper scene's nominal oven pose: every step is reached, nothing penetrates, and the MuJoCo
replay's pancake ends upside down on the oven (docs/evaluation.md, "Physics")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from symbolink.controller import ExecutionOptions
from symbolink.evaluation.physics import replay
from symbolink.evaluation.runner import _run_steps
from symbolink.evaluation.scenes import choose_scene, load_choice
from symbolink.grammar import parse_file
from symbolink.kb import load_knowledge, translate_plan

PLAN = Path(__file__).resolve().parents[2] / "examples" / "pancake_lever.plan"


def test_the_rake_and_lever_plan_flips_the_pancake_onto_the_oven(robot):
    robot, scene = load_choice(choose_scene("paper"), robot)
    translation = translate_plan(parse_file(PLAN), load_knowledge())
    samples: list = []
    options = ExecutionOptions(mode="dls", collisions=True, record_every=0.01)
    reached, _, _, penetrated = _run_steps(translation.steps, robot, scene, options, samples)
    assert all(reached.values()), reached
    assert penetrated == ()
    times = np.concatenate([t for t, _ in samples])
    q = np.concatenate([q for _, q in samples])
    result = replay(robot, scene, times, q)
    assert result.flipped and result.normal_z < -0.99 and result.on_oven
    oven = scene.object_pose("oven").translation
    assert np.hypot(result.centre[0] - oven[0], result.centre[1] - oven[1]) < 0.14
