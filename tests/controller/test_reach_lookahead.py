"""The reach look-ahead (controller/reach_lookahead.py): its parameters and the goal search (the
approach it reaches on the paper's scene: tests/evaluation/test_lookahead_reach.py)."""

from __future__ import annotations

import numpy as np
import pytest
from symbolink.controller import ControllerError, ExecutionOptions
from symbolink.controller.reach_lookahead import Lookahead, search_goals


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"horizon": 0.0}, "lookahead horizon must be in (0, inf]"),
        ({"inside": 1.5}, "lookahead inside must be in (0, 1]"),
        ({"speed": float("nan")}, "lookahead speed must be in (0, 1]"),
        ({"starts": -1}, "lookahead starts must be an integer >= 0"),
        ({"evaluations": 0}, "lookahead evaluations must be an integer >= 1"),
        ({"leads": 0}, "lookahead leads must be an integer >= 1"),
    ],
)
def test_bad_parameters_are_clear_errors(fields, message):
    with pytest.raises(ControllerError, match=message.replace("(", r"\(").replace("]", r"\]")):
        Lookahead(**fields)


def test_options_refuse_a_lookahead_of_another_type():
    with pytest.raises(ControllerError, match="option lookahead must be a Lookahead or None"):
        ExecutionOptions(lookahead={"horizon": 1.0})  # type: ignore[arg-type]


def test_the_search_yields_goals_inside_the_bounds_and_none_outside(robot):
    inside = (robot.q_lower + robot.q_upper) / 2 + 0.3
    starts = [np.zeros(robot.nq), robot.q_lower + 0.1]
    goals = list(search_goals(lambda q: q - inside, robot, starts, 200))
    assert len(goals) == 2  # one per start, lazily
    assert all(np.allclose(goal, inside, atol=1e-3) for goal in goals)
    outside = robot.q_upper + 0.2  # every joint beyond its upper limit: the best is 0.2 away
    assert list(search_goals(lambda q: q - outside, robot, starts, 200)) == []
    assert len(list(search_goals(lambda q: q - outside, robot, starts, 200, found=0.21))) == 2
