"""Helpers of the service tests, imported as ``from service_helpers import ...``.

A regular module with a name of its own (not ``conftest``): pytest puts this folder on
``sys.path`` for the test files in it, and no other test folder has a module of this name.
"""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import httpx
import rdflib
from symbolink.service.routers import translate as translate_route

SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")
PROBLEM_JSON = "application/problem+json"
TOKEN = "s3cret-token-for-tests"


def edit_owl(path: Path, edit: Callable[[rdflib.Graph], None]) -> Path:
    """Apply ``edit(graph)`` to the RDF/XML file at ``path`` with rdflib; save as RDF/XML."""
    graph = rdflib.Graph()
    graph.parse(path, format="xml")
    edit(graph)
    graph.serialize(destination=path, format="xml")
    return path


def assert_problem(response: Any, status: int, slug: str | None = None) -> dict[str, Any]:
    """The response is an RFC 9457 problem of ``status`` (and type ``/problems/<slug>``)."""
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith(PROBLEM_JSON), response.headers
    body = response.json()
    for member in ("type", "title", "status", "detail", "instance"):
        assert member in body, body
    assert body["status"] == status
    assert body["detail"]
    if slug is not None:
        assert body["type"] == f"/problems/{slug}", body
    assert "Traceback" not in response.text
    return body


def lines(n: int, line: str = "('lift', 'spatula')") -> str:
    """``n`` copies of the triple ``line``, one per line (plan text)."""
    return "\n".join([line] * n)


def blocked_translate(monkeypatch) -> tuple[threading.Event, threading.Event]:
    """Make translations wait in their worker thread until ``release`` is set."""
    entered, release = threading.Event(), threading.Event()
    real = translate_route.translate

    def slow(*args: Any) -> Any:
        entered.set()
        release.wait(timeout=30)
        return real(*args)

    monkeypatch.setattr(translate_route, "translate", slow)
    return entered, release


def scenario(app, steps: Callable[[httpx.AsyncClient, Any], Any]) -> Any:
    async def run() -> Any:
        transport = httpx.ASGITransport(app=app)
        async with (
            app.router.lifespan_context(app),
            httpx.AsyncClient(transport=transport, base_url="http://test") as http,
        ):
            return await steps(http, app.state.services)

    return asyncio.run(run())


async def until(condition: Callable[[], bool]) -> None:
    for _ in range(3000):  # a bound on the loop, not a clock: each turn yields to the server
        if condition():
            return
        await asyncio.sleep(0.01)
    raise AssertionError("the condition never held")
