"""The reach look-ahead (controller/reach_lookahead.py) on a failed approach of the paper's scene
(docs/evaluation.md): from the singular start the law alone ends with the wrist at its limit;
with the look-ahead the controller finds a configuration the step accepts and reaches it."""

from __future__ import annotations

import numpy as np
from symbolink.controller import ExecutionOptions
from symbolink.controller.executor import execute_step
from symbolink.controller.reach_lookahead import Lookahead


def test_the_lookahead_reaches_an_approach_the_law_alone_ends_at_a_wrist_limit(low_oven_approach):
    # seed 0, trial 6: the oven 0.19 m below nominal
    mounted, scene, approach, q0 = low_oven_approach(6)
    ends = [
        execute_step(
            approach,
            mounted,
            scene,
            q0,
            ExecutionOptions(mode="qp", step_timeout=5.0, rank_samples=0, lookahead=lookahead),
        )
        for lookahead in (None, Lookahead())
    ]
    without, with_lookahead = ends
    assert not without.reached
    assert without.q_end[5] == np.float64(mounted.q_lower[5])  # A6 at its limit
    assert with_lookahead.reached
    assert not with_lookahead.penetrations
