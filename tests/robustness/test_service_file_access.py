"""No request makes the service read a file it names, except URDFs inside the robots folder:
every ``open`` during the request is recorded with an audit hook, and Pinocchio's URDF reader
(C++, invisible to the hook) is spied on.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from robot_folders import robots_folder
from service_fixtures import (
    AUTH,
    chain_body,
    client_for,
    small_settings,
)
from symbolink.kb import bundled_ontology_path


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
    robots, outside = robots_folder(root)
    (outside / "secret.owl").write_bytes(bundled_ontology_path().read_bytes())
    (outside / "secret.json").write_text('{"name": "secret scene"}')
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
    chain = chain_body()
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
