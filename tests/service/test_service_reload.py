"""POST /v1/kb/reload and --watch: atomic swaps, refused ontologies, the old snapshot serving."""

from __future__ import annotations

import time

import pytest
import rdflib
from service_helpers import SL, TOKEN, assert_problem, edit_owl

AUTH = {"Authorization": f"Bearer {TOKEN}"}
HOIST = {"triples": [["hoist", "spatula"]]}


def _add_phrase(graph: rdflib.Graph) -> None:
    graph.add((SL.lift, SL.movePhrase, rdflib.Literal("hoist", datatype=rdflib.XSD.string)))


def _serves(client, digest: str) -> bool:
    return client.get("/v1/kb").json()["digest"] == digest


def test_reload_is_disabled_without_a_token(client):
    problem = assert_problem(client.post("/v1/kb/reload", headers=AUTH), 403, "reload-disabled")
    assert "SYMBOLINK_RELOAD_TOKEN" in problem["detail"]


def test_reload_needs_the_right_bearer_token(make_client):
    client = make_client(reload_token=TOKEN)
    missing = client.post("/v1/kb/reload")
    assert_problem(missing, 401, "missing-credentials")
    assert missing.headers["www-authenticate"].startswith("Bearer")
    for header in (f"Basic {TOKEN}", "Bearer", f"Bearer {TOKEN}x", "Bearer wrong", TOKEN):
        response = client.post("/v1/kb/reload", headers={"Authorization": header})
        assert response.status_code in (401, 403), (header, response.text)
    assert_problem(
        client.post("/v1/kb/reload", headers={"Authorization": "Bearer nope"}),
        403,
        "invalid-credentials",
    )


def test_an_empty_token_setting_keeps_reload_disabled(make_client):
    client = make_client(reload_token="")
    assert_problem(client.post("/v1/kb/reload", headers=AUTH), 403, "reload-disabled")


def test_reloading_the_same_file_keeps_the_digest(make_client, kb):
    client = make_client(reload_token=TOKEN)
    answer = client.post("/v1/kb/reload", headers=AUTH)
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["digest"] == body["previous_digest"] == kb.digest
    assert body["changed"] is False
    assert body["trigger"] == "api"


def test_a_changed_ontology_is_swapped_in_and_its_new_phrase_works(make_client, owl_copy, kb):
    client = make_client(reload_token=TOKEN, ontology=owl_copy)
    (ignored,) = client.post("/v1/translate", json=HOIST).json()["ignored"]
    assert "unknown action 'hoist'" in ignored["reason"]

    edit_owl(owl_copy, _add_phrase)
    answer = client.post("/v1/kb/reload", headers=AUTH)
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["changed"] is True
    assert body["previous_digest"] == kb.digest != body["digest"]

    wire = client.post("/v1/translate", json=HOIST).json()
    assert wire["ignored"] == []
    (chain,) = wire["steps"][0]["chains"]
    assert chain["sources"][0]["action"] == "lift"
    assert chain["sources"][0]["mode"] == "move"  # a movePhrase
    assert {"phrase": "hoist", "action": "lift", "mode": "move"} in client.get(
        "/v1/kb/synonyms"
    ).json()
    metrics = client.get("/metrics").text
    assert 'symbolink_kb_reloads_total{result="ok",trigger="api"} 1.0' in metrics
    assert f'symbolink_kb_info{{digest="{body["digest"]}"}} 1.0' in metrics
    assert kb.digest not in metrics.split("symbolink_kb_info", 1)[1].split("\n# ", 1)[0]


def _truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _not_xml(path):
    path.write_text("this is not RDF/XML at all {", encoding="utf-8")


def _inconsistent(path):
    # 'lift' is an Action; Action and Axis are disjoint classes: no model exists.
    edit_owl(path, lambda g: g.add((SL.lift, rdflib.RDF.type, SL.Axis)))


def _deleted(path):
    path.unlink()


@pytest.mark.parametrize(
    ("breakage", "words"),
    [
        (_truncate, "cannot load ontology"),
        (_not_xml, "cannot load ontology"),
        (_inconsistent, "inconsistent"),
        (_deleted, "cannot load ontology"),
    ],
)
def test_a_broken_ontology_is_refused_and_the_old_snapshot_keeps_serving(
    make_client, owl_copy, kb, breakage, words
):
    client = make_client(reload_token=TOKEN, ontology=owl_copy)
    before = client.post("/v1/translate", json={"triples": [["lift", "spatula"]]}).json()
    breakage(owl_copy)

    problem = assert_problem(client.post("/v1/kb/reload", headers=AUTH), 422, "ontology-rejected")
    assert words in problem["detail"]
    assert problem["serving_digest"] == kb.digest
    assert "keeps serving" in problem["detail"]
    assert problem["reason"]

    assert _serves(client, kb.digest)
    after = client.post("/v1/translate", json={"triples": [["lift", "spatula"]]}).json()
    assert after == before
    ready = client.get("/readyz")
    assert ready.status_code == 200  # still ready on the old snapshot
    status = ready.json()
    assert status["last_reload"]["ok"] is False
    assert words in status["last_error"]["error"]
    assert status["kb"]["digest"] == kb.digest
    metrics = client.get("/metrics").text
    assert 'symbolink_kb_reloads_total{result="failed",trigger="api"} 1.0' in metrics
    assert "symbolink_kb_last_reload_failed 1.0" in metrics


def test_the_inconsistency_is_explained(make_client, owl_copy):
    client = make_client(reload_token=TOKEN, ontology=owl_copy)
    _inconsistent(owl_copy)
    problem = assert_problem(client.post("/v1/kb/reload", headers=AUTH), 422, "ontology-rejected")
    assert problem["explanation"]


def _wait_for(predicate, timeout: float = 30.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def test_watch_reloads_a_changed_file_and_survives_a_broken_save(make_client, owl_copy, kb):
    client = make_client(ontology=owl_copy, watch=True, watch_interval=0.05)
    assert client.get("/readyz").json()["watch"] is True

    _not_xml(owl_copy)  # a broken save: logged, visible, the old snapshot serves on
    assert _wait_for(lambda: client.get("/readyz").json()["last_error"] is not None)
    status = client.get("/readyz").json()
    assert status["last_error"]["trigger"] == "watch"
    assert status["kb"]["digest"] == kb.digest
    assert (
        'symbolink_kb_reloads_total{result="failed",trigger="watch"} 1.0'
        in client.get("/metrics").text
    )

    from symbolink.kb import bundled_ontology_path

    owl_copy.write_bytes(bundled_ontology_path().read_bytes())
    edit_owl(owl_copy, _add_phrase)
    assert _wait_for(lambda: not _serves(client, kb.digest))
    assert client.post("/v1/translate", json=HOIST).json()["ignored"] == []
    status = client.get("/readyz").json()
    assert status["last_reload"]["ok"] is True
    assert status["last_reload"]["trigger"] == "watch"
