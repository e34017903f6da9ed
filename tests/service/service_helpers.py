"""Helpers of the service tests, imported as ``from service_helpers import ...``.

A regular module with a name of its own (not ``conftest``): pytest puts this folder on
``sys.path`` for the test files in it, and no other test folder has a module of this name.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import rdflib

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
