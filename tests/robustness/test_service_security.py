"""Security of the service: the reload token, files named by requests, CORS, error bodies.

* The reload token is compared with ``secrets.compare_digest`` (spied on), wrong, missing, empty
  and misplaced tokens are refused without reloading, and reload is off without a token.
* No request makes the service read a file it names, except URDFs inside the robots folder:
  every ``open`` during the request is recorded with an audit hook, and Pinocchio's URDF reader
  (C++, invisible to the hook) is spied on.
* CORS headers appear only for configured origins.
* Error bodies carry no traceback and no absolute server path the client did not send.
"""

from __future__ import annotations

import hmac
import os
import secrets
import shutil
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from service_fixtures import (
    AUTH,
    ROOT,
    TOKEN,
    assert_problem,
    client_for,
    small_settings,
)
from symbolink.controller.robot_model import bundled_urdf_path
from symbolink.kb import bundled_ontology_path

# -- the reload token ----------------------------------------------------------------------------


@pytest.fixture
def compare_spy(monkeypatch) -> list[tuple[bytes, bytes]]:
    """Every constant-time comparison made (``secrets`` and ``hmac`` are one function)."""
    calls: list[tuple[Any, Any]] = []
    real = hmac.compare_digest

    def spy(a: Any, b: Any) -> bool:
        calls.append((a, b))
        return real(a, b)

    monkeypatch.setattr(secrets, "compare_digest", spy)
    monkeypatch.setattr(hmac, "compare_digest", spy)
    return calls


@pytest.fixture(scope="module")
def token_client() -> Iterator[Any]:
    with client_for(small_settings()) as client:
        yield client


def _as_bytes(value: Any) -> bytes:
    return value.encode() if isinstance(value, str) else bytes(value)


def test_the_token_is_compared_in_constant_time(token_client, compare_spy):
    wrong = token_client.post("/v1/kb/reload", headers={"Authorization": "Bearer not-it"})
    assert_problem(wrong, 403, "invalid-credentials")
    assert [tuple(map(_as_bytes, c)) for c in compare_spy] == [(b"not-it", TOKEN.encode())]
    compare_spy.clear()
    right = token_client.post("/v1/kb/reload", headers=AUTH)
    assert right.status_code == 200, right.text
    assert [tuple(map(_as_bytes, c)) for c in compare_spy] == [(TOKEN.encode(),) * 2]


def _reload_attempts(client: Any) -> Any:
    return client.get("/readyz").json()["last_reload"]


@pytest.mark.parametrize(
    ("headers", "status", "slug"),
    [
        ({}, 401, "missing-credentials"),
        ({"Authorization": ""}, 401, "missing-credentials"),
        ({"Authorization": "Bearer"}, 401, "missing-credentials"),
        ({"Authorization": "Bearer "}, 401, "missing-credentials"),
        ({"Authorization": f"Basic {TOKEN}"}, 401, "missing-credentials"),
        ({"Authorization": TOKEN}, 401, "missing-credentials"),
        ({"Authorization": "Bearer wrong"}, 403, "invalid-credentials"),
        ({"Authorization": f"Bearer {TOKEN}x"}, 403, "invalid-credentials"),
        ({"Authorization": f"Bearer {TOKEN[:-1]}"}, 403, "invalid-credentials"),
        ({"Authorization": f"Bearer {TOKEN.upper()}"}, 403, "invalid-credentials"),
        ({"Authorization": f"Bearer {TOKEN} {TOKEN}"}, 403, "invalid-credentials"),
        ({"X-Reload-Token": TOKEN}, 401, "missing-credentials"),
        ({"Cookie": f"token={TOKEN}"}, 401, "missing-credentials"),
    ],
    ids=[
        "none",
        "empty-header",
        "bearer-no-token",
        "bearer-blank",
        "basic-scheme",
        "no-scheme",
        "wrong",
        "suffix",
        "prefix",
        "case",
        "twice",
        "other-header",
        "cookie",
    ],
)
def test_wrong_missing_and_empty_tokens_are_refused_without_reloading(
    token_client, headers, status, slug
):
    before = _reload_attempts(token_client)
    response = token_client.post("/v1/kb/reload", headers=headers)
    problem = assert_problem(response, status, slug)
    if status == 401:
        assert response.headers["www-authenticate"].startswith("Bearer")
    assert TOKEN not in response.text  # never echoed
    assert problem["instance"] == "/v1/kb/reload"
    assert _reload_attempts(token_client) == before  # nothing was loaded


def test_a_token_in_the_query_string_is_not_accepted(token_client):
    before = _reload_attempts(token_client)
    response = token_client.post(f"/v1/kb/reload?token={TOKEN}&access_token={TOKEN}")
    assert_problem(response, 401, "missing-credentials")
    assert _reload_attempts(token_client) == before


@pytest.mark.parametrize("configured", [None, ""], ids=["unset", "empty"])
def test_reload_is_disabled_without_a_configured_token(configured, compare_spy):
    with client_for(small_settings(reload_token=configured)) as client:
        before = _reload_attempts(client)
        for headers in ({}, {"Authorization": "Bearer "}, {"Authorization": "Bearer anything"}):
            problem = assert_problem(
                client.post("/v1/kb/reload", headers=headers), 403, "reload-disabled"
            )
            assert "SYMBOLINK_RELOAD_TOKEN" in problem["detail"]
        assert _reload_attempts(client) == before
    assert compare_spy == []  # no token to compare with


# -- files named by requests ---------------------------------------------------------------------
class OpenRecorder:
    """Records the path of every ``open`` (audit event) made while :attr:`active`."""

    def __init__(self) -> None:
        self.active = False
        self.paths: list[str] = []
        self._lock = threading.Lock()

    def __call__(self, event: str, args: tuple[Any, ...]) -> None:
        if not self.active or event != "open" or not args:
            return
        path = args[0]
        if isinstance(path, int):
            return
        with self._lock:
            self.paths.append(os.fsdecode(path))

    def resolved(self) -> set[Path]:
        out: set[Path] = set()
        for path in self.paths:
            try:
                out.add(Path(path).resolve())
            except (OSError, ValueError):
                out.add(Path(path))
        return out


RECORDER = OpenRecorder()
sys.addaudithook(RECORDER)  # hooks cannot be removed; it records only while active


@pytest.fixture
def recorder() -> Iterator[OpenRecorder]:
    RECORDER.paths.clear()
    RECORDER.active = True
    try:
        yield RECORDER
    finally:
        RECORDER.active = False


@pytest.fixture(scope="module")
def places(tmp_path_factory) -> dict[str, Path]:
    """A robots folder (one URDF, an escaping symlink) and secret files outside it."""
    root = tmp_path_factory.mktemp("file-reads")
    robots = root / "robots"
    outside = root / "outside"
    robots.mkdir()
    outside.mkdir()
    shutil.copyfile(bundled_urdf_path(), robots / "arm.urdf")
    shutil.copyfile(bundled_urdf_path(), outside / "secret.urdf")
    (outside / "secret.owl").write_bytes(bundled_ontology_path().read_bytes())
    (outside / "secret.json").write_text('{"name": "secret scene"}')
    (robots / "escape.urdf").symlink_to(outside / "secret.urdf")
    return {"root": root, "robots": robots, "outside": outside}


@pytest.fixture(scope="module")
def file_client(places) -> Iterator[Any]:
    # in-process executions: the spies below see this process' file reads only
    settings = small_settings(robots_dir=places["robots"], execution_workers="thread")
    with client_for(settings) as client:
        client.post("/v1/execute", json={"triples": [["lift", "spatula"]]})  # warm imports
        yield client


@pytest.fixture
def urdf_reads(monkeypatch) -> list[str]:
    """Paths given to Pinocchio's URDF reader (C++: it opens files without an audit event)."""
    from symbolink.controller import robot_model

    reads: list[str] = []
    real = robot_model.pin.buildModelFromUrdf

    def spy(path: Any, *args: Any, **kwargs: Any) -> Any:
        reads.append(str(path))
        return real(path, *args, **kwargs)

    monkeypatch.setattr(robot_model.pin, "buildModelFromUrdf", spy)
    return reads


def _requests_naming_files(places: dict[str, Path]) -> list[tuple[str, str, dict[str, Any]]]:
    outside = places["outside"]
    secret_urdf = str(outside / "secret.urdf")
    secret_owl = str(outside / "secret.owl")
    secret_json = str(outside / "secret.json")
    chain = {
        "linkage": "cylindrical",
        "tool": "spatula",
        "object": "pancake",
        "positions": [[None, None]] * 6,
        "weights": [0, 0, 1, 0, 0, 0],
    }
    return [
        ("POST", "/v1/translate", {"json": {"text": f"(perform (an action (type {secret_owl})))"}}),
        ("POST", "/v1/translate", {"json": {"triples": [["lift", secret_urdf, secret_json]]}}),
        (
            "POST",
            "/v1/translate",
            {"json": {"text": f'(perform (an action (type "{secret_owl}")))'}},
        ),
        ("POST", "/v1/execute", {"json": {"triples": [["lift", "spatula"]], "robot": secret_urdf}}),
        (
            "POST",
            "/v1/execute",
            {"json": {"triples": [["lift", "spatula"]], "robot": "../outside/secret.urdf"}},
        ),
        (
            "POST",
            "/v1/execute",
            {"json": {"triples": [["lift", "spatula"]], "robot": "escape.urdf"}},
        ),
        (
            "POST",
            "/v1/execute",
            {"json": {"triples": [["lift", "spatula"]], "scene": {"path": secret_json}}},
        ),
        (
            "POST",
            "/v1/execute",
            {"json": {"triples": [["lift", "spatula"]], "scene": {"$ref": secret_json}}},
        ),
        (
            "POST",
            "/v1/check",
            {"json": {"steps": [{"name": "s", "chains": [chain]}], "robot": secret_urdf}},
        ),
        ("GET", f"/v1/kb/objects?path={secret_owl}", {}),
        ("GET", f"/problems/..%2F..%2F{secret_json}", {}),
        ("GET", f"/{secret_json}", {}),
        ("GET", f"/docs/../../{secret_json}", {}),
        ("POST", "/v1/kb/reload", {"headers": AUTH, "json": {"ontology": secret_owl}}),
    ]


def test_no_request_reads_a_file_it_names_outside_the_robots_folder(
    places, file_client, recorder, urdf_reads
):
    secrets_ = {p.resolve() for p in places["outside"].iterdir()}
    for method, path, kwargs in _requests_naming_files(places):
        response = file_client.request(method, path, **kwargs)
        assert response.status_code < 500, (path, kwargs, response.text)
        assert response.status_code != 200 or path.startswith(("/v1/translate", "/v1/kb")), (
            path,
            response.text,
        )
    opened = recorder.resolved()
    assert not opened & secrets_, f"files named by requests were opened: {opened & secrets_}"
    assert not any(Path(p).resolve() in secrets_ for p in urdf_reads), urdf_reads
    assert Path("/etc/passwd") not in opened


def test_a_robot_inside_the_folder_is_what_is_read(places, file_client, recorder, urdf_reads):
    """The positive control of the spies: an allowed robot is read, from inside the folder."""
    with (places["outside"] / "secret.json").open() as handle:  # the hook sees Python's opens
        handle.read()
    assert (places["outside"] / "secret.json").resolve() in recorder.resolved()
    recorder.paths.clear()
    body = {"triples": [["lift", "spatula"]], "robot": "arm.urdf", "options": {"step_timeout": 0.1}}
    file_client.app.state.services.executions._runtime._robots.clear()  # make it load again
    assert file_client.post("/v1/execute", json=body).status_code == 200
    assert [Path(p).resolve() for p in urdf_reads] == [(places["robots"] / "arm.urdf").resolve()]
    robots = places["robots"].resolve()
    ours = [p for p in recorder.resolved() if p.is_relative_to(places["root"].resolve())]
    assert all(p.is_relative_to(robots) for p in ours), ours


# -- CORS ----------------------------------------------------------------------------------------
ALLOWED = "https://planner.example"
OTHER = "https://evil.example"


def _preflight(client: Any, origin: str) -> Any:
    return client.options(
        "/v1/translate",
        headers={
            "Origin": origin,
            "Access-Control-Request-Method": "POST",
            "Access-Control-Request-Headers": "content-type",
        },
    )


def _cors_headers(response: Any) -> dict[str, str]:
    return {k: v for k, v in response.headers.items() if k.lower().startswith("access-control-")}


def test_no_cors_headers_unless_configured():
    with client_for(small_settings()) as client:
        for origin in (ALLOWED, OTHER, "null"):
            assert _cors_headers(_preflight(client, origin)) == {}
            answer = client.post(
                "/v1/translate", json={"triples": [["lift", "spatula"]]}, headers={"Origin": origin}
            )
            assert answer.status_code == 200
            assert _cors_headers(answer) == {}


@pytest.fixture(scope="module")
def cors_client() -> Iterator[Any]:
    with client_for(small_settings(cors_origins=[ALLOWED])) as client:
        yield client


def test_a_configured_origin_gets_cors_headers(cors_client):
    preflight = _preflight(cors_client, ALLOWED)
    assert preflight.status_code == 200
    headers = _cors_headers(preflight)
    assert headers["access-control-allow-origin"] == ALLOWED
    assert "POST" in headers["access-control-allow-methods"]
    assert "access-control-allow-credentials" not in headers
    for response in (
        cors_client.post(
            "/v1/translate", json={"triples": [["lift", "spatula"]]}, headers={"Origin": ALLOWED}
        ),
        cors_client.post(  # a refusal of the body guard carries them too
            "/v1/translate", content=b"x", headers={"Origin": ALLOWED, "content-type": "text/plain"}
        ),
        cors_client.get("/v1/kb/objects", headers={"Origin": ALLOWED}),
    ):
        assert response.headers["access-control-allow-origin"] == ALLOWED, response.headers


@pytest.mark.parametrize(
    "origin", [OTHER, "null", ALLOWED + ".evil.example", "http://planner.example"]
)
def test_other_origins_get_no_cors_headers(cors_client, origin):
    preflight = _preflight(cors_client, origin)
    assert "access-control-allow-origin" not in preflight.headers
    answer = cors_client.post(
        "/v1/translate", json={"triples": [["lift", "spatula"]]}, headers={"Origin": origin}
    )
    assert "access-control-allow-origin" not in answer.headers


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
        chain = {
            "linkage": "cylindrical",
            "tool": "spatula",
            "object": "pancake",
            "positions": [[None, None]] * 6,
            "weights": [0, 0, 1, 0, 0, 0],
        }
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
