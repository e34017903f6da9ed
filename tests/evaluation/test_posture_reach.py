"""The diagnosis of the failed approaches on the paper's scene (docs/evaluation.md): from the
start configuration's singular wrist (A6 = 0) the controller bends the wrist negatively, and
with the oven low that branch ends with A6 at its limit; the posture task bends it the other
way, where the same step is reached."""

from __future__ import annotations

import numpy as np
from symbolink.controller import ExecutionOptions
from symbolink.controller.executor import execute_step
from symbolink.evaluation.scenes import ARM_POSTURE


def test_the_posture_reaches_an_approach_that_ends_at_a_wrist_limit_without_it(low_oven_approach):
    # seed 0, trial 0: the oven 0.18 m below nominal
    mounted, scene, approach, q0 = low_oven_approach(0)
    ends = {}
    for posture in (None, ARM_POSTURE):
        options = ExecutionOptions(step_timeout=10.0, rank_samples=0, posture=posture)
        ends[posture] = execute_step(approach, mounted, scene, q0, options)
    without, with_posture = ends[None], ends[ARM_POSTURE]
    assert not without.reached
    assert without.q_end[5] == np.float64(mounted.q_lower[5])  # A6 at its limit
    assert with_posture.reached
    assert with_posture.q_end[5] > 0.0  # the other bend of the wrist
    assert not with_posture.penetrations


def test_evaluate_posture_on_a_scene_file_is_a_clear_error(capsys):
    from symbolink.cli.main import main
    from symbolink.evaluation.scenes import _bundled

    code = main(
        ["evaluate", "--scene", str(_bundled("pancake.json")), "--posture", "--trials", "1"]
    )
    _, err = capsys.readouterr()
    assert code == 2
    assert "Traceback" not in err and err.startswith("symbolink: ")
    assert "--posture needs a named scene (paper, onaxis)" in err and "'pancake' is a file" in err
