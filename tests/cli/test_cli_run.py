"""``symbolink run``, ``instances`` and ``figures`` on the bundled plan, scene and robot."""

from __future__ import annotations

import json

import numpy as np
import pytest
from symbolink.cli.main import main
from symbolink.controller import load_scene
from symbolink.evaluation.instances import project


def test_run_reaches_every_pancake_step_and_reports_axes(capsys, tmp_path):
    plot = tmp_path / "run.png"
    assert main(["run", "--plot", str(plot), "--no-collisions"]) == 0
    out = capsys.readouterr().out
    for step in ("approach", "under", "lift", "flip"):
        assert f"step {step}: reached" in out
    assert "4 of 4 steps reached" in out
    assert "yaw" in out and "in [1.785, 1.985]" in out  # flip: 0.6π ± 0.1
    assert plot.stat().st_size > 20_000


def test_run_json_has_steps_events_and_final_values(capsys):
    assert main(["run", "--json", "--no-collisions"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [s["name"] for s in report["steps"]] == ["approach", "under", "lift", "flip"]
    flip = report["steps"][3]
    assert flip["reached"] is True
    world = next(c for c in flip["chains"] if c["object"] == "world")
    yaw = next(a for a in world["axes"] if a["axis"] == "yaw")
    assert abs(yaw["value"] - 0.6 * np.pi) < 0.1 + 0.05
    assert report["ignored"] == []


@pytest.mark.parametrize("controller", ["dls", "qp"])
def test_run_with_collisions_enters_no_object_and_shows_distances(controller, capsys):
    # With geometry every step is reached in the bundled set-up ('next to' edge to edge,
    # 'under' between the oven's top and the pancake's centre plane, the blade-pancake contact
    # allowed by the scene, the handle offset), and nothing enters anything it may not
    assert main(["run", "--json", "--controller", controller]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["controller"] == controller and report["penetrations"] == 0
    assert [s["reached"] for s in report["steps"]] == [True, True, True, True]
    under = report["steps"][1]
    assert under["penetrations"] == [] and under["min_distance"] > 0
    pairs = {tuple(d["pair"]) for d in under["min_distances"]}
    assert ("spatula.blade", "oven") in pairs  # checked: it may touch the support, not enter it
    assert ("spatula.blade", "pancake") not in pairs  # the contact 'under' is about: allowed
    assert main(["run", "--controller", controller]) == 0
    out = capsys.readouterr().out
    assert f"controller {controller}" in out and "closest: " in out
    assert "4 of 4 steps reached, 0 penetrations" in out


def test_unsatisfiable_step_times_out_and_exits_1(tmp_path, capsys):
    # Different chains (pancake, oven), so compatible by Eq. 6 — but under the pancake and
    # 0.2 m over the oven cannot both hold: the step must end in a reported timeout.
    plan = tmp_path / "both.plan"
    plan.write_text("('move under', 'spatula', 'pancake')\n('move over', 'spatula', 'oven')\n")
    assert main(["run", str(plan), "--timeout", "0.5"]) == 1
    out = capsys.readouterr().out
    assert "step main: NOT reached (timeout) after 0.50 s" in out


def test_projected_instances_satisfy_every_chain(capsys):
    assert main(["instances", "--step", "approach", "--n", "4", "--no-reach"]) == 0
    assert "approach: 4 allowed poses sampled" in capsys.readouterr().out


def test_projection_reports_failure_when_the_set_is_empty():
    from symbolink.core import INF, ConstraintSet, Linkage, LinkageConstraint

    scene = load_scene()
    positions = np.tile([-INF, INF], (6, 1))
    positions[2] = (5.0, 5.0)  # 5 m above the oven, but only 2 iterations to get there
    step = ConstraintSet.build(
        "s",
        [
            LinkageConstraint(
                Linkage.CYLINDRICAL,
                "spatula",
                "oven",
                positions,
                np.tile([-INF, INF], (6, 1)),
                np.eye(6)[2],
            )
        ],
    )
    assert project(step, scene, np.eye(3), np.zeros(3), iterations=2) is None
    found = project(step, scene, np.eye(3), np.zeros(3), iterations=2000)
    assert found is not None
    assert abs(found.position[2] - scene.object_pose("oven").translation[2] - 5.0) < 0.02


def test_instances_without_an_unknown_constraint_exits_2(capsys):
    assert main(["instances", "--step", "lift", "--without", "cx", "--no-reach"]) == 2
    assert "'co'" in capsys.readouterr().err


def test_figures_are_written(tmp_path, capsys):
    assert main(["figures", str(tmp_path)]) == 0
    for name in ("fig3_range_controller.png", "fig4_joint_limit_avoidance.png"):
        assert (tmp_path / name).stat().st_size > 10_000
