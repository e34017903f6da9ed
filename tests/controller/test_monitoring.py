"""Move vs keep monitoring (SPEC §3): hints where a step does not run as its plan expects."""

from __future__ import annotations

import numpy as np
import pytest
from symbolink.controller import StepMonitor, execute
from symbolink.core import ConstraintSet, Linkage, Mode
from symbolink.service.report_answers import MonitorEventOut, StepReportOut

CART = Linkage.CARTESIAN
KEY = ("spatula.blade", "world", CART)


def _values(z: float) -> dict:
    return {KEY: np.array([0.0, 0.0, z, 0.0, 0.0, 0.0])}


@pytest.fixture
def constraints(make_chain):
    move = make_chain(CART, "world", {"z": (0.2, 0.3)}, action="lift", mode=Mode.MOVE)
    keep = make_chain(CART, "world", {"z": (0.0, 0.5)}, action="keep low", mode=Mode.KEEP)
    return move, keep


def test_a_move_that_goes_from_violated_to_held_gives_no_hint(constraints):
    monitor = StepMonitor(constraints)
    for t, z in [(0.0, 0.1), (0.1, 0.15), (0.2, 0.25)]:
        monitor.observe(t, _values(z))
    records, events = monitor.finish()
    move, keep = records
    assert (move.held_at_start, move.held_at_end, move.held_throughout) == (False, True, False)
    assert move.first_violation == 0.0
    assert keep.held_throughout and keep.first_violation is None
    assert events == ()


def test_a_move_that_already_held_at_the_start_is_a_hint(constraints):
    monitor = StepMonitor(constraints)
    monitor.observe(0.0, _values(0.25))
    monitor.observe(0.005, _values(0.26))
    records, events = monitor.finish()
    assert records[0].held_at_start and records[0].held_throughout
    assert len(events) == 1
    event = events[0]
    assert event.kind == "hint" and event.mode is Mode.MOVE and event.time == 0.0
    assert "'lift'" in event.constraint and "already held" in event.message


def test_a_violated_keep_is_a_hint_with_its_first_violation_time(constraints):
    monitor = StepMonitor(constraints)
    for t, z in [(0.0, 0.1), (0.1, 0.3), (0.2, 0.6), (0.3, 0.7), (0.4, 0.25)]:
        monitor.observe(t, _values(z))
    records, events = monitor.finish()
    keep = records[1]
    assert keep.held_at_start and keep.held_at_end and not keep.held_throughout
    assert keep.first_violation == pytest.approx(0.2)
    (event,) = events
    assert event.mode is Mode.KEEP and event.time == pytest.approx(0.2)
    assert "t = 0.200 s" in event.message
    assert MonitorEventOut.wire_of(event)["mode"] == "keep"


def test_tolerance_counts_as_held(constraints):
    monitor = StepMonitor(constraints, linear_tolerance=0.015)
    monitor.observe(0.0, _values(0.51))  # 1 cm above the keep's range: within tolerance
    monitor.observe(0.1, _values(0.52))  # 2 cm: violated
    records, _ = monitor.finish()
    assert records[1].held_at_start and records[1].first_violation == pytest.approx(0.1)


def test_angles_are_compared_the_short_way_round(make_chain):
    flip = make_chain(CART, "world", {"yaw": (3.0, 3.2)}, action="flip")
    monitor = StepMonitor([flip])
    # -3.1 rad is 3.183 rad the other way round: inside [3.0, 3.2]
    monitor.observe(0.0, {KEY: np.array([0, 0, 0, 0, 0, -3.1])})
    records, events = monitor.finish()
    assert records[0].held_at_start and len(events) == 1


def test_force_constraints_are_monitored_on_their_force(make_chain):
    press = make_chain(CART, "world", {"z": (-0.1, 0.1)}, forces={"z": (-12.0, -8.0)})
    monitor = StepMonitor([press])
    monitor.observe(0.0, _values(0.0))  # no force measured: not held
    monitor.observe(0.1, _values(0.0), {KEY: np.array([0, 0, -10.0, 0, 0, 0])})
    records, events = monitor.finish()
    assert not records[0].held_at_start and records[0].held_at_end
    assert events == ()


def test_executor_reports_monitoring(make_chain, robot, scene):
    """From the scene's start, lifting is a real move; a 'keep' that starts violated hints."""
    lift = make_chain(Linkage.CYLINDRICAL, "world", {"height": (0.25, 0.35)}, action="lift")
    keep_far = make_chain(
        Linkage.CYLINDRICAL,
        "oven",
        {"distance": (0.0, 0.3)},
        action="keep over",
        mode=Mode.KEEP,
    )
    report = execute([ConstraintSet.build("lift", [lift, keep_far])], robot, scene)
    step = report.steps[0]
    assert step.reached
    lift_record, keep_record = step.monitors
    assert "'lift'" in lift_record.label and "'keep over'" in keep_record.label
    assert not lift_record.held_at_start and lift_record.held_at_end
    # the scene's start has the blade 0.74 m from the oven's axis: the keep is violated at once
    assert not keep_record.held_at_start
    assert any(e.mode is Mode.KEEP and e.time == 0.0 for e in step.events)
    assert not any(e.mode is Mode.MOVE for e in step.events)
    wire = StepReportOut.wire_of(step)
    assert wire["monitoring"][1]["first_violation"] == 0.0
    assert wire["events"][0]["kind"] == "hint"
