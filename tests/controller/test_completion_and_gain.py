"""A constraint's per-axis completion precisions and control gains (from the ontology's rules):
the completion test and Eq. 2a use them instead of the options' defaults, joint velocity
limits still bound the motion."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from symbolink.controller import ExecutionOptions, execute
from symbolink.controller.task import ChainTask
from symbolink.core import ConstraintError, ConstraintSet, Linkage

CART = Linkage.CARTESIAN
BOX = {"x": (-0.25, -0.2), "y": (-0.05, 0.05), "z": (0.15, 0.2)}


def _outside(robot, scene, q, box) -> float:
    """How far [m] the blade's origin is outside ``box`` (in the oven's frame), by kinematics."""
    rotation, position = robot.frame_pose(q, "spatula.blade")
    _, world = scene.base.compose((rotation, position))
    oven_rotation, oven = scene.object_pose("oven")
    local = oven_rotation.T @ (world - oven)
    return max(max(lo - v, v - hi, 0.0) for v, (lo, hi) in zip(local, box.values(), strict=True))


def _step(make_chain, precision=None, gain=None):
    box = make_chain(CART, "oven", BOX)
    if precision is not None or gain is not None:
        stated = [v if i < 3 else None for i, v in enumerate([precision] * 6)]
        gains = [v if i < 3 else None for i, v in enumerate([gain] * 6)]
        box = dataclasses.replace(box, completion_precisions=stated, control_gains=gains)
    return ConstraintSet.build("box", [box])


def _run(step, robot, scene, mode="dls"):
    options = ExecutionOptions(step_timeout=10.0, record_every=0.0, mode=mode)
    report = execute([step], robot, scene, options)
    return report, report.steps[0]


@pytest.mark.parametrize("mode", ["dls", "qp"])
def test_a_tighter_completion_precision_ends_closer(make_chain, robot, scene, mode):
    report, default = _run(_step(make_chain), robot, scene, mode)
    tight_report, tight = _run(_step(make_chain, precision=0.001), robot, scene, mode)
    assert default.reached and tight.reached
    loose_gap = _outside(robot, scene, report.q_final, BOX)
    tight_gap = _outside(robot, scene, tight_report.q_final, BOX)
    # the default stops near its 0.015 m completion tolerance, the stated precision within 1 mm
    assert 0.005 < loose_gap <= 0.015 + 1e-9
    assert tight_gap <= 0.001 + 1e-9
    assert tight.time > default.time


def test_a_faster_gain_arrives_sooner_within_the_joint_velocity_limits(make_chain, robot, scene):
    _, default = _run(_step(make_chain), robot, scene)
    _, fast = _run(_step(make_chain, gain=12.0), robot, scene)
    _, fastest = _run(_step(make_chain, gain=60.0), robot, scene)
    assert default.reached and fast.reached and fastest.reached
    assert fast.time < 0.6 * default.time
    for report in (fast, fastest):
        trajectory = report.trajectory
        speeds = np.abs(np.diff(trajectory.q, axis=0)) / np.diff(trajectory.times)[:, None]
        assert (speeds <= robot.velocity_limit * (1 + 1e-9)).all()
    # at 60 /s some joint runs at its limit: the limits, not the gain, set the pace there
    speeds = (
        np.abs(np.diff(fastest.trajectory.q, axis=0)) / np.diff(fastest.trajectory.times)[:, None]
    )
    assert (speeds / robot.velocity_limit).max() == pytest.approx(1.0, abs=1e-6)


def test_chain_task_uses_the_stated_values_axis_by_axis(make_chain):
    box = make_chain(CART, "oven", BOX)
    box = dataclasses.replace(
        box,
        completion_precisions=[0.002, None, None, None, None, None],
        control_gains=[None, 9.0, None, None, None, None],
    )
    task = ChainTask.from_constraint(box, gain=4.0, linear_tolerance=0.015)
    assert task.completion_tolerance.tolist()[:3] == [0.002, 0.015, 0.015]
    assert task.gain.tolist()[:3] == [4.0, 9.0, 4.0]


@pytest.mark.parametrize(
    ("field", "values"),
    [
        ("completion_precisions", [-0.001, None, None, None, None, None]),
        ("control_gains", [0.0, None, None, None, None, None]),
        ("control_gains", [float("inf"), None, None, None, None, None]),
        ("completion_precisions", [0.001, None]),
    ],
)
def test_bad_values_are_refused(make_chain, field, values):
    box = make_chain(CART, "oven", BOX)
    with pytest.raises(ConstraintError, match=field):
        dataclasses.replace(box, **{field: values})
