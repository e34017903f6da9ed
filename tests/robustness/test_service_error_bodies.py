"""Error bodies carry no traceback and no absolute server path the client did not send."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest
from service_fixtures import (
    ROOT,
    assert_problem,
    chain_body,
    client_for,
    small_settings,
)
from symbolink.controller.robot_model import bundled_urdf_path
from symbolink.kb import bundled_ontology_path


# -- error bodies --------------------------------------------------------------------------------
def _server_paths(*extra: Path) -> list[str]:
    """Absolute paths of this server that a client must not learn from an error."""
    import symbolink

    places = {
        ROOT,
        Path(symbolink.__file__).resolve().parent,
        Path(sys.prefix),
        Path(sys.base_prefix),
        Path.home(),
        bundled_ontology_path().resolve().parent,
        bundled_urdf_path().resolve().parent,
        *extra,
    }
    return sorted({str(p) for p in places})


def test_an_internal_error_answers_no_traceback_and_no_path(monkeypatch):
    from symbolink.service.routers import execute, translate

    def broken(*args: Any, **kwargs: Any) -> Any:
        raise RuntimeError(f"boom in {ROOT / 'service' / 'pipeline.py'} line 42")

    monkeypatch.setattr(translate, "translate", broken)
    monkeypatch.setattr(execute, "translate", broken)
    with client_for(small_settings(translate_cache_size=0)) as client:
        for path in ("/v1/translate", "/v1/execute"):
            response = client.post(path, json={"triples": [["lift", "spatula"]]})
            problem = assert_problem(response, 500, "internal-error")
            assert "boom" not in response.text
            assert "RuntimeError" not in response.text
            for place in _server_paths():
                assert place not in response.text, (place, problem)


@pytest.fixture(scope="module")
def broken_robots(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("broken-robots") / "robots"
    folder.mkdir()
    (folder / "truncated.urdf").write_text("<robot name='x'><link name=")
    urdf = bundled_urdf_path().read_text()
    (folder / "continuous.urdf").write_text(urdf.replace('type="revolute"', 'type="continuous"'))
    return folder


@pytest.mark.parametrize("robot", ["truncated.urdf", "continuous.urdf"])
@pytest.mark.parametrize("path", ["/v1/execute", "/v1/check"])
def test_a_broken_robot_file_is_refused_without_the_server_path(broken_robots, robot, path):
    body: dict[str, Any]
    if path == "/v1/execute":
        body = {"triples": [["lift", "spatula"]], "robot": robot}
    else:
        chain = chain_body()
        body = {"steps": [{"name": "s", "chains": [chain]}], "robot": robot, "samples": 2}
    with client_for(small_settings(robots_dir=broken_robots)) as client:
        response = client.post(path, json=body)
    problem = assert_problem(response, 422, "invalid-robot")
    assert robot in problem["detail"]  # the name the client sent
    for place in [str(broken_robots.resolve()), *_server_paths()]:
        assert place not in response.text, (place, response.text)


def _public_bad_requests() -> list[tuple[str, str, dict[str, Any]]]:
    return [
        ("POST", "/v1/translate", {"json": {"text": "(perform (an action (type lift))))"}}),
        ("POST", "/v1/translate", {"content": b"\xff", "headers": {"content-type": "text/plain"}}),
        (
            "POST",
            "/v1/translate",
            {"content": b'{"text": NaN}', "headers": {"content-type": "application/json"}},
        ),
        ("POST", "/v1/translate", {"json": {"text": "(" * 100 + ")" * 100}}),
        ("POST", "/v1/translate", {"json": {"triples": [["lift", "spatula"]], "x": 1}}),
        ("POST", "/v1/execute", {"json": {"triples": [["lift", "spatula"]], "robot": "../x.urdf"}}),
        (
            "POST",
            "/v1/execute",
            {"json": {"triples": [["lift", "spatula"]], "scene": {"objects": 1}}},
        ),
        (
            "POST",
            "/v1/execute",
            {"json": {"triples": [["lift", "spatula"]], "options": {"step_timeout": 99}}},
        ),
        ("POST", "/v1/check", {"json": {"steps": [{"name": "s", "chains": []}]}}),
        ("GET", "/v1/nothing", {}),
        ("DELETE", "/v1/translate", {}),
        ("GET", "/problems/nothing", {}),
    ]


def test_client_errors_name_no_server_path():
    with client_for(small_settings()) as client:
        for method, path, kwargs in _public_bad_requests():
            response = client.request(method, path, **kwargs)
            assert 400 <= response.status_code < 500, (path, response.text)
            assert_problem(response, response.status_code)
            for place in _server_paths():
                assert place not in response.text, (path, place, response.text)


def test_a_failed_start_does_not_tell_clients_the_ontology_path(tmp_path):
    """/readyz (for operators) says why; the public endpoints say *that* it is not ready."""
    broken = tmp_path / "server-side" / "broken.owl"
    broken.parent.mkdir()
    broken.write_text("not RDF/XML")
    settings = small_settings(ontology=broken, cache_dir=tmp_path / "cache")
    with client_for(settings, serve_shared=False) as client:
        assert _wait_status(client, "failed")
        assert str(broken) in client.get("/readyz").text  # the operator's view names the file
        for method, path, kwargs in [
            ("POST", "/v1/translate", {"json": {"triples": [["lift", "spatula"]]}}),
            ("POST", "/v1/execute", {"json": {"triples": [["lift", "spatula"]]}}),
            ("GET", "/v1/kb/objects", {}),
        ]:
            response = client.request(method, path, **kwargs)
            assert_problem(response, 503, "kb-not-ready")
            assert str(tmp_path) not in response.text, response.text


def _wait_status(client: Any, status: str, timeout: float = 30.0) -> bool:
    from service_fixtures import wait_for

    return wait_for(lambda: client.get("/readyz").json()["status"] == status, timeout)
