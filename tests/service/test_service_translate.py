"""POST /v1/translate: text and triples in, DESIGN.md's wire format out."""

from __future__ import annotations

from pathlib import Path

import pytest
from service_helpers import assert_problem
from symbolink.core import Linkage
from symbolink.service.examples import PANCAKE_DESIGNATOR

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _objects(client) -> dict[str, dict]:
    return {o["name"]: o for o in client.get("/v1/kb/objects").json()}


def _chain(step: dict, tool: str, obj: str) -> dict:
    matches = [c for c in step["chains"] if c["tool"] == tool and c["object"] == obj]
    assert len(matches) == 1, step["chains"]
    return matches[0]


def test_the_papers_designator_becomes_a_chain_under_the_pancake(client):
    response = client.post("/v1/translate", json={"text": PANCAKE_DESIGNATOR})
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "application/json"
    wire = response.json()
    assert set(wire) == {"steps", "ignored"}
    assert wire["ignored"] == []
    (step,) = wire["steps"]
    assert step["name"] == "main"  # bare instructions are one step, as for text without (plan)
    chain = _chain(step, "spatula.blade", "pancake")
    assert chain["linkage"] == "cylindrical"  # the pancake has a symmetry axis
    assert chain["axes"] == list(Linkage.CYLINDRICAL.axes)
    assert len(chain["positions"]) == len(chain["forces"]) == len(chain["weights"]) == 6
    weights = dict(zip(chain["axes"], chain["weights"], strict=True))
    assert weights["height"] == weights["distance"] == 1  # SPEC §3: move under
    assert weights["roll"] == weights["yaw"] == 0
    # "under" a pancake resting on the oven: the blade between the oven's top and the
    # pancake's centre plane (the ontology's support rule)
    objects = _objects(client)
    blade = objects["spatula.blade"]["sizes"]["height"]
    pancake = objects["pancake"]["sizes"]["height"]
    assert chain["positions"][2] == [pytest.approx((blade - pancake) / 2), pytest.approx(0.0)]
    (source,) = chain["sources"]
    assert source["mode"] == "move"


def test_triples_with_steps_follow_the_papers_plan(client):
    body = {
        "triples": [
            ["point towards", "spatula", "oven"],
            ["keep horizontal", "spatula"],
            ["move next to", "spatula", "pancake"],
            ["move under", "spatula", "pancake"],
        ],
        "steps": [
            {"name": "approach", "constraints": [0, 1, 2]},
            {"name": "under", "constraints": [0, 1, 3]},
        ],
    }
    response = client.post("/v1/translate", json=body)
    assert response.status_code == 200, response.text
    steps = response.json()["steps"]
    assert [s["name"] for s in steps] == ["approach", "under"]
    for step in steps:
        assert step["compatible"] is True
        assert {(c["tool"], c["object"]) for c in step["chains"]} == {
            ("spatula", "oven"),
            ("spatula", "world"),  # a missing second object is the world (gravity)
            ("spatula", "pancake"),
        }
    keep_horizontal = _chain(steps[0], "spatula", "world")
    modes = {s["mode"] for s in keep_horizontal["sources"]}
    assert modes == {"keep"}


def test_the_plan_file_translates_into_its_four_steps(client):
    text = (EXAMPLES / "pancake.plan").read_text(encoding="utf-8")
    response = client.post("/v1/translate", json={"text": text})
    assert response.status_code == 200, response.text
    assert [s["name"] for s in response.json()["steps"]] == ["approach", "under", "lift", "flip"]


def test_an_empty_object_is_the_world(client):
    empty = client.post("/v1/translate", json={"triples": [["lift", "spatula", ""]]}).json()
    missing = client.post("/v1/translate", json={"triples": [["lift", "spatula"]]}).json()
    null = client.post("/v1/translate", json={"triples": [["lift", "spatula", None]]}).json()
    for wire in (empty, missing, null):
        (chain,) = wire["steps"][0]["chains"]
        assert chain["object"] == "world"
    assert (
        empty["steps"][0]["chains"][0]["positions"] == missing["steps"][0]["chains"][0]["positions"]
    )


def test_the_tool_in_hand_completes_a_triple_without_tool(client):
    without = client.post("/v1/translate", json={"triples": [["lift"]]})
    assert without.status_code == 200
    (ignored,) = without.json()["ignored"]
    assert "tool" in ignored["reason"]
    with_context = client.post(
        "/v1/translate", json={"triples": [["lift"]], "context": {"tool_in_hand": "spatula"}}
    )
    (chain,) = with_context.json()["steps"][0]["chains"]
    assert chain["tool"] == "spatula"


def test_an_unknown_action_is_ignored_with_the_reason_not_an_error(client):
    response = client.post(
        "/v1/translate", json={"triples": [["dance", "spatula"], ["lift", "spatula"]]}
    )
    assert response.status_code == 200, response.text
    wire = response.json()
    (ignored,) = wire["ignored"]
    assert "dance" in ignored["text"]
    assert "unknown action 'dance'" in ignored["reason"]
    assert "'lift'" in ignored["reason"]  # the known actions are listed
    assert len(wire["steps"][0]["chains"]) == 1  # the lift still translates


def test_an_unknown_action_in_text_says_its_line(client):
    text = "(plan p\n  (step s1\n    (perform (an action (type dance) (object spatula)))))"
    response = client.post("/v1/translate", json={"text": text})
    assert response.status_code == 200, response.text
    (ignored,) = response.json()["ignored"]
    assert ignored["line"] == 3


def test_conflicting_triples_are_reported_per_axis(client):
    body = {
        "triples": [["move under", "spatula", "pancake"], ["move over", "spatula", "pancake"]],
    }
    (step,) = client.post("/v1/translate", json=body).json()["steps"]
    assert step["compatible"] is False
    axes = {c["axis"] for c in step["conflicts"]}
    assert "height" in axes  # under wants below, over wants above: disjoint (Eq. 6)
    conflict = next(c for c in step["conflicts"] if c["axis"] == "height")
    (below, above) = sorted(conflict["ranges"], key=lambda r: r[0] is not None)
    assert below[1] < above[0]


def test_a_syntax_error_is_a_problem_with_line_column_and_expected(client):
    text = "(perform\n  (an action\n    (type lift)))))"
    response = client.post("/v1/translate", json={"text": text})
    problem = assert_problem(response, 422, "syntax-error")
    assert problem["line"] == 3
    assert problem["column"] == text.splitlines()[2].index(")))))") + 4
    assert problem["expected"]
    assert problem["line_text"] == "    (type lift)))))"
    assert problem["instance"] == "/v1/translate"


def test_priorities_put_a_triple_lower_in_the_hierarchy(client):
    body = {
        "triples": [["move under", "spatula", "pancake"], ["move over", "spatula", "pancake"]],
        "steps": [{"name": "s", "constraints": [0, {"constraint": 1, "priority": 1}]}],
    }
    (step,) = client.post("/v1/translate", json=body).json()["steps"]
    assert step["compatible"] is True  # different priorities are not merged, hence no conflict
    assert sorted(c.get("priority", 0) for c in step["chains"]) == [0, 1]


@pytest.mark.parametrize(
    ("body", "where"),
    [
        ({"text": "(perform)", "triples": [["lift"]]}, "exactly one"),
        ({}, "exactly one"),
        ({"text": "x", "steps": [{"name": "s", "constraints": [0]}]}, "`steps` needs"),
        ({"triples": [["lift"]], "steps": [{"name": "s", "constraints": [3]}]}, "out of range"),
        ({"triples": [["lift"]], "steps": [{"name": "s", "constraints": [-1]}]}, "constraints"),
        ({"triples": [[]]}, "triples"),
        ({"triples": [["a", "b", "c", "d"]]}, "triples"),
        ({"triples": [[""]]}, "non-empty"),
        ({"triples": [["lift"]], "steps": [{"name": "s", "constraints": []}]}, "constraints"),
        (
            {
                "triples": [["lift"]],
                "steps": [{"name": "s", "constraints": [0]}, {"name": "s", "constraints": [0]}],
            },
            "twice",
        ),
        ({"text": 42}, "text"),
        ({"text": "(perform)", "colour": "red"}, "colour"),
        ({"triples": [["lift"]], "context": {"tool": "spatula"}}, "tool"),
    ],
)
def test_invalid_requests_are_422_problems_that_say_where(client, body, where):
    problem = assert_problem(client.post("/v1/translate", json=body), 422, "invalid-request")
    assert where in problem["detail"] or any(
        where in str(e["loc"]) or where in e["msg"] for e in problem["errors"]
    ), problem
    assert all({"loc", "location", "msg", "type"} <= set(e) for e in problem["errors"])
