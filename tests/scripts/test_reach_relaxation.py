"""The joint-limit relaxation of scripts/reach_bound.py (docs/evaluation.md, "The reach
look-ahead"): its premises hold on the mounted arm at random configurations, it proves a
known-unreachable under step out of reach, and it does not claim a reached one unreachable."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from symbolink.controller import load_robot
from symbolink.evaluation.scenes import choose_scene, load_choice

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"


@pytest.fixture(scope="module")
def bound():
    spec = importlib.util.spec_from_file_location("reach_bound", SCRIPTS / "reach_bound.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["reach_bound"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    yield module
    del sys.modules["reach_bound"]


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    return float(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1)))


def test_the_relaxations_premises_hold_at_random_configurations(bound):
    mounted, scene = load_choice(choose_scene("paper"), load_robot(None))
    arm = bound.arm_of(mounted, scene)
    assert (arm.l1, arm.l2) == pytest.approx((0.4, 0.39))
    model, data = mounted.model, mounted.model.createData()
    blade = mounted.frame_id(scene.robot_frame("spatula"))
    rotation, offset = scene.base.rotation, scene.base.translation
    rng = np.random.default_rng(5)
    for _ in range(50):
        q = rng.uniform(mounted.q_lower, mounted.q_upper)
        pin.forwardKinematics(model, data, q)
        frame = pin.updateFramePlacement(model, data, blade)
        s, e, w = (rotation @ data.oMi[j].translation + offset for j in (2, 4, 6))
        turn = rotation @ frame.rotation
        assert np.allclose(s, arm.s)
        assert np.linalg.norm(e - s) == pytest.approx(arm.l1)
        assert np.linalg.norm(w - e) == pytest.approx(arm.l2)
        assert _angle(e - s, arm.z1) == pytest.approx(abs(q[1]), abs=1e-7)  # A2
        assert _angle(w - e, turn @ arm.f0) == pytest.approx(abs(q[5]), abs=1e-7)  # A6
        blade_position = rotation @ frame.translation + offset
        assert np.allclose(turn.T @ (w - blade_position), arm.t)  # the wrist, fixed in the blade


def test_it_proves_the_lowest_oven_under_unreachable_and_not_a_reached_one(bound):
    arm, centre = bound.pancake_centre(0, 3)  # the oven 0.199 m below nominal: no under
    verdict, _, witness = bound.decide(arm, centre, "under")
    assert (verdict, witness) == ("UNREACHABLE", None)
    arm, centre = bound.pancake_centre(0, 1)  # reached by both modes in Table I
    verdict, _, witness = bound.decide(arm, centre, "under")
    assert verdict == "POSSIBLE"
    position, _, elbow = witness
    assert np.linalg.norm(elbow - arm.s) == pytest.approx(arm.l1)
    assert np.linalg.norm(position - centre) < 0.03  # the under step's blade, at the pancake


def test_a_small_budget_is_undecided_not_a_proof(bound):
    arm, centre = bound.pancake_centre(0, 0)  # needs thousands of boxes
    assert bound.decide(arm, centre, "under", budget=5)[0] == "UNDECIDED"


def test_the_relaxations_step_ranges_are_the_translated_plans():
    """The proof restates the approach and under steps' accepted ranges (STEPS); they must be
    the ones the bundled ontology gives the bundled plan, or the proof is about another task."""
    import argparse

    from symbolink.cli.common import bundled_plan, translate_file
    from symbolink.evaluation.reach_relaxation import STEPS

    translation = translate_file(bundled_plan(), argparse.Namespace(ontology=None))
    where = {"distance": "pancake", "height": "pancake", "pitch": "oven"}
    where |= {"roll": "world", "yaw": "world"}
    for step in translation.steps[:2]:
        stated = dict(
            zip(("distance", "height", "pitch", "roll", "yaw"), STEPS[step.name], strict=True)
        )
        for axis, (lower, upper) in stated.items():
            (constraint,) = [c for c in step.constraints if c.object == where[axis]]
            assert constraint.is_weighted(axis), (step.name, axis)
            got = constraint.position_range(axis)
            assert (got.lo, got.hi) == pytest.approx((lower, upper)), (step.name, axis)
