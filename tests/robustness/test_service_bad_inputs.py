"""The catalogue of bad HTTP input: each gets a clear 4xx problem naming what, where and what
would be valid — or, for instructions that cannot be completed, a 200 with the reason.

Malformed bodies (empty, wrong content type, invalid UTF-8, NaN/Infinity, huge numbers, 10 MB,
10,000-deep JSON and designators), unknown actions and objects, missing objects, conflicting
constraints (non-normalised quaternions in inline scenes and robot paths outside the robots
folder: ``test_service_bad_scenes_and_robots.py``; a wrong JSON type in every field of every
request: ``test_service_wrong_types.py``).
"""

from __future__ import annotations

import json

import pytest
from service_fixtures import (
    assert_problem,
    chain_body,
)

JSON = {"content-type": "application/json"}


# -- malformed bodies ----------------------------------------------------------------------------
@pytest.mark.parametrize("path", ["/v1/translate", "/v1/check", "/v1/execute"])
@pytest.mark.parametrize("headers", [JSON, {}], ids=["json", "no-content-type"])
def test_an_empty_body_says_the_body_is_required(client, path, headers):
    problem = assert_problem(
        client.post(path, content=b"", headers=headers), 422, "invalid-request"
    )
    assert problem["errors"][0]["location"] == "body"
    assert "required" in problem["detail"].lower()


@pytest.mark.parametrize(
    "content_type",
    [
        "text/plain",
        "application/x-www-form-urlencoded",
        "multipart/form-data; boundary=x",
        "application/xml",
        "application/json; charset=utf-16",
        "application/jsonx",
    ],
)
def test_a_wrong_content_type_is_415_naming_the_accepted_one(client, content_type):
    response = client.post(
        "/v1/translate",
        content=b'{"triples": [["lift", "spatula"]]}',
        headers={"content-type": content_type},
    )
    problem = assert_problem(response, 415, "unsupported-media-type")
    assert problem["accepted"] == ["application/json"]
    assert content_type.split(";")[0] in problem["detail"]


@pytest.mark.parametrize(
    "body",
    [
        b'{"text": "caf\xe9"}',  # latin-1
        b'{"text": "\xed\xa0\x80"}',  # an encoded surrogate
        b'{"text": "\xc0\xaf"}',  # an overlong '/'
        b'\xff\xfe{"text": "x"}',  # a UTF-16 byte-order mark
    ],
    ids=["latin-1", "surrogate", "overlong", "utf-16-bom"],
)
def test_invalid_utf8_is_400_with_the_byte_offset(client, body):
    problem = assert_problem(
        client.post("/v1/translate", content=body, headers=JSON), 400, "malformed-body"
    )
    assert "UTF-8" in problem["detail"]
    assert body[problem["position"]] >= 0x80  # the offset points at the first bad byte


@pytest.mark.parametrize("constant", ["NaN", "Infinity", "-Infinity"])
@pytest.mark.parametrize("path", ["/v1/check", "/v1/execute"])
def test_nan_and_infinity_are_400_with_line_and_column(client, constant, path):
    if path == "/v1/check":
        text = json.dumps({"steps": [{"name": "s", "chains": [chain_body()]}]})
        text = text.replace("[null, null]", f"[null, {constant}]", 1)
    else:
        text = json.dumps({"triples": [["lift", "spatula"]], "options": {"dt": 0.01}})
        text = text.replace("0.01", constant)
    problem = assert_problem(
        client.post(path, content=("\n" + text).encode(), headers=JSON), 400, "malformed-body"
    )
    assert problem["line"] == 2
    assert problem["column"] == text.index(constant) + 1
    assert "null for an unbounded" in problem["detail"]  # what would be valid


@pytest.mark.parametrize("number", ["1e400", "-1e400", "1" + "0" * 1000])
def test_a_number_beyond_a_float_is_422_at_its_field(client, number):
    body = json.dumps({"steps": [{"name": "s", "chains": [chain_body()]}]})
    body = body.replace("[null, null]", f"[null, {number}]", 1)
    problem = assert_problem(
        client.post("/v1/check", content=body.encode(), headers=JSON), 422, "invalid-request"
    )
    assert problem["errors"][0]["location"] == "body.steps[0].chains[0].positions[0][1]"


def test_a_10_to_the_1000_integer_option_is_refused_at_its_field(client):
    body = '{"triples": [["lift", "spatula"]], "options": {"dt": 1' + "0" * 1000 + "}}"
    problem = assert_problem(
        client.post("/v1/execute", content=body.encode(), headers=JSON), 422, "invalid-request"
    )
    assert problem["errors"][0]["location"] == "body.options.dt"


def test_a_10_to_the_1000_sample_count_exceeds_the_limit(client):
    body = '{"steps": [{"name": "s", "chains": [' + json.dumps(chain_body()) + "]}], "
    body += '"rank_test": true, "samples": 1' + "0" * 1000 + "}"
    problem = assert_problem(
        client.post("/v1/check", content=body.encode(), headers=JSON), 422, "limit-exceeded"
    )
    assert problem["limit"] == 8


@pytest.mark.parametrize("digits", [5000, 50_000])
def test_an_integer_too_long_to_convert_is_a_4xx_not_a_500(client, digits):
    """Python refuses int literals over 4300 digits with a ValueError inside json.loads."""
    body = '{"triples": [["lift", "spatula"]], "options": {"seed": 1' + "0" * digits + "}}"
    response = client.post("/v1/execute", content=body.encode(), headers=JSON)
    assert response.status_code in (400, 422), response.text
    problem = assert_problem(response, response.status_code)
    assert "digit" in problem["detail"] or "number" in problem["detail"]


def test_a_10_mb_body_is_413_before_it_is_parsed(client, monkeypatch):
    from symbolink.service import body_guard

    parsed: list[int] = []
    real = body_guard.check_json_body
    monkeypatch.setattr(body_guard, "check_json_body", lambda b: parsed.append(len(b)) or real(b))
    ten_mb = b'{"text": "' + b"x" * (10 * 2**20) + b'"}'
    problem = assert_problem(
        client.post("/v1/translate", content=ten_mb, headers=JSON), 413, "body-too-large"
    )
    assert problem["limit"] == 262_144
    assert str(len(ten_mb)) in problem["detail"]  # the announced length
    chunked = client.post(
        "/v1/translate", content=iter([ten_mb[i : i + 65536] for i in range(0, 2**20, 65536)])
    )
    assert_problem(chunked, 413, "body-too-large")
    assert parsed == []  # neither body reached the JSON parser


@pytest.mark.parametrize(
    "body",
    [
        b"[" * 10_000 + b"]" * 10_000,
        b'{"a":' * 10_000 + b"1" + b"}" * 10_000,
        b'{"triples": [["lift", "spatula"]], "scene": ' + b"[" * 10_000 + b"]" * 10_000 + b"}",
    ],
    ids=["arrays", "objects", "inside-a-field"],
)
@pytest.mark.parametrize("path", ["/v1/translate", "/v1/execute"])
def test_10000_deep_json_is_400(client, body, path):
    problem = assert_problem(client.post(path, content=body, headers=JSON), 400, "malformed-body")
    assert "nests too deeply" in problem["detail"]


@pytest.mark.parametrize(
    "text",
    [
        "(a location " * 10_000 + ")" * 10_000,
        "(perform (an action (type push) (object spatula) (destination ?l = "
        + "(a location (under " * 5_000
        + "pancake"
        + "))" * 5_000
        + ")))",
        "(" * 10_000 + ")" * 10_000,
    ],
    ids=["locations", "inside-a-plan", "parentheses"],
)
@pytest.mark.parametrize("path", ["/v1/translate", "/v1/execute"])
def test_10000_deep_designators_are_a_syntax_error_at_the_limit(client, text, path):
    problem = assert_problem(client.post(path, json={"text": text}), 422, "syntax-error")
    assert "nested deeper than 64" in problem["detail"]
    assert problem["line"] == 1
    assert problem["column"] <= 64 * len("(a location (under ")  # at the limit, not the end


# -- instructions that cannot be completed ---------------------------------------------------
def test_an_unknown_action_is_ignored_with_the_known_ones(client):
    response = client.post("/v1/translate", json={"triples": [["dance", "spatula"]]})
    assert response.status_code == 200
    (ignored,) = response.json()["ignored"]
    assert "unknown action 'dance'" in ignored["reason"]
    assert "'lift'" in ignored["reason"]  # the known actions are listed
    assert ignored["step"] == "main"


@pytest.mark.parametrize(
    "body",
    [
        {"triples": [["lift", "moon"]]},
        {"triples": [["move under", "spatula", "moon"]]},
        {
            "text": "(perform (an action (type push) (object spatula) "
            "(destination ?l = (a location (under moon)))))"
        },
    ],
    ids=["tool", "object", "designator"],
)
def test_an_unknown_object_is_ignored_with_a_suggestion(client, body):
    response = client.post("/v1/translate", json=body)
    assert response.status_code == 200
    (ignored,) = response.json()["ignored"]
    assert "unknown object 'moon'" in ignored["reason"]
    assert "did you mean 'spoon'" in ignored["reason"]
    assert "'pancake'" in ignored["reason"]


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ({"triples": [["move under", "spatula"]]}, "name the second object"),
        ({"triples": [["move under", None, "pancake"]]}, "names no tool"),
        ({"text": "(perform (an action (type lift)))"}, "names no tool"),
        (
            {
                "text": "(perform (an action (type push) (object spatula) (destination ?l = "
                "(a location (under)))))"
            },
            "no relation such as (under pancake)",
        ),
    ],
    ids=["no-object", "no-tool", "designator-no-tool", "location-without-object"],
)
def test_missing_objects_are_ignored_with_what_to_add(client, body, words):
    response = client.post("/v1/translate", json=body)
    assert response.status_code == 200
    answer = response.json()
    (ignored,) = answer["ignored"]
    assert words in ignored["reason"]
    assert all(not step["chains"] for step in answer["steps"])


CONFLICT = {"triples": [["move under", "spatula", "pancake"], ["move above", "spatula", "pancake"]]}


def test_conflicting_constraints_are_incompatible_naming_the_axis(client):
    (step,) = client.post("/v1/translate", json=CONFLICT).json()["steps"]
    assert step["compatible"] is False
    (conflict,) = step["conflicts"]
    assert conflict["axis"] == "height"
    low, high = sorted(conflict["ranges"], key=lambda r: -1e9 if r[0] is None else r[0])
    assert high[0] > low[1]  # the two height ranges do not meet (under: [-3.5 mm, 0], over: above)
    assert "'under'" in conflict["message"] and "'over'" in conflict["message"]

    checked = client.post("/v1/check", json={"steps": [step], "samples": 4}).json()
    assert checked["compatible"] is False
    assert checked["steps"][0]["conflicts"][0]["axis"] == "height"

    report = client.post("/v1/execute", json={**CONFLICT, "options": {"step_timeout": 0.2}})
    (executed,) = report.json()["report"]["steps"]
    assert (executed["reached"], executed["reason"], executed["cycles"]) == (
        False,
        "incompatible",
        0,
    )


def test_a_plain_check_is_not_refused_for_its_default_sample_count(client):
    """Without a rank test no configuration is sampled: the `samples` default (32) is not
    work asked for, so a server with SYMBOLINK_MAX_RANK_SAMPLES below it must still check."""
    response = client.post("/v1/check", json={"steps": [{"name": "s", "chains": [chain_body()]}]})
    assert response.status_code == 200, response.text
