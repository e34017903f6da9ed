"""The posture task (controller/posture.py): its rows, its checks, what it does in both modes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from symbolink.controller import ControllerError, ExecutionOptions, StepController
from symbolink.controller.posture import Posture, PostureRows, posture_rows
from symbolink.controller.solver import TaskLevel
from symbolink.core import ConstraintSet, Linkage

CART = Linkage.CARTESIAN
#: the elbow bent 90°, the wrist bent 60°: away from the bundled arm's start posture
POSTURE = (None, None, None, -math.pi / 2, 0.0, math.pi / 3, None)


def test_rows_hold_the_chosen_joints_with_weight_and_gain():
    rows = PostureRows(Posture((0.5, None, -1.0), gain=2.0, weight=0.1), 3)
    q = np.array([0.3, 7.0, -0.5])
    matrix, target = rows.append(np.ones((1, 3)), np.array([4.0]), q)
    np.testing.assert_allclose(matrix, [[1, 1, 1], [0.1, 0, 0], [0, 0, 0.1]])
    # μ K (q_p − q): 0.1 · 2 · (0.5 − 0.3), 0.1 · 2 · (−1 − (−0.5))
    np.testing.assert_allclose(target, [4.0, 0.04, -0.1])
    level = rows.level(TaskLevel(np.ones((1, 3)), np.array([4.0]), np.array([1.0])), q)
    np.testing.assert_allclose(level.weights[:, None] * level.jacobian, matrix)
    np.testing.assert_allclose(level.weights * level.velocity, target)


def test_no_rows_without_a_posture_or_with_weight_zero():
    assert posture_rows(None, 7) is None
    assert posture_rows(Posture((None,) * 7), 7) is None
    assert posture_rows(Posture((0.0,) * 7, weight=0.0), 7) is None


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"target": ()}, "non-empty tuple"),
        ({"target": [0.0]}, "non-empty tuple"),
        ({"target": (0.0, math.nan)}, r"target\[1\] must be a finite angle"),
        ({"target": (0.0,), "gain": -1.0}, "gain must be a finite number >= 0"),
        ({"target": (0.0,), "weight": math.inf}, "weight must be a finite number >= 0"),
    ],
)
def test_bad_parameters_are_refused_with_what_would_be_valid(kwargs, message):
    with pytest.raises(ControllerError, match=message):
        Posture(**kwargs)


def test_a_posture_for_another_robot_and_a_non_posture_option_are_refused(robot):
    with pytest.raises(ControllerError, match="3 values, the robot has 7 joints"):
        PostureRows(Posture((0.0, 0.0, 0.0)), robot.nq)
    with pytest.raises(ControllerError, match="option posture must be a Posture"):
        ExecutionOptions(posture=(0.0,) * 7)  # type: ignore[arg-type]


def _run(step, robot, scene, mode, posture, cycles=600):
    options = ExecutionOptions(mode=mode, posture=None if posture is None else Posture(posture))
    controller = StepController(step, robot, scene, options)
    q = np.array(scene.q_start if scene.q_start is not None else robot.neutral, dtype=float)
    for _ in range(cycles):
        q = np.clip(q + controller.command(q) * options.dt, robot.q_lower, robot.q_upper)
    controller.evaluate(q)
    return q, controller


@pytest.mark.parametrize("mode", ["dls", "qp"])
def test_posture_pulls_its_joints_while_the_task_still_completes(mode, make_chain, robot, scene):
    """A point in front of the oven (three rows, four joints to spare): with the posture the
    held joints end far nearer it, and the blade is where the task asks within its tolerance."""
    box = make_chain(CART, "oven", {"x": (-0.22, -0.2), "y": (-0.01, 0.01), "z": (0.15, 0.17)})
    step = ConstraintSet.build("point", [box])
    held = [i for i, v in enumerate(POSTURE) if v is not None]
    wanted = np.array([POSTURE[i] for i in held])
    q_free, free = _run(step, robot, scene, mode, None)
    q_held, holding = _run(step, robot, scene, mode, POSTURE)
    assert free.complete and holding.complete
    off_free = np.linalg.norm(q_free[held] - wanted)
    off_held = np.linalg.norm(q_held[held] - wanted)
    assert off_held < 0.25 * off_free, (off_held, off_free)
    # the task's values: inside the range plus the completion tolerance in both runs
    for controller in (free, holding):
        x, y, z = controller.chain_values(0)[:3]
        assert -0.22 - 0.015 <= x <= -0.2 + 0.015
        assert -0.01 - 0.015 <= y <= 0.01 + 0.015
        assert 0.15 - 0.015 <= z <= 0.17 + 0.015
