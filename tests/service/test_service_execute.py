"""POST /v1/execute: bounded simulated executions in a worker process."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from service_helpers import assert_problem

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
FAST = {"dt": 0.02, "step_timeout": 5.0, "rank_samples": 0}


def test_the_pancake_plan_runs_and_reports_every_step(client):
    text = (EXAMPLES / "pancake.plan").read_text(encoding="utf-8")
    response = client.post("/v1/execute", json={"text": text, "options": FAST})
    assert response.status_code == 200, response.text
    answer = response.json()
    assert answer["ignored"] == []
    report = answer["report"]
    assert report["robot"] == "lwr4_spatula" and report["scene"] == "pancake"
    assert report["dt"] == FAST["dt"]
    assert [s["name"] for s in report["steps"]] == ["approach", "under", "lift", "flip"]
    for step in report["steps"]:
        assert step["time"] <= FAST["step_timeout"] + FAST["dt"]
        assert step["reached"] == (step["reason"] is None)
    assert report["reached"] == all(s["reached"] for s in report["steps"])


@pytest.mark.parametrize("mode", ["dls", "qp"])
def test_the_controller_mode_is_an_option_and_every_step_keeps_clear(client, mode):
    text = (EXAMPLES / "pancake.plan").read_text(encoding="utf-8")
    body = {"text": text, "options": {**FAST, "dt": 0.01, "mode": mode}}
    report = client.post("/v1/execute", json=body).json()["report"]
    assert report["controller"] == mode
    assert all(s["controller"] == mode for s in report["steps"])
    assert report["reached"] and report["penetrations"] == 0
    assert all(s["min_distances"] for s in report["steps"])  # collisions are checked


def test_an_unknown_controller_mode_is_refused_with_the_valid_ones(client):
    body = {"triples": [["lift", "spatula"]], "options": {**FAST, "mode": "pid"}}
    response = client.post("/v1/execute", json=body)
    assert response.status_code == 422
    assert "dls" in response.text and "qp" in response.text


def test_triples_execute_and_ignored_ones_are_reported(client):
    body = {"triples": [["lift", "spatula"], ["dance", "spatula"]], "options": FAST}
    answer = client.post("/v1/execute", json=body).json()
    (ignored,) = answer["ignored"]
    assert "dance" in ignored["reason"]
    (step,) = answer["report"]["steps"]
    (chain,) = step["chains"]
    assert (chain["tool"], chain["object"]) == ("spatula", "world")


def test_a_trajectory_is_recorded_when_asked(client):
    body = {
        "triples": [
            ["point towards", "spatula", "oven"],
            ["keep horizontal", "spatula"],
            ["move next to", "spatula", "pancake"],
        ],
        "options": {**FAST, "record_every": 0.1},
    }
    (step,) = client.post("/v1/execute", json=body).json()["report"]["steps"]
    times = step["trajectory"]["times"]
    assert step["time"] > 0.2  # the approach takes a while from the scene's start pose
    assert len(times) >= 2
    assert times == sorted(times)
    assert times[1] - times[0] == pytest.approx(0.1)


@pytest.mark.parametrize(
    ("settings", "options", "what"),
    [
        ({}, {"step_timeout": 61.0}, "step_timeout"),
        ({"min_dt": 0.01}, {"dt": 0.005}, "dt"),
        ({"max_sim_time": 10.0}, {"step_timeout": 6.0}, "simulated time"),  # 2 steps × 6 s
        ({"max_steps": 1}, {"step_timeout": 1.0}, "steps"),
        ({"max_rank_samples": 4}, {"rank_samples": 5}, "rank_samples"),
    ],
)
def test_requests_over_the_limits_are_refused_before_running(make_client, settings, options, what):
    client = make_client(**settings)
    body = {
        "triples": [["lift", "spatula"], ["keep horizontal", "spatula"]],
        "steps": [{"name": "a", "constraints": [0]}, {"name": "b", "constraints": [1]}],
        "options": options,
    }
    problem = assert_problem(client.post("/v1/execute", json=body), 422, "limit-exceeded")
    assert problem["what"] == what
    assert problem["requested"] > problem["limit"] or what == "dt"
    assert 'symbolink_executions_total{result="reached"}' not in client.get("/metrics").text


def test_the_default_request_is_within_the_limits(make_client):
    """4 steps × 60 s = 240 s is allowed by default; a fifth step is not."""
    client = make_client()
    four = {
        "triples": [["lift", "spatula"]],
        "steps": [{"name": f"s{i}", "constraints": [0]} for i in range(5)],
    }
    problem = assert_problem(client.post("/v1/execute", json=four), 422, "limit-exceeded")
    assert problem["what"] == "steps" and problem["limit"] == 4


@pytest.mark.parametrize(
    "options",
    [
        {"dt": 0},
        {"dt": -1},
        {"step_timeout": 0},
        {"record_every": 0.0},
        {"rank_samples": -1},
        {"gain": 3},
    ],
)
def test_invalid_options_are_422(client, options):
    body = {"triples": [["lift", "spatula"]], "options": options}
    assert_problem(client.post("/v1/execute", json=body), 422, "invalid-request")


def test_a_robot_path_outside_the_folder_is_refused(client):
    body = {"triples": [["lift", "spatula"]], "robot": "/etc/passwd", "options": FAST}
    problem = assert_problem(client.post("/v1/execute", json=body), 422, "robot-not-allowed")
    assert "lwr4_spatula.urdf" in problem["detail"]


def test_a_robot_in_a_configured_folder_is_used(make_client, tmp_path):
    from symbolink.controller import bundled_urdf_path

    folder = tmp_path / "robots"
    folder.mkdir()
    (folder / "arm.urdf").write_bytes(bundled_urdf_path().read_bytes())
    client = make_client(robots_dir=folder)
    body = {"triples": [["lift", "spatula"]], "robot": "arm.urdf", "options": FAST}
    response = client.post("/v1/execute", json=body)
    assert response.status_code == 200, response.text
    assert (
        client.post("/v1/execute", json={**body, "robot": "../robots/arm.urdf"}).status_code == 422
    )  # no way out of the folder, not even back into it


def test_a_broken_urdf_in_the_folder_is_a_422(make_client, tmp_path):
    folder = tmp_path / "robots"
    folder.mkdir()
    (folder / "broken.urdf").write_text("<robot name='x'><link name='a'></robot>")
    client = make_client(robots_dir=folder)
    body = {"triples": [["lift", "spatula"]], "robot": "broken.urdf", "options": FAST}
    problem = assert_problem(client.post("/v1/execute", json=body), 422, "invalid-robot")
    # The robot by the name the client sent; the server's folder is nobody else's business.
    assert "'broken.urdf'" in problem["detail"]
    assert problem["path"] == "broken.urdf"
    assert str(tmp_path) not in json.dumps(problem)


def test_a_robot_name_with_a_nul_byte_is_not_allowed(make_client, tmp_path):
    from symbolink.controller import bundled_urdf_path

    folder = tmp_path / "robots"
    folder.mkdir()
    (folder / "arm.urdf").write_bytes(bundled_urdf_path().read_bytes())
    (folder / "out.urdf").symlink_to(bundled_urdf_path())  # a symlink out: refused, not listed
    client = make_client(robots_dir=folder)
    body = {"triples": [["lift", "spatula"]], "robot": "arm.urdf\u0000", "options": FAST}
    problem = assert_problem(client.post("/v1/execute", json=body), 422, "robot-not-allowed")
    assert problem["known"] == ["arm.urdf"]


def test_an_inline_scene_is_used(client):
    from symbolink.controller import bundled_scene_path

    scene = json.loads(bundled_scene_path().read_text(encoding="utf-8"))
    scene["name"] = "my kitchen"
    body = {"triples": [["lift", "spatula"]], "scene": scene, "options": FAST}
    response = client.post("/v1/execute", json=body)
    assert response.status_code == 200, response.text
    assert response.json()["report"]["scene"] == "my kitchen"
    scene["robot"]["tool_frames"] = {}
    problem = assert_problem(
        client.post("/v1/execute", json={**body, "scene": scene}), 422, "invalid-scene"
    )
    assert "spatula" in problem["detail"]
