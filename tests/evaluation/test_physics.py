"""The MuJoCo physics check (evaluation/physics.py): the pancake is a real free body."""

from __future__ import annotations

import json

import numpy as np
from symbolink.cli.main import main
from symbolink.evaluation.physics import PhysicsParameters, replay
from symbolink.evaluation.scenes import choose_scene, load_choice

SHORT = PhysicsParameters(settle=0.3)


def _paper(robot):
    return load_choice(choose_scene("paper"), robot)


def test_a_blade_that_stays_away_leaves_the_pancake_where_it_lies(robot):
    robot, scene = _paper(robot)
    q = np.asarray(scene.q_start, dtype=float)
    result = replay(robot, scene, np.array([0.0, 0.5]), np.array([q, q]), params=SHORT)
    assert not result.flipped and result.on_oven
    assert result.normal_z > 0.999
    top = scene.object_pose("oven").translation[2] + 0.05
    assert abs(result.centre[2] - (top + 0.005)) < 2e-3  # resting on the oven, not sinking


def test_the_blade_moved_under_the_pancake_pushes_it(robot, pancake_translation):
    """Contacts are live: the plan's approach and under steps drive the blade into the
    pancake's place, and the free pancake is pushed (it does not stay put or pass through)."""
    from symbolink.controller import ExecutionOptions
    from symbolink.evaluation.runner import _run_steps

    robot, scene = _paper(robot)
    samples = []
    options = ExecutionOptions(record_every=0.01, collisions=False)
    reached, _, _, _ = _run_steps(pancake_translation.steps[:2], robot, scene, options, samples)
    assert all(reached.values())
    times = np.concatenate([t for t, _ in samples])
    q = np.concatenate([q for _, q in samples])
    result = replay(robot, scene, times, q, params=SHORT)
    pancake = scene.object_pose("pancake").translation
    assert np.hypot(*(np.asarray(result.centre[:2]) - pancake[:2])) > 0.005


def test_cli_physics_adds_the_documented_keys(tmp_path, capsys):
    out = tmp_path / "physics.json"
    # a zero box: the nominal pose, which every step reaches quickly (a short test)
    argv = ["evaluate", "--trials", "1", "--box", "0,0,0", "--physics", "--no-progress"]
    argv += ["--json", str(out)]
    assert main(argv) == 0
    assert "physics (MuJoCo replay)" in capsys.readouterr().out
    data = json.loads(out.read_text())
    physics = data["physics"]
    assert set(physics) == {"controller", "trials_all_steps", "flipped", "parameters"}
    assert physics["parameters"]["pancake_mass"] == 0.08
    reached_all = all(data["per_trial"][0]["constraint"].values())
    assert physics["trials_all_steps"] == int(reached_all)
    assert (data["per_trial"][0]["physics"] is None) == (not reached_all)


def _motions():
    """scripts/physics_motions.py (scripted blade poses in the replay's model)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "scripts" / "physics_motions.py"
    spec = importlib.util.spec_from_file_location("physics_motions", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_model_can_flip_a_pancake_but_not_at_the_controllers_speed(robot):
    """docs/evaluation.md's diagnosis: a blade lying on the oven that slides under the pancake
    at ~1 m/s, lifts and turns by pi in 0.5 s flips it; the same path at Eq. 2a's K_p = 4 /s,
    or at the pancake's centre plane, pushes it across the oven instead."""
    motions = _motions()
    _, scene = _paper(robot)
    normal_z, on_oven, seen = motions.run(scene, height=0.0015, reach=0.05, slide=0.15)
    assert normal_z < 0 and on_oven
    assert seen["after lift"][2] > 0.9  # it was on the blade
    for motion in ({"slide": 1.5, "gain": 4.0}, {"height": 0.005}):
        normal_z, on_oven, seen = motions.run(scene, **motion)
        assert normal_z > 0.99 and on_oven
        assert seen["after lift"][2] < 0.8  # left on the oven, pushed
        assert seen["after lift"][0] > scene.object_pose("pancake").translation[0] + 0.05
