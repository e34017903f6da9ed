"""The evaluation protocol end to end on a few trials (SPEC §9, issue: Table I)."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from symbolink.cli.main import main
from symbolink.controller import ExecutionOptions, Pose, start_configuration
from symbolink.controller.executor import execute_step
from symbolink.evaluation.baseline import relative_values
from symbolink.evaluation.protocol import (
    PAPER_BOX,
    PAPER_RESULTS,
    RELEASED_BOX,
    Box,
    EvaluationError,
    parse_box,
)
from symbolink.evaluation.runner import EvaluationConfig, run_evaluation


def test_nominal_pose_reaches_all_four_steps(pancake_translation, robot, scene):
    q = start_configuration(robot, scene)
    for index, step in enumerate(pancake_translation.steps):
        report = execute_step(step, robot, scene, q, ExecutionOptions(collisions=False), index)
        assert report.reached, f"{step.name} not reached at the nominal pose"
        q = report.q_end


@pytest.mark.parametrize("box", [PAPER_BOX, RELEASED_BOX], ids=["paper", "released"])
def test_every_corner_of_both_boxes_reaches_all_steps(box, pancake_translation, robot, scene):
    nominal = scene.object_pose("oven")
    half = np.asarray(box.size) / 2
    options = ExecutionOptions(rank_samples=0, collisions=False)
    for signs in itertools.product((-1, 1), repeat=3):
        offset = np.asarray(box.offset) + half * signs
        moved = scene.with_object_pose(
            "oven", Pose.of(nominal.rotation, nominal.translation + offset)
        )
        q = start_configuration(robot, moved)
        for index, step in enumerate(pancake_translation.steps):
            report = execute_step(step, robot, moved, q, options, index)
            assert report.reached, f"{step.name} not reached with the oven moved by {offset}"
            q = report.q_end


def test_small_evaluation_records_targets_and_is_deterministic(pancake_translation, robot, scene):
    config = EvaluationConfig(trials=3, seed=7, collisions=False)
    first = run_evaluation(pancake_translation, robot, scene, config)
    again = run_evaluation(pancake_translation, robot, scene, config)
    assert first.to_wire()["results"] == again.to_wire()["results"]
    assert [t.offset for t in first.trials] == [t.offset for t in again.trials]
    # The pose-based targets are what the constraint-based run reached at the nominal pose.
    q = start_configuration(robot, scene)
    for index, step in enumerate(pancake_translation.steps):
        q = execute_step(step, robot, scene, q, ExecutionOptions(collisions=False), index).q_end
        measured = relative_values(q, robot, scene, first.linkage, first.tool, "oven")
        np.testing.assert_allclose(first.pose_targets[7][step.name], measured, atol=1e-5)
    # Every trial's oven is inside the box.
    for trial in first.trials:
        assert np.all(np.abs(trial.offset) <= np.asarray(PAPER_BOX.size) / 2)


def test_parallel_jobs_give_the_same_table(pancake_translation, robot, scene):
    config = EvaluationConfig(trials=4, seed=3, collisions=False)
    serial = run_evaluation(pancake_translation, robot, scene, config)
    parallel = run_evaluation(
        pancake_translation,
        robot,
        scene,
        EvaluationConfig(trials=4, seed=3, jobs=2, collisions=False),
    )
    assert serial.to_wire()["per_trial"] == parallel.to_wire()["per_trial"]


def test_cli_writes_the_documented_json(tmp_path, capsys):
    out = tmp_path / "table.json"
    plot = tmp_path / "table.png"
    argv = ["evaluate", "--trials", "1", "--seeds", "2", "--seed", "5", "--no-progress"]
    argv += ["--box", "0.02,0.02,0.02"]  # near the nominal pose: a short test
    assert main([*argv, "--json", str(out), "--plot", str(plot)]) == 0
    text = capsys.readouterr().out
    assert "constraint-based (paper)" in text and "115" in text and "56" in text
    data = json.loads(out.read_text())
    assert data["trials"] == 1 and data["seed"] == 5 and data["seeds"] == [5, 6]
    assert data["box"] == [0.02, 0.02, 0.02]
    assert data["scene"] == "paper" and data["controller"] == "dls"
    assert data["tool_mount"]["name"] == "authors"
    np.testing.assert_allclose(data["tool_mount"]["position_m"], [0.124, -0.266, 0.126])
    keys = {"approach", "under", "lift", "flip", "total", "penetrations", "ci"}
    for controller in ("constraint", "dls", "pose"):
        assert set(data["results"][controller]) == keys
        ci = data["results"][controller]["ci"]
        assert set(ci) == keys - {"penetrations", "ci"}
        for cell, (lo, hi) in ci.items():
            rate = data["results"][controller][cell] / (2 * (4 if cell == "total" else 1))
            assert 0 <= lo <= rate <= hi <= 1
    assert [(t["seed"], t["index"]) for t in data["per_trial"]] == [(5, 0), (6, 0)]
    assert data["paper"] == PAPER_RESULTS
    c = data["results"]["constraint"]
    assert c["total"] == sum(c[k] for k in ("approach", "under", "lift", "flip"))
    assert plot.stat().st_size > 10_000


def test_boxes_parse_and_bad_boxes_are_refused():
    assert parse_box("paper") == PAPER_BOX
    assert parse_box("released") == RELEASED_BOX
    assert parse_box("0.4,0.4,0.3@0.1,0,0.15") == RELEASED_BOX
    assert parse_box("1,2,3") == Box((1.0, 2.0, 3.0))
    with pytest.raises(EvaluationError, match="expected 'paper'"):
        parse_box("0.3x0.3")
    with pytest.raises(EvaluationError, match=">= 0"):
        parse_box("-1,1,1")


def test_bad_box_on_the_command_line_exits_2(capsys):
    assert main(["evaluate", "--box", "big", "--no-progress"]) == 2
    assert "expected 'paper'" in capsys.readouterr().err


def test_samples_are_uniform_in_the_released_box():
    offsets = RELEASED_BOX.sample(2000, seed=1)
    low = np.asarray(RELEASED_BOX.offset) - np.asarray(RELEASED_BOX.size) / 2
    high = np.asarray(RELEASED_BOX.offset) + np.asarray(RELEASED_BOX.size) / 2
    assert np.all(offsets >= low) and np.all(offsets <= high)
    np.testing.assert_allclose(offsets.mean(axis=0), RELEASED_BOX.offset, atol=0.02)


def test_a_penetration_deeper_than_the_limit_fails_the_step(
    monkeypatch, pancake_translation, robot, scene
):
    """Reached ranges do not count when a shape was inside another by more than 1 mm."""
    import dataclasses

    from symbolink.controller.report import PenetrationReport
    from symbolink.evaluation import runner

    real = runner.execute_step

    def with_penetration(step, *args, **kwargs):
        report = real(step, *args, **kwargs)
        depth = 0.002 if step.name == "under" else 0.0005
        return dataclasses.replace(
            report, penetrations=(PenetrationReport("spatula.blade_0", "oven", depth, 0.1),)
        )

    monkeypatch.setattr(runner, "execute_step", with_penetration)
    options = ExecutionOptions(collisions=False, rank_samples=0)
    reached, _, _, penetrated = runner._run_steps(
        pancake_translation.steps, robot, scene, options, None, 0.001
    )
    assert penetrated == ("under",)
    assert reached["under"] is False
    assert reached["approach"] and reached["lift"] and reached["flip"]  # 0.5 mm is tolerated


def test_both_controllers_run_side_by_side_with_collisions_counted(pancake_translation, robot):
    from symbolink.evaluation.scenes import choose_scene, load_choice

    mounted, paper = load_choice(choose_scene("paper"), robot)
    config = EvaluationConfig(
        trials=1, controllers=("dls", "qp"), constraint_timeout=6, pose_timeout=3
    )
    evaluation = run_evaluation(pancake_translation, mounted, paper, config)
    data = evaluation.to_wire()
    assert data["controller"] == "both" and data["best_controller"] in ("dls", "qp")
    for run in ("dls", "qp", "pose", "constraint"):
        assert isinstance(data["results"][run]["penetrations"], int)
    assert set(data["per_trial"][0]["runs"]) == {"dls", "qp", "pose"}
    best = data["best_controller"]
    assert data["results"]["constraint"]["total"] == data["results"][best]["total"]
    assert data["results"]["constraint"]["total"] >= max(
        data["results"][m]["total"] for m in ("dls", "qp")
    )
