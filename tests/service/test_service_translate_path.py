"""POST /v1/translate's cache and hot path: one lexing pass, one pool hop, one decode."""

from __future__ import annotations

import pytest
from symbolink.service.examples import PANCAKE_DESIGNATOR


def test_identical_bodies_are_answered_from_the_cache(make_client):
    client = make_client()
    body = {"triples": [["lift", "spatula"]]}
    first = client.post("/v1/translate", json=body)
    second = client.post("/v1/translate", json=body)
    assert first.content == second.content
    metrics = client.get("/metrics").text
    assert 'symbolink_translate_cache_lookups_total{result="hit"} 1.0' in metrics
    assert 'symbolink_translate_cache_lookups_total{result="miss"} 1.0' in metrics


def test_without_cache_the_answers_are_the_same(make_client):
    cached, uncached = make_client(), make_client(translate_cache_size=0)
    body = {"text": PANCAKE_DESIGNATOR}
    a = [cached.post("/v1/translate", json=body).json() for _ in range(2)]
    b = [uncached.post("/v1/translate", json=body).json() for _ in range(2)]
    assert a[0] == a[1] == b[0] == b[1]
    assert 'result="hit"' not in uncached.get("/metrics").text


def test_a_large_body_is_translated_as_its_short_form(make_client):
    client = make_client(worker_threads=1)
    text = ("; padding\n" * 600) + PANCAKE_DESIGNATOR
    padded = client.post("/v1/translate", json={"text": text})
    short = client.post("/v1/translate", json={"text": PANCAKE_DESIGNATOR})
    assert padded.status_code == 200
    strip = [
        {**c, "sources": [{k: v for k, v in s.items() if k != "line"} for s in c["sources"]]}
        for c in padded.json()["steps"][0]["chains"]
    ]
    assert strip == [
        {**c, "sources": [{k: v for k, v in s.items() if k != "line"} for s in c["sources"]]}
        for c in short.json()["steps"][0]["chains"]
    ]
    assert client.app.state.services.work.completed == 2  # both went through the pool


def test_an_uncached_translation_lexes_its_text_once_and_hops_to_the_pool_once(make_client):
    from symbolink.grammar.designator import parser

    client = make_client(translate_cache_size=0)
    lexer, pool = parser()[0].parser.lexer, client.app.state.services.work
    for attempt in range(3):
        texts, hops = lexer.texts, pool.completed
        response = client.post("/v1/translate", json={"text": PANCAKE_DESIGNATOR})
        assert response.status_code == 200, response.text
        assert (lexer.texts - texts, pool.completed - hops) == (1, 1), attempt
    texts = lexer.texts
    bad = client.post("/v1/translate", json={"text": "(perform (an action (type push)"})
    assert bad.status_code == 422
    assert lexer.texts - texts == 1  # the syntax error's position comes from the same pass
    assert pool.in_flight == 0


def test_an_uncached_translation_decodes_its_body_once_and_solves_no_dependencies(
    make_client, monkeypatch
):
    """The lean route (service/lean_route.py): the body guard's JSON value is the one that is
    validated; FastAPI's dependency solving runs for other routes only."""
    import fastapi.routing
    from symbolink.service import body_guard

    client = make_client(translate_cache_size=0)
    solved, decoded = [], []
    real_solve, real_check = fastapi.routing.solve_dependencies, body_guard.check_json_body

    async def solve(*args, **kwargs):
        solved.append(1)
        return await real_solve(*args, **kwargs)

    monkeypatch.setattr(fastapi.routing, "solve_dependencies", solve)
    monkeypatch.setattr(body_guard, "check_json_body", lambda b: decoded.append(1) or real_check(b))
    monkeypatch.setattr(
        "starlette.requests.Request.json", lambda *a: pytest.fail("the body decoded again")
    )
    response = client.post("/v1/translate", json={"text": PANCAKE_DESIGNATOR})
    assert response.status_code == 200, response.text
    assert (len(decoded), len(solved)) == (1, 0)
    assert client.get("/v1/kb").status_code == 200
    assert len(solved) == 1  # an ordinary route does solve its dependencies


def test_a_lean_route_without_the_body_guard_still_answers_bad_json_with_a_422(kb):
    """An app assembled without the body guard: the route reads and decodes the body itself."""
    import warnings

    from fastapi import FastAPI
    from symbolink.service.app import create_app
    from symbolink.service.problems import install_problem_handlers
    from symbolink.service.routers import translate as translate_route
    from symbolink.service.settings import Settings

    with warnings.catch_warnings():  # starlette's note about httpx2
        warnings.simplefilter("ignore")
        from fastapi.testclient import TestClient

    bare = FastAPI()
    bare.state.services = create_app(Settings(), knowledge=kb).state.services
    bare.state.services.state.install(kb, "startup")
    bare.include_router(translate_route.router)
    install_problem_handlers(bare)
    with TestClient(bare) as client:
        bad = client.post(
            "/v1/translate", content=b"{", headers={"content-type": "application/json"}
        )
        good = client.post("/v1/translate", json={"text": PANCAKE_DESIGNATOR})
    assert bad.status_code == 422, bad.text
    assert bad.json()["errors"][0]["type"] == "json_invalid"
    assert good.status_code == 200, good.text
