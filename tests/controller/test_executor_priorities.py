"""Executing steps with priorities: a lower level never degrades a higher one (both modes),
and the rank test that finds chains fighting over one direction.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from symbolink.controller import (
    ExecutionOptions,
    FailureReason,
    execute,
)
from symbolink.core import ConstraintSet, Linkage, Mode
from symbolink.service.report_answers import StepReportOut

CYL = Linkage.CYLINDRICAL
INF = math.inf


def test_higher_priority_is_unaffected_by_a_lower_one(make_chain, robot, scene):
    """Level 1 wants the blade high, level 0 low: level 0 wins and holds once reached."""
    low = make_chain(CYL, "world", {"height": (0.05, 0.08)}, priority=0, mode=Mode.KEEP)
    high = make_chain(CYL, "oven", {"height": (0.40, 0.45)}, priority=1)
    options = ExecutionOptions(step_timeout=4.0, record_every=0.0)
    step = ConstraintSet.build("conflict", [high, low])
    assert step.compatible  # different objects: Eq. 6 does not see the conflict
    result = execute([step], robot, scene, options).steps[0]
    assert not result.reached and result.reason is FailureReason.TIMEOUT
    level0 = next(c for c in result.chains if c.priority == 0)
    level1 = next(c for c in result.chains if c.priority == 1)
    assert level0.satisfied and not level1.satisfied
    # once level 0 held it holds for the rest of the step, although level 1 pulls upwards
    trajectory = result.trajectory
    index0 = next(i for i, c in enumerate(result.chains) if c.priority == 0)
    heights = trajectory.values[index0][:, 2]
    first = np.argmax((heights >= 0.05 - 0.015) & (heights <= 0.08 + 0.015))
    assert first < len(heights) // 2
    assert np.all((heights[first:] >= 0.05 - 0.015) & (heights[first:] <= 0.08 + 0.015))
    # with equal priority the two would compromise and neither would hold (checked by hand);
    # level 0 alone is of course reachable
    alone = execute([ConstraintSet.build("alone", [low])], robot, scene, options).steps[0]
    assert alone.reached


def test_lower_priority_is_used_where_it_does_not_conflict(make_chain, robot, scene):
    level0 = make_chain(CYL, "world", {"height": (0.15, 0.2)}, priority=0)
    level1 = make_chain(CYL, "oven", {"distance": (0.05, 0.1)}, priority=1)
    result = execute([ConstraintSet.build("both", [level0, level1])], robot, scene).steps[0]
    assert result.reached


def test_rank_test_finds_two_chains_on_the_same_direction(make_chain, robot, scene):
    lift = make_chain(CYL, "world", {"height": (0.2, INF)}, action="lift")
    over = make_chain(CYL, "oven", {"height": (0.15, INF), "distance": (0, 0.15)}, action="over")
    step = ConstraintSet.build("lift", [lift, over])
    result = execute([step], robot, scene).steps[0]
    (finding,) = result.rank_findings
    assert finding.conflict and finding.conflict_fraction == 1.0
    assert result.rank_conflicts == (finding,)
    assert "'lift'" in finding.first and "'over'" in finding.second
    assert StepReportOut.wire_of(result)["rank_test"][0]["conflict"] is True


def test_rank_test_passes_independent_chains(make_chain, robot, scene):
    point = make_chain(CYL, "oven", {"pitch": (-0.2, 0.2)})
    level = make_chain(CYL, "world", {"roll": (-0.05, 0.05), "yaw": (-0.05, 0.05)})
    near = make_chain(CYL, "pancake", {"height": (0.0, 0.01), "distance": (0.10, 0.12)})
    result = execute([ConstraintSet.build("approach", [point, level, near])], robot, scene)
    findings = result.steps[0].rank_findings
    assert len(findings) == 3
    assert not any(f.conflict for f in findings)
    # a single object: no rank test at all
    single = execute([ConstraintSet.build("one", [near])], robot, scene)
    assert single.steps[0].rank_findings == ()


def test_qp_mode_keeps_co_on_level_0_while_cf_on_level_1_flips(make_pancake_steps, robot, scene):
    """The pancake plan with the flip step's co (keep over the oven) on level 0 and cf (flip) on
    level 1, in QP mode: co holds throughout the flip and cf is still reached."""
    steps = make_pancake_steps()
    flip = steps[3]
    co, cf = (next(c for c in flip.constraints if c.object == name) for name in ("oven", "world"))
    prioritised = ConstraintSet.build(
        "flip", [dataclasses.replace(co, priority=0), dataclasses.replace(cf, priority=1)]
    )
    options = ExecutionOptions(mode="qp", step_timeout=4.0)
    report = execute([*steps[2:3], prioritised], robot, scene, options)
    step = report.step("flip")
    assert step.reached and step.penetrations == ()
    assert [(c.object, c.priority) for c in step.chains] == [("oven", 0), ("world", 1)]
    keep = next(m for m in step.monitors if m.object == "oven")
    assert keep.held_throughout


def test_qp_mode_a_lower_level_cannot_pull_a_higher_one_off(make_chain, robot, scene):
    high = make_chain(CYL, "world", {"height": (0.25, 0.27)}, priority=0)
    low = make_chain(CYL, "world", {"height": (0.5, INF)}, priority=1)
    options = ExecutionOptions(mode="qp", step_timeout=2.0)
    report = execute([ConstraintSet.build("both", [high, low])], robot, scene, options)
    step = report.steps[0]
    assert not step.reached  # level 1 cannot be met
    heights = {c.priority: c.axes[0] for c in step.chains}
    assert heights[0].satisfied and 0.25 - 0.015 <= heights[0].value <= 0.27 + 0.015
    assert not heights[1].satisfied
