"""The reach look-ahead (controller/reach_lookahead.py): its parameters and the goal search (the
approach it reaches on the paper's scene: tests/evaluation/test_lookahead_reach.py)."""

from __future__ import annotations

import numpy as np
import pytest
from symbolink.controller import ControllerError, ExecutionOptions
from symbolink.controller.reach_lookahead import Lookahead, search_goal


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"horizon": 0.0}, "lookahead horizon must be in (0, inf]"),
        ({"inside": 1.5}, "lookahead inside must be in (0, 1]"),
        ({"speed": float("nan")}, "lookahead speed must be in (0, 1]"),
        ({"starts": -1}, "lookahead starts must be a positive integer"),
        ({"evaluations": 0}, "lookahead evaluations must be a positive integer"),
    ],
)
def test_bad_parameters_are_clear_errors(fields, message):
    with pytest.raises(ControllerError, match=message.replace("(", r"\(").replace("]", r"\]")):
        Lookahead(**fields)


def test_options_refuse_a_lookahead_of_another_type():
    with pytest.raises(ControllerError, match="option lookahead must be a Lookahead or None"):
        ExecutionOptions(lookahead={"horizon": 1.0})  # type: ignore[arg-type]


def test_the_search_finds_a_goal_inside_the_bounds_and_none_outside(robot):
    inside = (robot.q_lower + robot.q_upper) / 2 + 0.3
    starts = [np.zeros(robot.nq), robot.q_lower + 0.1]
    goal, best = search_goal(lambda q: q - inside, robot, starts, 200)
    assert goal is not None and best < 1e-3
    assert np.allclose(goal, inside, atol=1e-3)
    outside = robot.q_upper + 0.2  # every joint beyond its upper limit
    goal, best = search_goal(lambda q: q - outside, robot, starts, 200)
    assert goal is None
    assert best == pytest.approx(0.2, abs=1e-6)  # the closest: every joint at its limit
