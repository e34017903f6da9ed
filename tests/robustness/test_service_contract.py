"""The service keeps its own OpenAPI contract (schemathesis, in-process over ASGI).

Every operation of ``/openapi.json`` gets generated requests, valid and invalid (at most
:data:`EXAMPLES` per operation): no answer is a 5xx, every status code is documented, every
answer has the documented content type and matches the documented schema, invalid requests are
refused, the reload endpoint does not ignore its bearer token, undocumented methods are 405.
Generated bodies rarely get past validation, so valid bodies built from the knowledge base
(triples of its actions and objects, /v1/translate answers sent back to /v1/check, small
executions, a reload with the token) are checked against the same schema too. The executions
use :data:`~service_fixtures.SMALL_LIMITS` so examples stay fast. ``scripts/api_contract.py``
runs the same checks with more examples.
"""

from __future__ import annotations

import os
from typing import Any

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    ignored_auth,
    negative_data_rejection,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
    unsupported_method,
)
from service_fixtures import AUTH, PROBLEM_JSON, shared_kb, small_settings
from symbolink.service.app import create_app

#: Generated requests per operation in CI; scripts/api_contract.py sets more through the
#: environment variable.
EXAMPLES = int(os.environ.get("SYMBOLINK_CONTRACT_EXAMPLES", "50"))


def problem_documents(ctx: Any, response: Any, case: Any) -> bool | None:
    """Every error answer (except /readyz's status document) is an RFC 9457 problem whose
    ``status`` is the HTTP status: the document's problem+json entries carry no schema that
    schemathesis could check this with."""
    if response.status_code < 400 or case.operation.path == "/readyz":
        return None
    content_type = response.headers.get("content-type", [""])[0]
    assert content_type.startswith(PROBLEM_JSON), f"error answer of type {content_type!r}"
    body = response.json()
    missing = [m for m in ("type", "title", "status", "detail", "instance") if m not in body]
    assert not missing, f"problem document without {missing}: {body}"
    assert body["status"] == response.status_code, body
    assert isinstance(body["detail"], str) and body["detail"], body
    # A Python traceback's own first line: the bare word may be the client's (hypothesis draws
    # this module's string constants, and a 404 echoes the path, e.g. `/problems/Traceback`).
    assert "Traceback (most recent call last)" not in response.text, response.text
    return True


CHECKS = [
    problem_documents,
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_schema_conformance,
    response_headers_conformance,
    negative_data_rejection,
    ignored_auth,
    unsupported_method,
]

SETTINGS = small_settings()
#: The document is the app's own; building an app loads nothing (the KB comes with the fixture).
DOCUMENT = create_app(SETTINGS).openapi()


class LateApp:
    """An ASGI app forwarding to ``target``, set by the fixture: schemathesis gets an app at
    collection time (its checks re-send requests through it) while the KB loads only when the
    tests run."""

    target: Any = None

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        assert self.target is not None, "the `app` fixture sets the target"
        await self.target(scope, receive, send)


LATE = LateApp()
#: schemathesis' own list of rejections of schema-violating data, plus 413: a generated body
#: can exceed SYMBOLINK_MAX_BODY_BYTES (256 KiB), and refusing it unread is a rejection too.
REJECTIONS = ["400", "401", "403", "404", "405", "406", "409", "413", "415", "422", "428", "429"]
CONFIG = schemathesis.Config.from_dict(
    {"checks": {"negative_data_rejection": {"expected-statuses": [*REJECTIONS, "5xx"]}}}
)
schema = schemathesis.openapi.from_dict(DOCUMENT, config=CONFIG)
schema.app = LATE


@pytest.fixture(scope="module")
def app():
    """The app of the document, serving the bundled KB, with small execution limits."""
    if LATE.target is None:
        LATE.target = create_app(SETTINGS, knowledge=shared_kb())
    return LATE


def _headers(case: Any) -> dict[str, str] | None:
    # Half the reload requests carry the right token, so the 200 answer is checked as well.
    if case.operation.path == "/v1/kb/reload" and case.headers is None:
        return AUTH
    return None


@schema.parametrize()
@settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=list(HealthCheck),
)
def test_every_operation_keeps_its_documented_contract(case, app):
    case.call_and_validate(checks=CHECKS, headers=_headers(case))


# -- valid requests the generator rarely builds ------------------------------------------------
def _operation(method: str, path: str):
    return schema[path][method]


def _call(app, method: str, path: str, **case: Any):
    made = _operation(method, path).Case(**case)
    assert app is LATE
    return made.call_and_validate(checks=CHECKS)


TOOLS = ["spatula", "spatula.blade", None]


@st.composite
def triples(draw) -> list[list[str | None]]:
    """Triples of the KB's phrases, tools and objects (some without tool or object)."""
    kb = shared_kb()
    count = draw(st.integers(1, 3))
    out: list[list[str | None]] = []
    for _ in range(count):
        action = draw(st.sampled_from(sorted(kb.phrases)))
        tool = draw(st.sampled_from(TOOLS))
        obj = draw(st.sampled_from([*sorted(kb.objects), None]))
        out.append([action, tool, obj][: draw(st.integers(1, 3))])
    return out


@given(plan=triples())
@settings(max_examples=40, deadline=None, database=None, suppress_health_check=list(HealthCheck))
def test_translations_of_valid_triples_match_the_schema_and_check_back(app, plan):
    body = {"triples": plan, "context": {"tool_in_hand": "spatula"}}
    response = _call(app, "POST", "/v1/translate", body=body, media_type="application/json")
    assert response.status_code == 200, response.text
    answer = response.json()
    steps = [step for step in answer["steps"] if step["chains"]]
    if not steps:
        assert answer["ignored"], answer  # nothing translated: each instruction says why
        return
    back = _call(
        app,
        "POST",
        "/v1/check",
        body={**answer, "steps": steps, "samples": 4},
        media_type="application/json",
    )
    assert back.status_code == 200, back.text
    # Eq. 6 again on the translation's own chains: the verdict must be the same.
    assert [s["compatible"] for s in back.json()["steps"]] == [s["compatible"] for s in steps]


def test_a_rank_test_answer_matches_the_schema(app):
    translated = _call(
        app,
        "POST",
        "/v1/translate",
        body={"triples": [["point towards", "spatula", "oven"], ["keep horizontal", "spatula"]]},
        media_type="application/json",
    ).json()
    response = _call(
        app,
        "POST",
        "/v1/check",
        body={**translated, "rank_test": True, "samples": 4},
        media_type="application/json",
    )
    answer = response.json()
    assert answer["robot"] and answer["scene"]
    assert answer["steps"][0]["rank_tests"], answer


@pytest.mark.parametrize(
    "body",
    [
        {"triples": [["lift", "spatula"]], "options": {"step_timeout": 0.2, "dt": 0.01}},
        {
            "text": "(perform (an action (type push) (object (an object-part (part-of spatula) "
            "(type blade))) (destination ?loc = (a location (under pancake)))))",
            "options": {"step_timeout": 0.3, "dt": 0.01, "record_every": 0.1, "rank_samples": 2},
        },
        {"triples": [["dance", "spatula"]], "options": {"step_timeout": 0.1}},
    ],
    ids=["lift", "designator-with-trajectory", "nothing-to-execute"],
)
def test_execution_reports_match_the_schema(app, body):
    response = _call(app, "POST", "/v1/execute", body=body, media_type="application/json")
    assert response.status_code == 200, response.text
    assert response.json()["report"]["steps"]


def test_a_reload_with_the_token_matches_the_schema(app):
    response = _call(app, "POST", "/v1/kb/reload", headers=AUTH)
    assert response.status_code == 200, response.text
    assert response.json()["digest"] == shared_kb().digest


@pytest.mark.parametrize("path", ["/v1/kb/actions", "/v1/kb/objects", "/v1/kb/synonyms"])
def test_the_not_modified_answer_of_a_listing_is_documented(app, path):
    """docs/service.md: `If-None-Match` with the ETag answers 304; the document must say so."""
    first = _call(app, "GET", path)
    (etag,) = first.headers["etag"]
    response = _call(app, "GET", path, headers={"If-None-Match": etag})
    assert response.status_code == 304


def test_an_unknown_problem_type_is_a_documented_404(app):
    response = _call(app, "GET", "/problems/{slug}", path_parameters={"slug": "no-such-problem"})
    assert response.status_code == 404
    (content_type,) = response.headers["content-type"]  # schemathesis: a list per header
    assert content_type.startswith(PROBLEM_JSON)


def test_every_documented_client_error_is_a_problem_document():
    """4xx answers are RFC 9457 documents: the document must describe them as such."""
    wrong: list[str] = []
    for path, operations in DOCUMENT["paths"].items():
        for method, operation in operations.items():
            for status, response in operation["responses"].items():
                if not status.startswith("4"):
                    continue
                content = response.get("content", {})
                described = content.get(PROBLEM_JSON, {}).get("schema")
                if not described or set(content) - {PROBLEM_JSON}:
                    wrong.append(f"{method.upper()} {path} {status}: {sorted(content)}")
    assert not wrong, "documented 4xx answers that are not application/problem+json:\n" + (
        "\n".join(wrong)
    )
