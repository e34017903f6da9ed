"""Bad HTTP input: every one is a problem document with a 4xx status, never a 500."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from service_helpers import assert_problem
from symbolink.service.body_guard import check_json_body

JSON = {"content-type": "application/json"}


def test_a_body_larger_than_the_limit_is_413_before_it_is_parsed(make_client):
    client = make_client(max_body_bytes=2048)
    not_json = b"x" * 4096  # would be a 400 if it were parsed
    problem = assert_problem(
        client.post("/v1/translate", content=not_json, headers=JSON), 413, "body-too-large"
    )
    assert problem["limit"] == 2048
    assert "4096" in problem["detail"]  # from Content-Length


def test_a_chunked_body_is_counted_while_it_streams(make_client):
    client = make_client(max_body_bytes=2048)
    chunks = [b'{"text": "', *([b"a" * 512] * 8), b'"}']
    response = client.post("/v1/translate", content=iter(chunks), headers=JSON)
    assert "content-length" not in {k.lower() for k in response.request.headers}
    problem = assert_problem(response, 413, "body-too-large")
    assert "bytes)" not in problem["detail"]  # no length was announced


def test_the_default_limit_is_256_kib(client):
    text = "; " + "x" * (256 * 1024)
    assert_problem(client.post("/v1/translate", json={"text": text}), 413, "body-too-large")
    small = "; " + "x" * 1000 + "\n(perform (an action (type lift) (object spatula)))"
    assert client.post("/v1/translate", json={"text": small}).status_code == 200


@pytest.mark.parametrize(
    "content_type",
    ["text/plain", "application/x-www-form-urlencoded", "application/xml", ""],
)
def test_a_body_that_is_not_json_by_type_is_415(client, content_type):
    headers = {"content-type": content_type} if content_type else {}
    response = client.post("/v1/translate", content=b'{"text": "x"}', headers=headers)
    problem = assert_problem(response, 415, "unsupported-media-type")
    assert problem["accepted"] == ["application/json"]


def test_json_with_a_charset_other_than_utf8_is_415(client):
    headers = {"content-type": "application/json; charset=latin-1"}
    response = client.post("/v1/translate", content=b'{"text": "x"}', headers=headers)
    assert_problem(response, 415, "unsupported-media-type")


@pytest.mark.parametrize(
    "content_type",
    ["application/json; charset=utf-8", "application/problem+json", "Application/JSON"],
)
def test_json_types_are_accepted(client, content_type):
    body = json.dumps({"triples": [["lift", "spatula"]]}).encode()
    response = client.post("/v1/translate", content=body, headers={"content-type": content_type})
    assert response.status_code == 200, response.text


def test_a_body_that_is_not_utf8_is_400_with_the_byte_offset(client):
    body = b'{"text": "caf\xe9"}'
    problem = assert_problem(
        client.post("/v1/translate", content=body, headers=JSON), 400, "malformed-body"
    )
    assert problem["position"] == body.index(b"\xe9")


def test_invalid_json_is_400_with_line_and_column(client):
    body = b'{\n  "text": "x",\n  oops\n}'
    problem = assert_problem(
        client.post("/v1/translate", content=body, headers=JSON), 400, "malformed-body"
    )
    assert (problem["line"], problem["column"]) == (3, 3)


@pytest.mark.parametrize("constant", ["NaN", "Infinity", "-Infinity"])
def test_nan_and_infinity_are_rejected_with_their_place(client, constant):
    body = f'{{"steps": [{{"name": "s", "chains": [], "x": {constant}}}]}}'.encode()
    problem = assert_problem(
        client.post("/v1/check", content=body, headers=JSON), 400, "malformed-body"
    )
    assert problem["column"] == body.decode().index(constant) + 1
    assert constant.lstrip("-") in problem["detail"]


def test_a_nan_inside_a_string_is_just_text():
    assert check_json_body(b'{"text": "NaN Infinity"}') == (None, {"text": "NaN Infinity"})
    (slug, _, where), _ = check_json_body(b'{"text": "NaN", "x": NaN}')
    assert slug == "malformed-body"
    assert where["column"] == len('{"text": "NaN", "x": ') + 1


def test_an_integer_too_long_for_python_is_400_at_its_place():
    # Python's int() refuses more than 4300 digits; the same digits inside a string are text.
    digits = "7" * 4301
    body = f'{{"text": "{digits}",\n "x": [1, -{digits}]}}'.encode()
    (slug, detail, where), value = check_json_body(body)
    assert value is None
    assert slug == "malformed-body"
    assert "4301 digits" in detail
    assert (where["line"], where["column"]) == (2, len(' "x": [1, ') + 1)
    assert check_json_body(f'{{"x": {"7" * 4300}}}'.encode())[0] is None  # the limit itself


def test_a_number_too_large_for_a_float_is_refused_by_the_schema(client):
    chain = {
        "linkage": "cartesian",
        "tool": "spatula",
        "object": "world",
        "positions": [[None, None]] * 6,
        "weights": [0] * 6,
    }
    body = json.dumps({"steps": [{"name": "s", "chains": [chain]}]})
    body = body.replace("[null, null]", "[null, 1e999]", 1)  # parses as inf in Python
    response = client.post("/v1/check", content=body.encode(), headers=JSON)
    problem = assert_problem(response, 422, "invalid-request")
    assert any("positions" in e["location"] for e in problem["errors"])


def test_deeply_nested_json_is_refused_not_a_crash(client):
    body = b"[" * 100_000 + b"]" * 100_000
    response = client.post("/v1/translate", content=body, headers=JSON)
    assert response.status_code in (400, 413, 422)
    assert response.headers["content-type"].startswith("application/problem+json")


def test_a_body_that_is_json_but_not_an_object_is_422(client):
    for body in (b"[]", b'"text"', b"null", b"42"):
        response = client.post("/v1/translate", content=body, headers=JSON)
        assert_problem(response, 422, "invalid-request")


def test_an_empty_body_is_422_field_required(client):
    response = client.post("/v1/translate", headers=JSON)
    assert_problem(response, 422, "invalid-request")


def test_an_unknown_path_is_a_404_problem(client):
    problem = assert_problem(client.get("/v2/translate"), 404)
    assert problem["type"] == "about:blank"
    assert problem["title"] == "Not Found"


def test_a_wrong_method_is_a_405_problem_with_allow(client):
    response = client.get("/v1/translate")
    assert_problem(response, 405)
    assert "POST" in response.headers["allow"]


def test_a_bug_is_a_500_problem_without_a_traceback(make_client):
    client = make_client(raise_server_exceptions=False)

    @client.app.get("/boom")
    async def boom():
        raise RuntimeError("secret internal detail")

    response = client.get("/boom")
    problem = assert_problem(response, 500, "internal-error")
    assert "secret internal detail" not in response.text
    assert "RuntimeError" not in response.text
    assert problem["instance"] == "/boom"


def test_problem_types_are_described_by_the_service(client):
    listing = client.get("/problems").json()
    assert {"syntax-error", "body-too-large", "ontology-rejected"} <= {
        p["type"].rsplit("/", 1)[1] for p in listing
    }
    one = client.get("/problems/syntax-error").json()
    assert one["status"] == 422 and one["description"]
    assert_problem(client.get("/problems/nonsense"), 404)


_json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=40),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(st.sampled_from(["text", "triples", "steps", "context", "x"]), children)
    ),
    max_leaves=20,
)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(body=_json_values)
def test_arbitrary_json_never_hits_the_catch_all(client, body):
    # The client raises on a server exception; a 500 would also fail the status check.
    response = client.post("/v1/translate", json=body)
    assert response.status_code in (200, 422), response.text
    if response.status_code == 422:
        assert response.headers["content-type"].startswith("application/problem+json")


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(text=st.text(alphabet="()'?= ,;\n\"abc-.0123456789", max_size=80))
def test_arbitrary_plan_text_is_answered_or_refused_cleanly(client, text):
    response = client.post("/v1/translate", json={"text": text})
    assert response.status_code in (200, 422), response.text
    if response.status_code == 422:
        assert response.json()["type"] in ("/problems/syntax-error", "/problems/invalid-request")
