"""/healthz, /readyz, /metrics, settings, CORS and the OpenAPI document."""

from __future__ import annotations

import time

import pytest
from service_helpers import assert_problem
from symbolink.service.settings import Settings, get_settings


def test_healthz_is_ok(client):
    assert client.get("/healthz").json() == {"status": "ok"}


def test_readyz_names_the_serving_kb(client, kb):
    response = client.get("/readyz")
    assert response.status_code == 200
    status = response.json()
    assert status["status"] == "ready"
    assert status["kb"]["digest"] == kb.digest
    assert status["last_error"] is None


def test_readyz_is_503_while_loading_and_200_once_loaded(make_client, cache_dir):
    client = make_client(knowledge=None)  # the bundled ontology, loaded in the lifespan
    first = client.get("/readyz")
    assert first.status_code in (200, 503)  # the cache may make the load very quick
    if first.status_code == 503:
        assert first.json()["status"] == "loading"
        assert client.get("/healthz").status_code == 200  # alive while loading
    deadline = time.monotonic() + 60
    while client.get("/readyz").status_code != 200 and time.monotonic() < deadline:
        time.sleep(0.05)
    status = client.get("/readyz").json()
    assert status["status"] == "ready"
    assert status["last_reload"]["trigger"] == "startup"
    assert client.post("/v1/translate", json={"triples": [["lift", "spatula"]]}).status_code == 200


def test_a_failed_first_load_is_503_with_the_reason(make_client, tmp_path):
    broken = tmp_path / "broken.owl"
    broken.write_text("<rdf:RDF", encoding="utf-8")
    client = make_client(knowledge=None, ontology=broken)
    deadline = time.monotonic() + 30
    while client.get("/readyz").json()["last_error"] is None and time.monotonic() < deadline:
        time.sleep(0.05)
    response = client.get("/readyz")
    assert response.status_code == 503
    status = response.json()
    assert status["status"] == "failed"
    assert "broken.owl" in status["last_error"]["error"]
    problem = assert_problem(
        client.post("/v1/translate", json={"triples": [["lift", "spatula"]]}), 503, "kb-not-ready"
    )
    assert "broken.owl" in problem["detail"]  # the file by its name, for any client
    assert str(tmp_path) not in problem["detail"]  # not where the server keeps it
    assert "/readyz" in problem["detail"]
    assert str(broken) in status["last_error"]["error"]  # the operator's view has the path
    assert client.post("/v1/translate", json={"text": "x"}).headers["retry-after"] == "1"
    assert "symbolink_kb_loaded 0.0" in client.get("/metrics").text


def test_metrics_count_requests_per_route_template(make_client):
    client = make_client()
    client.post("/v1/translate", json={"triples": [["lift", "spatula"]]})
    client.post("/v1/translate", json={"text": "((("})
    client.post("/v1/translate", content=b"x", headers={"content-type": "text/plain"})
    client.get("/problems/syntax-error")
    client.get("/no/such/path")
    text = client.get("/metrics").text
    route = 'method="POST",route="/v1/translate"'
    assert f'symbolink_http_requests_total{{{route},status="200"}} 1.0' in text
    assert f'symbolink_http_requests_total{{{route},status="422"}} 1.0' in text
    assert f'symbolink_http_requests_total{{{route},status="415"}} 1.0' in text  # before routing
    assert 'route="/problems/{slug}"' in text  # the template, not the concrete path
    assert 'route="unmatched"' in text
    assert "/no/such/path" not in text
    assert f"symbolink_http_request_duration_seconds_count{{{route}}} 3.0" in text
    assert 'symbolink_translation_errors_total{error="syntax error"} 1.0' in text
    assert client.get("/metrics").headers["content-type"].startswith("text/plain")


def test_each_app_has_its_own_registry(make_client):
    first, second = make_client(), make_client()
    for _ in range(3):
        first.get("/healthz")
    assert 'route="/healthz",status="200"} 3.0' in first.get("/metrics").text
    assert 'route="/healthz",status="200"' not in second.get("/metrics").text


def test_cors_is_off_unless_configured(client, make_client):
    headers = {"Origin": "https://planner.example", "Access-Control-Request-Method": "POST"}
    assert "access-control-allow-origin" not in client.get("/healthz", headers=headers).headers
    configured = make_client(cors_origins=["https://planner.example"])
    preflight = configured.options("/v1/translate", headers=headers)
    assert preflight.status_code == 200
    assert preflight.headers["access-control-allow-origin"] == "https://planner.example"
    other = configured.get("/healthz", headers={"Origin": "https://evil.example"})
    assert "access-control-allow-origin" not in other.headers


def test_settings_come_from_symbolink_environment_variables(monkeypatch, tmp_path):
    monkeypatch.setenv("SYMBOLINK_MAX_BODY_BYTES", "4096")
    monkeypatch.setenv("SYMBOLINK_CORS_ORIGINS", "https://a.example, https://b.example")
    monkeypatch.setenv("SYMBOLINK_RELOAD_TOKEN", "zq-secret-97")
    monkeypatch.setenv("SYMBOLINK_ONTOLOGY", str(tmp_path / "x.owl"))
    settings = Settings()
    assert settings.max_body_bytes == 4096
    assert settings.cors_origins == ["https://a.example", "https://b.example"]
    assert settings.reload_enabled
    assert "zq-secret-97" not in repr(settings)  # a secret
    assert settings.ontology == tmp_path / "x.owl"
    monkeypatch.setenv("SYMBOLINK_CORS_ORIGINS", '["https://c.example"]')
    assert Settings().cors_origins == ["https://c.example"]


def test_get_settings_is_cached(monkeypatch):
    get_settings.cache_clear()
    try:
        monkeypatch.setenv("SYMBOLINK_MAX_STEPS", "2")
        first = get_settings()
        monkeypatch.setenv("SYMBOLINK_MAX_STEPS", "3")
        assert get_settings() is first
        assert first.max_steps == 2
    finally:
        get_settings.cache_clear()


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("SYMBOLINK_MAX_BODY_BYTES", "12"),
        ("SYMBOLINK_WATCH_INTERVAL", "0"),
        ("SYMBOLINK_MAX_STEPS", "x"),
    ],
)
def test_invalid_settings_are_refused(monkeypatch, name, value):
    from pydantic import ValidationError

    monkeypatch.setenv(name, value)
    with pytest.raises(ValidationError):
        Settings()


def test_the_openapi_document_has_every_endpoint_with_examples_and_problems(client):
    doc = client.get("/openapi.json").json()
    paths = doc["paths"]
    for path in (
        "/v1/translate",
        "/v1/check",
        "/v1/execute",
        "/v1/kb",
        "/v1/kb/actions",
        "/v1/kb/objects",
        "/v1/kb/synonyms",
        "/v1/kb/reload",
        "/healthz",
        "/readyz",
        "/metrics",
    ):
        assert path in paths, path
    translate = paths["/v1/translate"]["post"]
    assert "application/problem+json" in translate["responses"]["422"]["content"]
    schemas = doc["components"]["schemas"]
    assert schemas["TranslateRequest"]["examples"][0]["text"].startswith("(perform")
    assert "examples" in schemas["CheckRequest"]
    assert "examples" in schemas["TranslationOut"]
    assert "401" in paths["/v1/kb/reload"]["post"]["responses"]
    # Error answers are documented as what they are: problem documents, nothing else.
    problem = {"$ref": "#/components/schemas/ProblemOut"}
    assert translate["responses"]["422"]["content"] == {
        "application/problem+json": {"schema": problem}
    }
    assert set(schemas["ProblemOut"]["required"]) >= {"type", "title", "status", "detail"}
    assert "HTTPValidationError" not in schemas  # FastAPI's 422 shape is never sent
    one_type = paths["/problems/{slug}"]["get"]["responses"]
    assert set(one_type) == {"200", "404"}
    assert "304" in paths["/v1/kb/actions"]["get"]["responses"]
    assert schemas["ProblemOut"]["examples"]


def _rounded(value):
    if isinstance(value, float):
        return round(value, 9)
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    return value


def test_the_documented_examples_are_what_the_service_answers(client):
    """The OpenAPI examples are real answers (lift: 0.2 m + the spatula's half height)."""
    from symbolink.service import examples

    translated = client.post("/v1/translate", json=examples.TRANSLATE_REQUESTS[2]).json()
    assert _rounded(translated) == _rounded(examples.TRANSLATION)
    checked = client.post("/v1/check", json=examples.CHECK_REQUESTS[0]).json()
    assert checked == examples.CHECK_ANSWER
    for request in examples.TRANSLATE_REQUESTS:
        assert client.post("/v1/translate", json=request).status_code == 200
    response = client.post("/v1/execute", json=examples.EXECUTE_REQUESTS[0])
    assert response.status_code == 200
    assert set(response.json()["report"]) >= set(examples.EXECUTE_ANSWER["report"])
