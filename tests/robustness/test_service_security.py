"""Security of the service: the reload token and CORS.

* The reload token is compared with ``secrets.compare_digest`` (spied on), wrong, missing, empty
  and misplaced tokens are refused without reloading, and reload is off without a token.
* CORS headers appear only for configured origins.

Files named by requests: ``test_service_file_access.py``; error bodies:
``test_service_error_bodies.py``.
"""

from __future__ import annotations

import hmac
import secrets
from collections.abc import Iterator
from typing import Any

import pytest
from service_fixtures import (
    AUTH,
    TOKEN,
    assert_problem,
    client_for,
    small_settings,
)

# -- the reload token ----------------------------------------------------------------------------


@pytest.fixture
def compare_spy(monkeypatch) -> list[tuple[bytes, bytes]]:
    """Every constant-time comparison made (``secrets`` and ``hmac`` are one function)."""
    calls: list[tuple[Any, Any]] = []
    real = hmac.compare_digest

    def spy(a: Any, b: Any) -> bool:
        calls.append((a, b))
        return real(a, b)

    monkeypatch.setattr(secrets, "compare_digest", spy)
    monkeypatch.setattr(hmac, "compare_digest", spy)
    return calls


@pytest.fixture(scope="module")
def token_client() -> Iterator[Any]:
    with client_for(small_settings()) as client:
        yield client


def _as_bytes(value: Any) -> bytes:
    return value.encode() if isinstance(value, str) else bytes(value)


def test_the_token_is_compared_in_constant_time(token_client, compare_spy):
    wrong = token_client.post("/v1/kb/reload", headers={"Authorization": "Bearer not-it"})
    assert_problem(wrong, 403, "invalid-credentials")
    assert [tuple(map(_as_bytes, c)) for c in compare_spy] == [(b"not-it", TOKEN.encode())]
    compare_spy.clear()
    right = token_client.post("/v1/kb/reload", headers=AUTH)
    assert right.status_code == 200, right.text
    assert [tuple(map(_as_bytes, c)) for c in compare_spy] == [(TOKEN.encode(),) * 2]


def _reload_attempts(client: Any) -> Any:
    return client.get("/readyz").json()["last_reload"]


@pytest.mark.parametrize(
    ("headers", "status", "slug"),
    [
        ({}, 401, "missing-credentials"),
        ({"Authorization": ""}, 401, "missing-credentials"),
        ({"Authorization": "Bearer"}, 401, "missing-credentials"),
        ({"Authorization": "Bearer "}, 401, "missing-credentials"),
        ({"Authorization": f"Basic {TOKEN}"}, 401, "missing-credentials"),
        ({"Authorization": TOKEN}, 401, "missing-credentials"),
        ({"Authorization": "Bearer wrong"}, 403, "invalid-credentials"),
        ({"Authorization": f"Bearer {TOKEN}x"}, 403, "invalid-credentials"),
        ({"Authorization": f"Bearer {TOKEN[:-1]}"}, 403, "invalid-credentials"),
        ({"Authorization": f"Bearer {TOKEN.upper()}"}, 403, "invalid-credentials"),
        ({"Authorization": f"Bearer {TOKEN} {TOKEN}"}, 403, "invalid-credentials"),
        ({"X-Reload-Token": TOKEN}, 401, "missing-credentials"),
        ({"Cookie": f"token={TOKEN}"}, 401, "missing-credentials"),
    ],
    ids=[
        "none",
        "empty-header",
        "bearer-no-token",
        "bearer-blank",
        "basic-scheme",
        "no-scheme",
        "wrong",
        "suffix",
        "prefix",
        "case",
        "twice",
        "other-header",
        "cookie",
    ],
)
def test_wrong_missing_and_empty_tokens_are_refused_without_reloading(
    token_client, headers, status, slug
):
    before = _reload_attempts(token_client)
    response = token_client.post("/v1/kb/reload", headers=headers)
    problem = assert_problem(response, status, slug)
    if status == 401:
        assert response.headers["www-authenticate"].startswith("Bearer")
    assert TOKEN not in response.text  # never echoed
    assert problem["instance"] == "/v1/kb/reload"
    assert _reload_attempts(token_client) == before  # nothing was loaded


def test_a_token_in_the_query_string_is_not_accepted(token_client):
    before = _reload_attempts(token_client)
    response = token_client.post(f"/v1/kb/reload?token={TOKEN}&access_token={TOKEN}")
    assert_problem(response, 401, "missing-credentials")
    assert _reload_attempts(token_client) == before


@pytest.mark.parametrize("configured", [None, ""], ids=["unset", "empty"])
def test_reload_is_disabled_without_a_configured_token(configured, compare_spy):
    with client_for(small_settings(reload_token=configured)) as client:
        before = _reload_attempts(client)
        for headers in ({}, {"Authorization": "Bearer "}, {"Authorization": "Bearer anything"}):
            problem = assert_problem(
                client.post("/v1/kb/reload", headers=headers), 403, "reload-disabled"
            )
            assert "SYMBOLINK_RELOAD_TOKEN" in problem["detail"]
        assert _reload_attempts(client) == before
    assert compare_spy == []  # no token to compare with


# -- CORS ----------------------------------------------------------------------------------------
ALLOWED = "https://planner.example"
OTHER = "https://evil.example"


def _preflight(client: Any, origin: str) -> Any:
    return client.options(
        "/v1/translate",
        headers={
            "Origin": origin,
            "Access-Control-Request-Method": "POST",
            "Access-Control-Request-Headers": "content-type",
        },
    )


def _cors_headers(response: Any) -> dict[str, str]:
    return {k: v for k, v in response.headers.items() if k.lower().startswith("access-control-")}


def test_no_cors_headers_unless_configured():
    with client_for(small_settings()) as client:
        for origin in (ALLOWED, OTHER, "null"):
            assert _cors_headers(_preflight(client, origin)) == {}
            answer = client.post(
                "/v1/translate", json={"triples": [["lift", "spatula"]]}, headers={"Origin": origin}
            )
            assert answer.status_code == 200
            assert _cors_headers(answer) == {}


@pytest.fixture(scope="module")
def cors_client() -> Iterator[Any]:
    with client_for(small_settings(cors_origins=[ALLOWED])) as client:
        yield client


def test_a_configured_origin_gets_cors_headers(cors_client):
    preflight = _preflight(cors_client, ALLOWED)
    assert preflight.status_code == 200
    headers = _cors_headers(preflight)
    assert headers["access-control-allow-origin"] == ALLOWED
    assert "POST" in headers["access-control-allow-methods"]
    assert "access-control-allow-credentials" not in headers
    for response in (
        cors_client.post(
            "/v1/translate", json={"triples": [["lift", "spatula"]]}, headers={"Origin": ALLOWED}
        ),
        cors_client.post(  # a refusal of the body guard carries them too
            "/v1/translate", content=b"x", headers={"Origin": ALLOWED, "content-type": "text/plain"}
        ),
        cors_client.get("/v1/kb/objects", headers={"Origin": ALLOWED}),
    ):
        assert response.headers["access-control-allow-origin"] == ALLOWED, response.headers


@pytest.mark.parametrize(
    "origin", [OTHER, "null", ALLOWED + ".evil.example", "http://planner.example"]
)
def test_other_origins_get_no_cors_headers(cors_client, origin):
    preflight = _preflight(cors_client, origin)
    assert "access-control-allow-origin" not in preflight.headers
    answer = cors_client.post(
        "/v1/translate", json={"triples": [["lift", "spatula"]]}, headers={"Origin": origin}
    )
    assert "access-control-allow-origin" not in answer.headers
