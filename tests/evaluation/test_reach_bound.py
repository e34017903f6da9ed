"""The reach bound of scripts/reach_feasibility.py --bound (docs/evaluation.md, "The reach
look-ahead"): its premises hold on the mounted arm at random configurations, and it separates an
under step that was reached from one that is out of reach."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pinocchio as pin
from symbolink.evaluation.scenes import choose_scene, load_choice

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "reach_feasibility.py"


def _script():
    spec = importlib.util.spec_from_file_location("reach_feasibility", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_bounds_premises_hold_at_random_configurations(robot):
    mounted, scene = load_choice(choose_scene("paper"), robot)
    model, data = mounted.model, mounted.model.createData()
    blade = mounted.frame_id(scene.robot_frame("spatula"))
    arm = sum(float(np.linalg.norm(model.jointPlacements[j].translation)) for j in (3, 4, 5, 6))
    assert abs(arm - 0.79) < 1e-9  # 0.2 + 0.2 + 0.2 + 0.19 m
    rng = np.random.default_rng(3)
    shoulders, wrists = [], []
    for _ in range(50):
        q = rng.uniform(mounted.q_lower, mounted.q_upper)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        frame = data.oMf[blade]
        wrist, shoulder = data.oMi[6].translation, data.oMi[2].translation
        shoulders.append(shoulder.copy())
        wrists.append(frame.rotation.T @ (wrist - frame.translation))  # in the blade's frame
        assert np.linalg.norm(wrist - shoulder) <= arm + 1e-9
    assert np.ptp(shoulders, axis=0).max() < 1e-9  # A2's origin does not move
    assert np.ptp(wrists, axis=0).max() < 1e-9  # the wrist centre is fixed in the blade's frame


def test_the_bound_separates_a_reached_under_from_an_unreachable_one():
    module = _script()
    reached, arm = module.reach_bound(0, 1)  # reached by both modes in Table I
    assert reached < arm
    unreachable, arm = module.reach_bound(0, 3)  # the oven 0.199 m below nominal
    assert unreachable > arm + 0.05
