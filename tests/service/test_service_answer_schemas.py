"""Every route's answer validates against the schema its OpenAPI operation declares, and those
schemas are structured: the models that declare them are the ones that write the answers
(service/answers.py), so a drift between the two fails here."""

from __future__ import annotations

import warnings
from typing import Any

import jsonschema
import pytest
from service_helpers import TOKEN
from symbolink.service import examples
from symbolink.service.app import create_app
from symbolink.service.settings import Settings

with warnings.catch_warnings():  # starlette's note about httpx2; the client works the same
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient

LIFT = {"triples": [["lift", "spatula"]], "options": {"step_timeout": 2.0, "record_every": 0.5}}
CONFLICT = (
    "(plan c (constraint a ('move under', 'spatula', 'pancake'))"
    " (constraint b ('move over', 'spatula', 'pancake')) (step s a b))"
)
#: (method, path as in the document, path to request, JSON body or None, headers)
REQUESTS: list[tuple[str, str, str, Any, dict[str, str]]] = [
    ("post", "/v1/translate", "/v1/translate", {"text": examples.PANCAKE_PLAN}, {}),
    ("post", "/v1/translate", "/v1/translate", {"text": CONFLICT}, {}),
    ("post", "/v1/translate", "/v1/translate", {"triples": [["dance"], ["lift", "spatula"]]}, {}),
    ("post", "/v1/translate", "/v1/translate", {"text": "(perform (an action"}, {}),
    ("post", "/v1/check", "/v1/check", examples.CHECK_REQUESTS[0], {}),
    ("post", "/v1/execute", "/v1/execute", LIFT, {}),
    ("get", "/v1/kb", "/v1/kb", None, {}),
    ("get", "/v1/kb/actions", "/v1/kb/actions", None, {}),
    ("get", "/v1/kb/objects", "/v1/kb/objects", None, {}),
    ("get", "/v1/kb/synonyms", "/v1/kb/synonyms", None, {}),
    ("get", "/v1/kb/axes", "/v1/kb/axes", None, {}),
    ("post", "/v1/kb/reload", "/v1/kb/reload", None, {"Authorization": f"Bearer {TOKEN}"}),
    ("post", "/v1/kb/reload", "/v1/kb/reload", None, {"Authorization": "Bearer wrong"}),
    ("get", "/healthz", "/healthz", None, {}),
    ("get", "/readyz", "/readyz", None, {}),
    ("get", "/problems", "/problems", None, {}),
    ("get", "/problems/{slug}", "/problems/syntax-error", None, {}),
    ("get", "/problems/{slug}", "/problems/no-such-type", None, {}),
    ("get", "/v1/scene", "/v1/scene", None, {}),
    ("post", "/v1/scene/poses", "/v1/scene/poses", {"q": [[0.0] * 7, [0.1] * 7]}, {}),
    (
        "post",
        "/v1/instances",
        "/v1/instances",
        {"text": examples.PANCAKE_PLAN, "step": "lift", "without": "co", "n": 2},
        {},
    ),
]
#: Operations whose answers are not JSON documents, with the reason.
NOT_JSON = {
    ("get", "/metrics"): "the Prometheus text format",
    ("get", "/studio"): "an HTML page",
    ("get", "/studio/assets/{name}"): "static files of the page",
}
#: Free-form objects that are free-form by nature, with the reason.
FREE_FORM = {
    "LoadAttemptOut.details": "a failed load's error details; their members depend on the error",
}


@pytest.fixture(scope="module")
def answered(kb, cache_dir) -> tuple[dict[str, Any], list[tuple[str, str, int, str, Any]]]:
    """The OpenAPI document and, for each request, (method, path, status, media type, body)."""
    app = create_app(Settings(cache_dir=cache_dir, reload_token=TOKEN), knowledge=kb)
    with TestClient(app) as client:
        doc = client.get("/openapi.json").json()
        answers = []
        for method, path, url, body, headers in REQUESTS:
            response = client.request(method, url, json=body, headers=headers)
            media = response.headers["content-type"].split(";")[0]
            answers.append((method, path, response.status_code, media, response.json()))
    return doc, answers


def declared_schema(doc: dict[str, Any], method: str, path: str, status: int, media: str) -> Any:
    responses = doc["paths"][path][method]["responses"]
    assert str(status) in responses, f"{method.upper()} {path} answered {status}, undeclared"
    content = responses[str(status)].get("content", {})
    assert media in content, f"{method.upper()} {path} {status}: {media} is not declared"
    return {**content[media]["schema"], "components": doc["components"]}


def test_every_answer_validates_against_its_declared_schema(answered):
    doc, answers = answered
    for method, path, status, media, body in answers:
        schema = declared_schema(doc, method, path, status, media)
        try:
            jsonschema.Draft202012Validator(schema).validate(body)
        except jsonschema.ValidationError as error:
            where = "/".join(str(p) for p in error.absolute_path)
            pytest.fail(f"{method.upper()} {path} ({status}) at {where}: {error.message}")
    statuses = {(m, p): s for m, p, s, _, _ in answers}
    assert statuses[("post", "/v1/execute")] == 200  # the report itself was validated


def test_every_operation_is_exercised(answered):
    doc, answers = answered
    asked = {(method, path) for method, path, *_ in answers}
    for path, operations in doc["paths"].items():
        for method in operations:
            if (method, path) not in NOT_JSON:
                assert (method, path) in asked, f"{method.upper()} {path} has no answer checked"


def test_the_documents_answer_examples_validate_against_their_schemas(answered):
    """The examples Swagger UI shows for answers (TranslationOut, CheckOut, ExecuteOut, ...)."""
    doc, _ = answered
    documented = {
        name: schema["examples"]
        for name, schema in doc["components"]["schemas"].items()
        if name.endswith("Out") and "examples" in schema
    }
    assert {"TranslationOut", "CheckOut", "ExecuteOut", "ProblemOut"} <= set(documented)
    for name, examples_of_schema in documented.items():
        schema = {"$ref": f"#/components/schemas/{name}", "components": doc["components"]}
        for example in examples_of_schema:
            jsonschema.Draft202012Validator(schema).validate(example)


def test_a_drifted_answer_is_caught(answered):
    """The check can fail: an answer with a member its schema does not declare is refused."""
    doc, answers = answered
    method, path, status, media, body = answers[0]
    drifted = {**body, "steps": [{**body["steps"][0], "surprise": 1}]}
    schema = declared_schema(doc, method, path, status, media)
    with pytest.raises(jsonschema.ValidationError, match="surprise"):
        jsonschema.Draft202012Validator(schema).validate(drifted)


def free_form_members(doc: dict[str, Any]) -> list[str]:
    """``Model.member`` (or ``Model``) of every answer schema that is an object without declared
    members, or a schema that admits anything."""
    found = []

    def visit(schema: Any, where: str) -> None:
        if not isinstance(schema, dict):
            return
        if schema == {} or schema is True:
            found.append(where)
            return
        if schema.get("type") == "object" and "properties" not in schema:
            extra = schema.get("additionalProperties", True)
            if extra is True or extra == {}:
                found.append(where)
            else:
                visit(extra, where)
        for key in ("anyOf", "oneOf", "allOf", "prefixItems"):
            for item in schema.get(key, []):
                visit(item, where)
        if "items" in schema:
            visit(schema["items"], where)
        for name, member in schema.get("properties", {}).items():
            visit(member, f"{where}.{name}")

    answer_models = set()
    for operations in doc["paths"].values():
        for operation in operations.values():
            for response in operation["responses"].values():
                schema = response.get("content", {}).get("application/json", {}).get("schema")
                text = repr(schema)
                answer_models.update(
                    part.split("'")[0] for part in text.split("#/components/schemas/")[1:]
                )
    pending = sorted(answer_models)
    seen = set()
    while pending:
        name = pending.pop()
        if name in seen:
            continue
        seen.add(name)
        schema = doc["components"]["schemas"][name]
        visit(schema, name)
        pending.extend(
            part.split("'")[0] for part in repr(schema).split("#/components/schemas/")[1:]
        )
    return found


def test_answer_schemas_have_no_free_form_objects(answered):
    doc, _ = answered
    assert sorted(set(free_form_members(doc)) - set(FREE_FORM)) == []


def test_the_free_form_check_can_fail():
    doc = {
        "paths": {
            "/x": {
                "get": {
                    "responses": {
                        "200": {
                            "content": {
                                "application/json": {
                                    "schema": {"$ref": "#/components/schemas/XOut"}
                                }
                            }
                        }
                    }
                }
            }
        },
        "components": {
            "schemas": {
                "XOut": {
                    "type": "object",
                    "properties": {
                        "report": {"type": "object", "additionalProperties": True},
                        "shape": {},
                        "sizes": {"type": "object", "additionalProperties": {"type": "number"}},
                    },
                }
            }
        },
    }
    assert free_form_members(doc) == ["XOut.report", "XOut.shape"]
