"""Helpers of the service robustness tests: apps with small limits, problem checks, real servers.

Not a conftest: the test files import what they need (``from service_fixtures import ...``), so
nothing here clashes with fixtures of other test folders. Everything stays on 127.0.0.1 and every
wait is bounded.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import httpx
import rdflib
from symbolink.controller.scene_file import bundled_scene_path
from symbolink.kb import KnowledgeBase, bundled_ontology_path, load_knowledge
from symbolink.service.app import create_app
from symbolink.service.local_server import free_port, stop_server
from symbolink.service.local_server import start_server as start_local_server
from symbolink.service.settings import Settings

with warnings.catch_warnings():  # starlette's note about httpx2; the client works the same
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient

ROOT = Path(__file__).resolve().parents[2]
PROBLEM_JSON = "application/problem+json"
TOKEN = "robustness-reload-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")

#: Limits that keep every execution to a few dozen control cycles: ≤ 0.5 s simulated per step at
#: dt ≥ 0.01 s (≤ 50 cycles), ≤ 2 s per request, ≤ 8 rank-test samples.
SMALL_LIMITS: dict[str, Any] = {
    "max_step_timeout": 0.5,
    "max_sim_time": 2.0,
    "min_dt": 0.01,
    "max_rank_samples": 8,
    "max_steps": 4,
}


@lru_cache(maxsize=1)
def shared_kb() -> KnowledgeBase:
    """The bundled ontology, loaded once per test process (the suite's temporary cache)."""
    return load_knowledge()


def small_settings(**overrides: Any) -> Settings:
    """Settings with :data:`SMALL_LIMITS` and a reload token, updated by ``overrides``."""
    return Settings(**{**SMALL_LIMITS, "reload_token": TOKEN, **overrides})


@contextlib.contextmanager
def client_for(
    settings: Settings,
    *,
    knowledge: KnowledgeBase | None = None,
    serve_shared: bool = True,
    raise_server_exceptions: bool = False,
) -> Iterator[TestClient]:
    """A test client of ``create_app(settings)``, serving ``knowledge`` (default: the shared KB;
    ``serve_shared=False`` lets the app load ``settings.ontology`` itself)."""
    if knowledge is None and serve_shared:
        knowledge = shared_kb()
    app = create_app(settings, knowledge=knowledge)
    with TestClient(app, raise_server_exceptions=raise_server_exceptions) as client:
        yield client


def bundled_scene_document() -> dict[str, Any]:
    """The bundled scene file as a JSON document (an inline scene of a request)."""
    return json.loads(bundled_scene_path().read_text())


def chain_body(tool: str = "spatula", obj: str = "pancake", **extra: Any) -> dict[str, Any]:
    """A cylindrical chain of a ``/v1/check`` body: only the distance constrained."""
    return {
        "linkage": "cylindrical",
        "tool": tool,
        "object": obj,
        "positions": [[None, None]] * 6,
        "weights": [0, 0, 1, 0, 0, 0],
        **extra,
    }


def assert_problem(response: Any, status: int, slug: str | None = None) -> dict[str, Any]:
    """``response`` is an RFC 9457 problem of ``status`` (type ``/problems/<slug>``), without a
    traceback; returns its body."""
    assert response.status_code == status, (response.status_code, response.text[:2000])
    assert response.headers["content-type"].startswith(PROBLEM_JSON), response.headers
    body = response.json()
    for member in ("type", "title", "status", "detail", "instance"):
        assert member in body, body
    assert body["status"] == status
    assert isinstance(body["detail"], str) and body["detail"].strip()
    if slug is not None:
        assert body["type"] == f"/problems/{slug}", body
    assert "Traceback" not in response.text
    assert 'File "' not in response.text
    return body


def wait_for(predicate: Callable[[], bool], timeout: float = 30.0, every: float = 0.05) -> bool:
    """Poll ``predicate`` until it is true (True) or ``timeout`` [s] passed (False)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(every)
    return False


# -- ontology files ------------------------------------------------------------------------------
def copy_bundled_ontology(target: Path) -> Path:
    """A private copy of the bundled ontology at ``target``."""
    shutil.copyfile(bundled_ontology_path(), target)
    return target


def edited_ontology(edit: Callable[[rdflib.Graph], None]) -> bytes:
    """The bundled ontology with ``edit(graph)`` applied, as RDF/XML bytes."""
    graph = rdflib.Graph()
    graph.parse(bundled_ontology_path(), format="xml")
    edit(graph)
    return graph.serialize(format="xml").encode()


def with_phrase(phrase: str) -> bytes:
    """A valid variant of the bundled ontology: ``phrase`` is one more move phrase of ``lift``."""

    def add(graph: rdflib.Graph) -> None:
        graph.add((SL.lift, SL.movePhrase, rdflib.Literal(phrase, datatype=rdflib.XSD.string)))

    return edited_ontology(add)


def truncated() -> bytes:
    data = bundled_ontology_path().read_bytes()
    return data[: len(data) // 2]


def not_xml() -> bytes:
    return b"this is not RDF/XML at all {"


def inconsistent() -> bytes:
    """'lift' made an Axis too; Action and Axis are disjoint, so no model exists."""
    return edited_ontology(lambda g: g.add((SL.lift, rdflib.RDF.type, SL.Axis)))


BROKEN: dict[str, Callable[[], bytes]] = {
    "truncated": truncated,
    "not-xml": not_xml,
    "inconsistent": inconsistent,
}

#: Words the refusal of each broken file must contain.
BROKEN_WORDS = {
    "truncated": "cannot load ontology",
    "not-xml": "cannot load ontology",
    "inconsistent": "inconsistent",
}


def save_like_an_editor(path: Path, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path`` and rename it over ``path``."""
    temporary = path.with_name(f".{path.name}.saving")
    temporary.write_bytes(data)
    os.replace(temporary, path)


# -- real servers --------------------------------------------------------------------------------
@dataclass
class Server:
    """``symbolink serve`` in a subprocess on a free loopback port; output goes to ``log``."""

    process: subprocess.Popen
    base: str
    log: Path
    env: dict[str, str] = field(repr=False)
    args: tuple[str, ...] = ()

    @property
    def pid(self) -> int:
        return self.process.pid

    def client(self, timeout: float = 30.0) -> httpx.Client:
        return httpx.Client(base_url=self.base, timeout=timeout)

    def output(self) -> str:
        return self.log.read_text(errors="replace") if self.log.exists() else ""

    def wait_listening(self, timeout: float = 60.0) -> None:
        """Until ``/healthz`` answers 200 (the KB may still be loading)."""
        self._wait(lambda response: response.status_code == 200, "/healthz", timeout)

    def wait_ready(self, timeout: float = 90.0) -> None:
        """Until ``/readyz`` answers 200."""
        self._wait(lambda response: response.status_code == 200, "/readyz", timeout)

    def wait_settled(self, timeout: float = 90.0) -> httpx.Response:
        """Until ``/readyz`` reports a finished first load (ready or failed); its last answer."""
        answers: list[httpx.Response] = []

        def settled(response: httpx.Response) -> bool:
            answers.append(response)
            return response.json().get("status") in ("ready", "failed")

        self._wait(settled, "/readyz", timeout)
        return answers[-1]

    def _wait(self, done: Callable[[httpx.Response], bool], path: str, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise AssertionError(
                    f"the server exited with {self.process.returncode}:\n{self.output()[-4000:]}"
                )
            try:
                if done(httpx.get(f"{self.base}{path}", timeout=2.0)):
                    return
            except httpx.TransportError:
                pass
            time.sleep(0.05)
        raise AssertionError(f"{self.base}{path} not as expected within {timeout} s")

    def stop(self, timeout: float = 15.0) -> int:
        """SIGINT, then SIGKILL after ``timeout`` [s]; the exit code."""
        return stop_server(self.process, timeout)

    def kill(self) -> None:
        """SIGKILL now (no clean-up in the server) and reap it."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGKILL)
        self.process.wait(timeout=10)


def start_server(
    log_dir: Path,
    *args: str,
    env: dict[str, str] | None = None,
    port: int | None = None,
    name: str = "server",
) -> Server:
    """Start ``symbolink serve --port <free> --log-level warning *args`` (not yet ready)."""
    port = port if port is not None else free_port()
    environment = {**os.environ, "SYMBOLINK_RELOAD_TOKEN": TOKEN, **(env or {})}
    log = log_dir / f"{name}-{port}.log"
    with log.open("wb") as output:
        process = start_local_server(port, *args, env=environment, output=output, cwd=ROOT)
    return Server(process, f"http://127.0.0.1:{port}", log, environment, tuple(args))


def restart(server: Server, log_dir: Path, name: str = "restarted") -> Server:
    """A new server with the same arguments and environment, on the same port."""
    port = int(server.base.rsplit(":", 1)[1])
    return start_server(log_dir, *server.args, env=server.env, port=port, name=name)
