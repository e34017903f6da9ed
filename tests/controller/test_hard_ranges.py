"""A plan's hard axis ranges in QP mode: never left, where a soft range is given up."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from symbolink.controller import ExecutionOptions, StepController
from symbolink.core import ConstraintSet, Linkage

CYL = Linkage.CYLINDRICAL
CART = Linkage.CARTESIAN


def _run(step, robot, scene, mode, cycles=300):
    """Cycle by cycle from the scene's start; the oven chain's values at every cycle."""
    controller = StepController(step, robot, scene, ExecutionOptions(mode=mode))
    oven = next(i for i, c in enumerate(controller.chains) if c.constraint.object == "oven")
    q = np.array(scene.q_start)
    values = []
    for _ in range(cycles):
        qdot = controller.command(q)
        values.append(controller.chain_values(oven).copy())
        q = np.clip(q + qdot * controller.options.dt, robot.q_lower, robot.q_upper)
    return np.array(values), controller


def _steps(make_chain, robot, scene, hard):
    """Keep the blade's height over the oven within ±1 cm of where it starts (level 1),
    while level 0 pulls the blade 15 cm down in the world frame: the two contradict."""
    probe = ConstraintSet.build(
        "probe",
        [
            make_chain(CYL, "oven", {"height": (-1.0, 1.0)}),
            make_chain(CART, "world", {"z": (-5.0, 5.0)}),
        ],
    )
    controller = StepController(probe, robot, scene)
    controller.evaluate(np.array(scene.q_start))
    height = float(controller.chain_values(0)[CYL.axes.index("height")])
    z = float(controller.chain_values(1)[CART.axes.index("z")])
    keep = make_chain(CYL, "oven", {"height": (height - 0.01, height + 0.01)}, priority=1)
    if hard:
        keep = dataclasses.replace(keep, hard=keep.weights.copy())
    down = make_chain(CART, "world", {"z": (z - 0.2, z - 0.15)}, priority=0)
    return ConstraintSet.build("hard or soft", [keep, down]), (height - 0.01, height + 0.01)


@pytest.mark.parametrize("hard", [False, True], ids=["soft", "hard"])
def test_a_hard_range_is_never_left_in_qp_mode_while_a_soft_one_is(hard, make_chain, robot, scene):
    step, (lo, hi) = _steps(make_chain, robot, scene, hard)
    assert step.chains[-1].hard.any() == hard  # level 1 is the keep chain
    values, controller = _run(step, robot, scene, "qp")
    height = values[:, CYL.axes.index("height")]
    if hard:
        # the linearised rows hold the value inside to well under a millimetre
        assert height.min() >= lo - 1e-4 and height.max() <= hi + 1e-4
        assert not controller.safety.fallbacks
    else:
        assert height.min() < lo - 0.03  # level 0 wins: the soft range is given up


def test_the_dead_zone_mode_treats_a_hard_range_as_soft(make_chain, robot, scene):
    step, (lo, _) = _steps(make_chain, robot, scene, hard=True)
    values, _ = _run(step, robot, scene, "dls")
    assert values[:, CYL.axes.index("height")].min() < lo - 0.03


def test_contradicting_hard_rows_fall_back_to_zero_velocity_and_are_reported(
    make_chain, robot, scene
):
    step = ConstraintSet.build("one", [make_chain(CYL, "oven", {"height": (0.1, 0.5)})])
    controller = StepController(step, robot, scene, ExecutionOptions(mode="qp"))
    q = np.array(scene.q_start)
    controller.evaluate(q)
    row = np.zeros(robot.nq)
    row[0] = 1.0
    # q̇_0 <= -1 and -q̇_0 <= -1: no joint velocity satisfies both
    extra = (np.vstack((row, -row)), np.array([-1.0, -1.0]))
    qdot = controller.safety.solve(q, [], 1e-3, None, controller.data, extra)
    assert np.array_equal(qdot, np.zeros(robot.nq))
    assert controller.safety.fallbacks == [(0, 0)]


def test_hard_axes_must_be_weighted(make_chain):
    from symbolink.core import ConstraintError

    keep = make_chain(CYL, "oven", {"height": (0.1, 0.2)})
    with pytest.raises(ConstraintError, match="hard axes must be weighted"):
        dataclasses.replace(keep, hard=np.ones(6))
