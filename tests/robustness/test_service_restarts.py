"""Faults of a real ``symbolink serve``, continued (subprocesses on loopback ports, every wait
bounded).

* SIGKILL during a reload, then a restart: the server comes up on the file as it is on disk —
  the new ontology when it is valid; when the file on disk is broken, it does not come up on an
  older one (there is no record of "the last good file", and the snapshot cache is keyed by
  the bytes of the file): ``/healthz`` answers, ``/readyz`` says ``failed`` and why, every KB
  endpoint answers 503 with ``Retry-After``, and fixing the file (watch or reload) makes it ready.
* A plan whose step can never be satisfied ends, at the longest simulated time allowed, in a
  reported ``timeout`` — while other requests are answered.
"""

from __future__ import annotations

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
from served_state import (
    LIFT,
    WATCH_INTERVAL,
    break_file,
    executions_run,
    metric_value,
    serving_digest,
    sha256_hex,
)
from service_fixtures import (
    AUTH,
    Server,
    copy_bundled_ontology,
    restart,
    save_like_an_editor,
    start_server,
    wait_for,
    with_phrase,
)
from symbolink.controller.scene_file import bundled_scene_path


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
        assert serving_digest(http) == sha256_hex(
            valid
        )  # the last valid ontology is the file's bytes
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
    break_file(owl, "truncated")  # ... and the next save is cut short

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
        assert metric_value(http.get("/metrics").text, "symbolink_kb_loaded") == 0.0

        valid = with_phrase(f"hoist fixed {uuid.uuid4().hex}")
        save_like_an_editor(owl, valid)
        if not watch:
            fixed = http.post("/v1/kb/reload", headers=AUTH, timeout=60)
            assert fixed.status_code == 200, fixed.text
            assert fixed.json()["previous_digest"] is None
        assert wait_for(lambda: http.get("/readyz").status_code == 200, timeout=30)
        assert serving_digest(http) == sha256_hex(valid)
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
        before = executions_run(http)
        response = http.post("/v1/execute", json=body)
        assert response.status_code == 422
        assert response.json()["what"] == "step_timeout"
        # refused before it ran: no execution was counted
        assert executions_run(http) == before
