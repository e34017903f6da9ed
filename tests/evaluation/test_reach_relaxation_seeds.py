"""The look-ahead's seeds from the joint-limit relaxation (evaluation/reach_relaxation.py,
docs/evaluation.md "Proven caps"): how the evaluation attaches them, when they are empty, and
that a witness's configurations are within the joint limits and near the step's ranges."""

from __future__ import annotations

import numpy as np
import pytest
from symbolink.controller import ExecutionOptions, StepController
from symbolink.controller.errors import ControllerError
from symbolink.controller.reach_lookahead import Lookahead, goal_residual
from symbolink.evaluation.protocol import PAPER_BOX
from symbolink.evaluation.reach_relaxation import relaxation_seeds, with_relaxation
from symbolink.evaluation.runner import _moved
from symbolink.evaluation.scenes import choose_scene, load_choice


def _trial(robot, index: int):
    mounted, scene = load_choice(choose_scene("paper"), robot)
    return mounted, _moved(scene, "oven", PAPER_BOX.sample(10, 0)[index])


def test_the_evaluation_attaches_the_relaxation_and_bad_seeds_are_refused():
    assert with_relaxation(None) is None
    assert with_relaxation(Lookahead()).seeds is relaxation_seeds
    own = Lookahead(seeds=with_relaxation)
    assert with_relaxation(own) is own
    with pytest.raises(ControllerError, match="seeds must be callable"):
        Lookahead(seeds=3)  # type: ignore[arg-type]
    with pytest.raises(ControllerError, match="seed_inside"):
        Lookahead(seed_inside=0.0)


def test_no_seeds_where_the_relaxation_proves_the_step_out_of_reach(pancake_translation, robot):
    mounted, scene = _trial(robot, 3)  # the oven 0.199 m below nominal: under proven unreachable
    under = pancake_translation.steps[1]
    assert relaxation_seeds(under, mounted, scene, mounted.neutral) == []
    lift = pancake_translation.steps[2]
    assert relaxation_seeds(lift, mounted, scene, mounted.neutral) == []  # not a relaxed step


def test_a_witness_seeds_configurations_near_the_under_steps_ranges(pancake_translation, robot):
    mounted, scene = _trial(robot, 6)  # under failed in both modes; the relaxation allows it
    under = pancake_translation.steps[1]
    seeds = relaxation_seeds(under, mounted, scene, mounted.neutral)
    assert len(seeds) == 4
    controller = StepController(under, mounted, scene, ExecutionOptions(rank_samples=0))
    residual = goal_residual(controller, mounted, (0.015, 0.05))
    best = min(float(np.abs(residual(q)).max()) for q in seeds)
    assert best < 0.01  # within 1 cm of the completion test before any search
    for q in seeds:
        assert np.all(q >= mounted.q_lower) and np.all(q <= mounted.q_upper)
