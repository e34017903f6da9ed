"""JSON objects that name a member twice are refused (parsers differ on which one counts), and
a text plan names no hierarchy level the service's bodies cannot carry (so that a translation
goes back to /v1/check as it is)."""

from __future__ import annotations

import pytest
from service_fixtures import assert_problem
from symbolink.core import MAX_PRIORITY

JSON = {"content-type": "application/json"}


@pytest.mark.parametrize(
    ("path", "body", "member"),
    [
        ("/v1/translate", b'{"text": "(lift", "text": "(\'lift\', \'spatula\')"}', "text"),
        (
            "/v1/execute",
            b'{"triples": [["lift", "spatula"]], "options": {"dt": 0.01, "dt": 0.02}}',
            "dt",
        ),
        ("/v1/check", b'{"steps": [], "steps": []}', "steps"),
    ],
    ids=["top-level", "nested", "check"],
)
def test_a_member_given_twice_is_a_400_that_names_it(client, path, body, member):
    problem = assert_problem(client.post(path, content=body, headers=JSON), 400, "malformed-body")
    assert problem["member"] == member
    assert f"the member {member!r} is given twice" in problem["detail"]


def _plan(level: int) -> str:
    return (
        f"(plan p (step s (priority {level} ('lift', 'spatula'))\n"
        "  ('keep horizontal', 'spatula')))"
    )


def test_the_lowest_level_a_text_plan_may_name_goes_back_to_check_as_it_is(client):
    translated = client.post("/v1/translate", json={"text": _plan(MAX_PRIORITY)})
    assert translated.status_code == 200, translated.text
    levels = {c.get("priority", 0) for c in translated.json()["steps"][0]["chains"]}
    assert levels == {0, MAX_PRIORITY}
    checked = client.post("/v1/check", json=translated.json())
    assert checked.status_code == 200, checked.text
    assert checked.json()["steps"][0]["compatible"] is True


def test_a_level_below_the_lowest_is_refused_where_it_stands(client):
    problem = assert_problem(
        client.post("/v1/translate", json={"text": _plan(MAX_PRIORITY + 1)}), 422, "syntax-error"
    )
    assert (problem["line"], problem["column"]) == (1, 27)
    assert f"0 <= N <= {MAX_PRIORITY}" in problem["detail"]
