"""The reach look-ahead (controller/reach_lookahead.py) on a failed approach of the paper's scene
(docs/evaluation.md): from the singular start the law alone ends with the wrist at its limit;
with the look-ahead the controller finds a configuration the step accepts and reaches it."""

from __future__ import annotations

import numpy as np
from symbolink.controller import ExecutionOptions, start_configuration
from symbolink.controller.executor import execute_step
from symbolink.controller.reach_lookahead import Lookahead
from symbolink.evaluation.protocol import PAPER_BOX
from symbolink.evaluation.runner import _moved
from symbolink.evaluation.scenes import choose_scene, load_choice


def test_the_lookahead_reaches_an_approach_the_law_alone_ends_at_a_wrist_limit(
    pancake_translation, robot
):
    mounted, scene = load_choice(choose_scene("paper"), robot)
    offset = PAPER_BOX.sample(10, 0)[6]  # seed 0, trial 6: the oven 0.19 m below nominal
    assert offset[2] < -0.15
    scene = _moved(scene, "oven", offset)
    approach = pancake_translation.steps[0]
    q0 = start_configuration(mounted, scene)
    assert q0[5] == 0.0  # the start's wrist is singular
    ends = {}
    for lookahead in (None, Lookahead()):
        options = ExecutionOptions(mode="qp", step_timeout=5.0, rank_samples=0, lookahead=lookahead)
        ends[lookahead is None] = execute_step(approach, mounted, scene, q0, options)
    without, with_lookahead = ends[True], ends[False]
    assert not without.reached
    assert without.q_end[5] == np.float64(mounted.q_lower[5])  # A6 at its limit
    assert with_lookahead.reached
    assert not with_lookahead.penetrations
