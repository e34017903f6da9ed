"""Faults of a real ``symbolink serve`` (subprocesses on loopback ports, every wait bounded):
the ontology file replaced, while serving, by a truncated, a non-XML or a logically
inconsistent file. With ``--watch`` the old snapshot keeps answering, ``/readyz`` and
``/metrics`` show the failed reload, and a valid file afterwards is picked up; without it,
``POST /v1/kb/reload`` answers 422 with the reasons and the old snapshot keeps answering.

Kills, restarts and a step that can never be satisfied: ``test_service_restarts.py``.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from served_state import (
    LIFT,
    WATCH_INTERVAL,
    break_file,
    failed_reloads,
    metric_value,
    serving_digest,
    sha256_hex,
)
from service_fixtures import (
    AUTH,
    BROKEN,
    BROKEN_WORDS,
    Server,
    copy_bundled_ontology,
    save_like_an_editor,
    start_server,
    wait_for,
    with_phrase,
)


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
        serving = serving_digest(http)
        before = http.post("/v1/translate", json=LIFT).json()
        failed = failed_reloads(http, "watch")
        started = time.time()

        break_file(owl, breakage)
        assert wait_for(lambda: failed_reloads(http, "watch") > failed, timeout=30), (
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
        assert metric_value(http.get("/metrics").text, "symbolink_kb_last_reload_failed") == 1.0
        assert http.post("/v1/translate", json=LIFT).json() == before
        assert serving_digest(http) == serving

        phrase = f"hoist after {breakage}"
        valid = with_phrase(phrase)
        save_like_an_editor(owl, valid)
        assert wait_for(lambda: serving_digest(http) == sha256_hex(valid), timeout=30), (
            server.output()[-3000:]
        )
        answer = http.post("/v1/translate", json={"triples": [[phrase, "spatula"]]}).json()
        assert answer["ignored"] == [], answer
        assert answer["steps"][0]["chains"][0]["sources"][0]["action"] == "lift"
        assert metric_value(http.get("/metrics").text, "symbolink_kb_last_reload_failed") == 0.0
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
        serving = serving_digest(http)
        before = http.post("/v1/translate", json=LIFT).json()
        break_file(owl, breakage)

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
        assert serving_digest(http) == serving
        status = http.get("/readyz").json()
        assert (status["status"], status["last_reload"]["ok"]) == ("ready", False)
        assert status["last_error"]["trigger"] == "api"

        valid = with_phrase(f"hoist after reload of {breakage}")
        save_like_an_editor(owl, valid)
        fixed = http.post("/v1/kb/reload", headers=AUTH)
        assert fixed.status_code == 200, fixed.text
        assert fixed.json()["changed"] is True
        assert fixed.json()["previous_digest"] == serving
        assert serving_digest(http) == sha256_hex(valid)
