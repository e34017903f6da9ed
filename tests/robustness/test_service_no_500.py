"""Input that used to answer 500: lone surrogates, control characters, non-finite numbers,
symlink loops in the robots folder; and ``If-None-Match: *`` (RFC 9110 §13.1.2)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest
from service_fixtures import assert_problem, client_for, small_settings
from symbolink.controller.scene_file import bundled_scene_path

JSON = {"content-type": "application/json"}
FAST = {"dt": 0.05, "step_timeout": 0.5, "rank_samples": 0}


# Raw bodies: a JSON escape of a lone surrogate reads as a str no UTF-8 encoder accepts.
SURROGATES = [
    r'{"text": "(\u0027lift\u0027, \u0027\ud800\u0027)"}',
    r'{"text": "; \udfff comment\n(\u0027lift\u0027, \u0027spatula\u0027)"}',
    r'{"text": "(\u0027\ud800\u0027, \u0027spatula\u0027)"}',
    r'{"text": "(plan p (step \ud800 (\u0027lift\u0027, \u0027spatula\u0027)))"}',
    r'{"text": "(\u0027lift\u0027, \u0027spat\ud800ula\u0027"}',
    r'{"triples": [["lift", "spatula"]], "steps": [{"name": "\ud800", "constraints": [0]}]}',
    r'{"triples": [["\ud83d\ude00", "spatula"]]}',
    r'{"text": "(\u0027lift\u0027, \u0027\u001b[2J\u0007\u0027)"}',
]


@pytest.mark.parametrize("body", SURROGATES)
@pytest.mark.parametrize("path", ["/v1/translate", "/v1/execute"])
def test_surrogates_and_control_characters_never_answer_500(client, path, body):
    if path == "/v1/execute":
        body = body[:-1] + ', "options": ' + json.dumps(FAST) + "}"
    response = client.post(path, content=body.encode(), headers=JSON)
    assert response.status_code < 500, response.text
    json.loads(response.content.decode("utf-8"))  # valid UTF-8 JSON, surrogates escaped


def _scene() -> dict[str, Any]:
    return json.loads(bundled_scene_path().read_text())


def test_a_quaternion_that_overflows_is_a_problem_not_a_500(client):
    scene = _scene()
    scene["objects"]["oven"]["quaternion"] = [1e308, 1e308, 0, 0]
    body = {"triples": [["lift", "spatula"]], "scene": scene, "options": FAST}
    response = client.post("/v1/execute", json=body)
    assert response.status_code == 422, response.text
    assert json.loads(response.content)["type"] == "/problems/invalid-scene"  # no Infinity


def test_a_number_beyond_the_float_range_in_a_scene_is_refused_at_its_place(client):
    body = '{"triples": [["lift", "spatula"]], "scene": {"objects": {"x": {"size": 1e999}}}}'
    problem = assert_problem(
        client.post("/v1/execute", content=body, headers=JSON), 422, "invalid-request"
    )
    assert "scene.objects.x.size" in problem["detail"]


def test_a_symlink_loop_in_the_robots_folder_is_not_a_500(tmp_path: Path):
    robots = tmp_path / "robots"
    robots.mkdir()
    os.symlink(robots / "b.urdf", robots / "a.urdf")
    os.symlink(robots / "a.urdf", robots / "b.urdf")
    os.symlink(robots / "loop", robots / "loop")
    with client_for(small_settings(robots_dir=robots)) as test_client:
        for name in ("a.urdf", "loop/x.urdf", "missing.urdf"):
            body = {"triples": [["lift", "spatula"]], "robot": name, "options": FAST}
            problem = assert_problem(
                test_client.post("/v1/execute", json=body), 422, "robot-not-allowed"
            )
            assert problem["known"] == []


def test_if_none_match_star_and_weak_tags_answer_304(client):
    first = client.get("/v1/kb/actions")
    assert first.status_code == 200
    etag = first.headers["etag"]
    for header in ("*", f"W/{etag}", f'"other", {etag}'):
        again = client.get("/v1/kb/actions", headers={"If-None-Match": header})
        assert again.status_code == 304, header
        assert again.headers["etag"] == etag
    assert client.get("/v1/kb/actions", headers={"If-None-Match": '"x"'}).status_code == 200
