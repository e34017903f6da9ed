"""GET /v1/kb, /v1/kb/actions, /v1/kb/objects, /v1/kb/synonyms."""

from __future__ import annotations

import math

from service_helpers import assert_problem


def test_the_kb_info_names_the_serving_snapshot(client, kb):
    info = client.get("/v1/kb").json()
    assert info["digest"] == kb.digest
    assert info["source"] == str(kb.source_path)
    assert info["stats"]["actions"] == len(client.get("/v1/kb/actions").json())
    assert info["trigger"] == "startup"


def test_actions_carry_rules_phrases_and_their_kind(client):
    actions = {a["name"]: a for a in client.get("/v1/kb/actions").json()}
    lift = actions["lift"]
    assert lift["kind"] == "position"
    assert lift["default_object"] == "world"  # a one-object action (SPEC §2)
    (rule,) = lift["rules"]
    assert (rule["axis"], rule["relation"]) == ("height", ">")
    assert rule["offset_value"] == 0.2  # the paper's table
    flip = actions["flip"]
    yaw = next(r for r in flip["rules"] if r["axis"] == "yaw")
    assert math.isclose(yaw["offset_value"], 0.6 * math.pi)
    assert any(a["kind"] == "force" for a in actions.values())
    for action in actions.values():
        assert action["phrases"], action["name"]
        assert {p["mode"] for p in action["phrases"]} <= {"move", "keep"}


def test_every_synonym_names_a_listed_action(client):
    actions = {a["name"] for a in client.get("/v1/kb/actions").json()}
    synonyms = client.get("/v1/kb/synonyms").json()
    assert synonyms == sorted(synonyms, key=lambda s: s["phrase"])
    by_phrase = {s["phrase"]: s for s in synonyms}
    assert {s["action"] for s in synonyms} <= actions
    assert by_phrase["move under"]["mode"] == "move"
    assert by_phrase["keep over"]["mode"] == "keep"
    assert by_phrase["keep over"]["action"] == by_phrase["move over"]["action"]  # SPEC §3


def test_objects_have_sizes_linkage_and_parts(client):
    objects = {o["name"]: o for o in client.get("/v1/kb/objects").json()}
    spatula = objects["spatula"]
    assert spatula["parts"] == {"blade": "spatula.blade", "handle": "spatula.grip"}
    assert objects["spatula.blade"]["part_of"] == "spatula"
    assert objects["pancake"]["linkage"] == "cylindrical"  # round: a symmetry axis
    assert objects["pancake"]["sizes"]["radius"] > 0
    assert spatula["linkage"] == "cartesian"
    assert spatula["knowrob_class"].startswith("http://knowrob.org/")
    assert spatula["soma_class"] == "http://www.ease-crc.org/ont/SOMA.owl#Spatula"
    for obj in objects.values():
        assert all(v > 0 for v in obj["sizes"].values()), obj


def test_listings_carry_the_digest_as_etag(client, kb):
    first = client.get("/v1/kb/actions")
    assert first.headers["etag"] == f'"{kb.digest}"'
    again = client.get("/v1/kb/actions", headers={"If-None-Match": first.headers["etag"]})
    assert again.status_code == 304
    assert again.content == b""
    other = client.get("/v1/kb/actions", headers={"If-None-Match": '"something-else"'})
    assert other.status_code == 200


def test_before_a_kb_is_loaded_the_listings_are_503(make_client, tmp_path):
    missing = tmp_path / "missing.owl"
    client = make_client(knowledge=None, ontology=missing)
    for path in ("/v1/kb", "/v1/kb/actions", "/v1/kb/objects", "/v1/kb/synonyms"):
        problem = assert_problem(client.get(path), 503, "kb-not-ready")
        assert "missing.owl" in problem["detail"] or "not loaded" in problem["detail"]
        assert str(tmp_path) not in problem["detail"]
