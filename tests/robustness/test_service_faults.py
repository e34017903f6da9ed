"""Faults of a real ``symbolink serve`` (subprocesses on loopback ports, every wait bounded).

* The ontology file replaced, while serving, by a truncated, a non-XML or a logically
  inconsistent file: with ``--watch`` the old snapshot keeps answering, ``/readyz`` and
  ``/metrics`` show the failed reload, and a valid file afterwards is picked up; without it,
  ``POST /v1/kb/reload`` answers 422 with the reasons and the old snapshot keeps answering.
* SIGKILL during a reload, then a restart: the server comes up on the file as it is on disk —
  the new ontology when it is valid; when the file on disk is broken, it does not come up on an
  older one (there is no record of "the last good file", and the snapshot cache is keyed by
  the bytes of the file): ``/healthz`` answers, ``/readyz`` says ``failed`` and why, every KB
  endpoint answers 503 with ``Retry-After``, and fixing the file (watch or reload) makes it ready.
* A plan whose step can never be satisfied ends, at the longest simulated time allowed, in a
  reported ``timeout`` — while other requests are answered.
"""

from __future__ import annotations

import hashlib
import json
import threading
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import psutil
import pytest
from service_fixtures import (
    AUTH,
    BROKEN,
    BROKEN_WORDS,
    Server,
    copy_bundled_ontology,
    restart,
    save_like_an_editor,
    shared_kb,
    start_server,
    wait_for,
    with_phrase,
)
from symbolink.controller.scene_file import bundled_scene_path

LIFT = {"triples": [["lift", "spatula"]]}
WATCH_INTERVAL = "0.2"


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _metric(text: str, name: str) -> float:
    """The value of the sample ``name`` (with its labels, exactly) in Prometheus text."""
    for line in text.splitlines():
        if line.startswith(name + " "):
            return float(line.rsplit(" ", 1)[1])
    return 0.0


def _executions(http: httpx.Client) -> float:
    """Executions run so far, whatever their result."""
    prefix = "symbolink_executions_total{"
    lines = http.get("/metrics").text.splitlines()
    return sum(float(line.rsplit(" ", 1)[1]) for line in lines if line.startswith(prefix))


def _failed_reloads(http: httpx.Client, trigger: str) -> float:
    name = f'symbolink_kb_reloads_total{{result="failed",trigger="{trigger}"}}'
    return _metric(http.get("/metrics").text, name)


@pytest.fixture(scope="module")
def warm() -> str:
    """Fill the suite's snapshot cache with the bundled ontology, so servers start warm."""
    return shared_kb().digest


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("server-logs")


@pytest.fixture
def running(logs) -> Iterator[list[Server]]:
    """Servers a test starts are stopped (or killed) at its end, whatever happens."""
    servers: list[Server] = []
    yield servers
    for server in servers:
        server.stop()


def _serving(http: httpx.Client) -> str:
    return http.get("/v1/kb").json()["digest"]


def _break(path: Path, name: str) -> None:
    data = BROKEN[name]()
    if name == "truncated":  # a save caught half way: the same file, written in place
        path.write_bytes(data)
    else:
        save_like_an_editor(path, data)


# -- with --watch --------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def watched(tmp_path_factory, logs, warm) -> Iterator[tuple[Server, Path]]:
    owl = copy_bundled_ontology(tmp_path_factory.mktemp("watched") / "watched.owl")
    server = start_server(
        logs,
        "--ontology",
        str(owl),
        "--watch",
        env={"SYMBOLINK_WATCH_INTERVAL": WATCH_INTERVAL},
        name="watch",
    )
    try:
        server.wait_ready()
        yield server, owl
    finally:
        assert server.stop() == 0, server.output()[-3000:]


@pytest.mark.parametrize("breakage", sorted(BROKEN))
def test_watch_serves_the_old_snapshot_through_a_broken_file_then_takes_a_valid_one(
    watched, breakage
):
    server, owl = watched
    with server.client() as http:
        serving = _serving(http)
        before = http.post("/v1/translate", json=LIFT).json()
        failed = _failed_reloads(http, "watch")
        started = time.time()

        _break(owl, breakage)
        assert wait_for(lambda: _failed_reloads(http, "watch") > failed, timeout=30), (
            server.output()[-3000:]
        )
        ready = http.get("/readyz")
        assert ready.status_code == 200  # still ready, on the old snapshot
        status = ready.json()
        assert status["kb"]["digest"] == serving
        assert status["last_reload"]["ok"] is False
        assert status["last_error"]["trigger"] == "watch"
        assert status["last_error"]["at"] >= started
        assert BROKEN_WORDS[breakage] in status["last_error"]["error"]
        assert _metric(http.get("/metrics").text, "symbolink_kb_last_reload_failed") == 1.0
        assert http.post("/v1/translate", json=LIFT).json() == before
        assert _serving(http) == serving

        phrase = f"hoist after {breakage}"
        valid = with_phrase(phrase)
        save_like_an_editor(owl, valid)
        assert wait_for(lambda: _serving(http) == _sha256(valid), timeout=30), server.output()[
            -3000:
        ]
        answer = http.post("/v1/translate", json={"triples": [[phrase, "spatula"]]}).json()
        assert answer["ignored"] == [], answer
        assert answer["steps"][0]["chains"][0]["sources"][0]["action"] == "lift"
        assert _metric(http.get("/metrics").text, "symbolink_kb_last_reload_failed") == 0.0
        assert http.get("/readyz").json()["last_reload"]["ok"] is True


# -- without --watch: POST /v1/kb/reload ---------------------------------------------------------
@pytest.fixture(scope="module")
def unwatched(tmp_path_factory, logs, warm) -> Iterator[tuple[Server, Path]]:
    owl = copy_bundled_ontology(tmp_path_factory.mktemp("unwatched") / "served.owl")
    server = start_server(logs, "--ontology", str(owl), name="reload")
    try:
        server.wait_ready()
        yield server, owl
    finally:
        assert server.stop() == 0, server.output()[-3000:]


@pytest.mark.parametrize("breakage", sorted(BROKEN))
def test_reloading_a_broken_file_is_422_with_reasons_and_the_old_snapshot_serves(
    unwatched, breakage
):
    server, owl = unwatched
    with server.client(timeout=60) as http:
        serving = _serving(http)
        before = http.post("/v1/translate", json=LIFT).json()
        _break(owl, breakage)

        response = http.post("/v1/kb/reload", headers=AUTH)
        assert response.status_code == 422, response.text
        assert response.headers["content-type"].startswith("application/problem+json")
        problem = response.json()
        assert problem["type"] == "/problems/ontology-rejected"
        assert BROKEN_WORDS[breakage] in problem["reason"]
        assert problem["serving_digest"] == serving
        assert "keeps serving" in problem["detail"]
        if breakage == "inconsistent":
            assert problem["explanation"]
        assert http.post("/v1/translate", json=LIFT).json() == before
        assert _serving(http) == serving
        status = http.get("/readyz").json()
        assert (status["status"], status["last_reload"]["ok"]) == ("ready", False)
        assert status["last_error"]["trigger"] == "api"

        valid = with_phrase(f"hoist after reload of {breakage}")
        save_like_an_editor(owl, valid)
        fixed = http.post("/v1/kb/reload", headers=AUTH)
        assert fixed.status_code == 200, fixed.text
        assert fixed.json()["changed"] is True
        assert fixed.json()["previous_digest"] == serving
        assert _serving(http) == _sha256(valid)


# -- SIGKILL mid-reload, restart -----------------------------------------------------------------
def _java_children(pid: int) -> list[psutil.Process]:
    try:
        children = psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []
    found = []
    for child in children:
        try:
            if "java" in child.name().lower():
                found.append(child)
        except psutil.NoSuchProcess:
            pass
    return found


def _kill_during_reload(server: Server) -> list[psutil.Process]:
    """POST a reload, SIGKILL the server while HermiT (its java child) is reasoning; the
    reasoner processes seen then."""
    outcome: dict[str, Any] = {}

    def reload() -> None:
        try:
            outcome["response"] = httpx.post(
                f"{server.base}/v1/kb/reload", headers=AUTH, timeout=60
            )
        except httpx.TransportError as error:
            outcome["error"] = error

    thread = threading.Thread(target=reload, daemon=True)
    thread.start()
    seen: list[psutil.Process] = []
    deadline = time.monotonic() + 30
    while not seen and time.monotonic() < deadline and "response" not in outcome:
        seen = _java_children(server.pid)
        time.sleep(0.005)
    assert seen, f"no reasoner ran during the reload: {outcome}"
    server.kill()
    thread.join(timeout=30)
    assert "error" in outcome, f"the reload finished before the kill: {outcome}"
    return seen


def _gone(processes: list[psutil.Process], timeout: float = 60.0) -> bool:
    return wait_for(lambda: not any(p.is_running() for p in processes), timeout, every=0.2)


def test_a_kill_during_a_reload_restarts_on_the_new_valid_file(tmp_path, logs, warm, running):
    owl = copy_bundled_ontology(tmp_path / "killed.owl")
    server = start_server(logs, "--ontology", str(owl), name="kill-valid")
    running.append(server)
    server.wait_ready()
    valid = with_phrase(f"hoist {uuid.uuid4().hex}")  # never cached: HermiT must reason
    save_like_an_editor(owl, valid)
    reasoners = _kill_during_reload(server)

    again = restart(server, logs, name="kill-valid-restart")
    running.append(again)
    again.wait_ready()
    with again.client() as http:
        assert _serving(http) == _sha256(valid)  # the last valid ontology is the file's bytes
        assert http.get("/readyz").json()["kb"]["trigger"] == "startup"
    assert _gone(reasoners), "the killed server's reasoner is still running"
    cache = Path(server.env["SYMBOLINK_CACHE_DIR"])
    leftovers = sorted(p.name for p in cache.glob(".kb-*.tmp"))
    assert leftovers == [], f"half-written cache entries left behind: {leftovers}"


@pytest.mark.parametrize("watch", [True, False], ids=["watch", "reload"])
def test_a_restart_on_a_broken_file_says_failed_and_recovers_when_it_is_fixed(
    tmp_path, logs, warm, running, watch
):
    owl = copy_bundled_ontology(tmp_path / "broken-at-restart.owl")
    server = start_server(logs, "--ontology", str(owl), name="kill-broken")
    running.append(server)
    server.wait_ready()
    save_like_an_editor(owl, with_phrase(f"hoist {uuid.uuid4().hex}"))
    _kill_during_reload(server)  # killed while loading the new file ...
    _break(owl, "truncated")  # ... and the next save is cut short

    port = int(server.base.rsplit(":", 1)[1])
    args = ["--ontology", str(owl), *(["--watch"] if watch else [])]
    env = {"SYMBOLINK_WATCH_INTERVAL": WATCH_INTERVAL}
    again = start_server(logs, *args, env=env, port=port, name="kill-broken-restart")
    running.append(again)
    again.wait_listening()
    status = again.wait_settled()
    with again.client() as http:
        assert http.get("/healthz").status_code == 200
        assert status.status_code == 503
        body = status.json()
        assert body["status"] == "failed"
        assert body["kb"] is None
        assert "cannot load ontology" in body["last_error"]["error"]
        # the watcher tries the file once more after the failed start (same bytes, same error)
        assert body["last_error"]["trigger"] in ({"startup", "watch"} if watch else {"startup"})
        for method, path in [
            ("POST", "/v1/translate"),
            ("GET", "/v1/kb"),
            ("GET", "/v1/kb/objects"),
        ]:
            response = http.request(method, path, json=LIFT if method == "POST" else None)
            assert response.status_code == 503, response.text
            assert response.json()["type"] == "/problems/kb-not-ready"
            assert response.headers["retry-after"]
        assert _metric(http.get("/metrics").text, "symbolink_kb_loaded") == 0.0

        valid = with_phrase(f"hoist fixed {uuid.uuid4().hex}")
        save_like_an_editor(owl, valid)
        if not watch:
            fixed = http.post("/v1/kb/reload", headers=AUTH, timeout=60)
            assert fixed.status_code == 200, fixed.text
            assert fixed.json()["previous_digest"] is None
        assert wait_for(lambda: http.get("/readyz").status_code == 200, timeout=30)
        assert _serving(http) == _sha256(valid)
        assert http.post("/v1/translate", json=LIFT).status_code == 200


# -- a step that can never be satisfied ---------------------------------------------------------
@pytest.fixture(scope="module")
def default_server(logs, warm) -> Iterator[Server]:
    """A server with the default limits (60 s simulated per step)."""
    server = start_server(logs, name="defaults")
    try:
        server.wait_ready()
        yield server
    finally:
        assert server.stop() == 0, server.output()[-3000:]


def _far_scene() -> dict[str, Any]:
    scene = json.loads(bundled_scene_path().read_text())
    scene["objects"]["oven"]["position"] = [10.0, -0.3, 0.85]  # 10 m away: out of reach
    return scene


def test_an_unsatisfiable_step_ends_in_a_reported_timeout_not_a_hang(default_server):
    body = {
        "triples": [["move under", "spatula", "pancake"]],
        "scene": _far_scene(),
        "options": {"step_timeout": 60.0},
    }
    answers: list[httpx.Response] = []

    def execute() -> None:
        answers.append(httpx.post(f"{default_server.base}/v1/execute", json=body, timeout=60))

    runs = [threading.Thread(target=execute) for _ in range(3)]  # queued one at a time
    for run in runs:
        run.start()
    probes = 0
    with default_server.client(timeout=5) as http:
        while any(run.is_alive() for run in runs):  # the loop answers meanwhile
            assert http.get("/healthz").status_code == 200
            probes += 1
            time.sleep(0.05)
    for run in runs:
        run.join(timeout=60)
    assert probes >= 1 and len(answers) == 3
    for answer in answers:
        assert answer.status_code == 200, answer.text
        report = answer.json()["report"]
        (step,) = report["steps"]
        assert report["reached"] is False
        assert (step["reached"], step["reason"]) == (False, "timeout")
        assert step["time"] == pytest.approx(60.0, abs=0.01)  # the whole simulated budget
        assert step["cycles"] == round(60.0 / report["dt"])


def test_an_execution_beyond_the_limits_is_refused_before_it_runs(default_server):
    with default_server.client(timeout=10) as http:
        body = {"triples": [["lift", "spatula"]], "options": {"step_timeout": 3600}}
        before = _executions(http)
        response = http.post("/v1/execute", json=body)
        assert response.status_code == 422
        assert response.json()["what"] == "step_timeout"
        # refused before it ran: no execution was counted
        assert _executions(http) == before
