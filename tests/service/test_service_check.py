"""POST /v1/check: Eq. 6 per axis on wire-format constraint sets, and the rank test (Eq. 7)."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from service_helpers import assert_problem

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
FREE = [None, None]


def chain(positions: dict[int, list], *, tool="spatula", obj="pancake", linkage="cylindrical"):
    """A chain weighting exactly the axes given in ``positions`` (index → [lo, hi])."""
    return {
        "linkage": linkage,
        "tool": tool,
        "object": obj,
        "positions": [positions.get(i, FREE) for i in range(6)],
        "weights": [1 if i in positions else 0 for i in range(6)],
    }


def check(client, *chains, **extra):
    response = client.post(
        "/v1/check", json={"steps": [{"name": "s", "chains": list(chains)}], **extra}
    )
    assert response.status_code == 200, response.text
    return response.json()


def test_disjoint_ranges_on_a_weighted_axis_conflict(client):
    below, above = chain({2: [None, -0.01]}), chain({2: [0.15, None]})
    answer = check(client, below, above)
    assert answer["compatible"] is False
    (step,) = answer["steps"]
    (conflict,) = step["conflicts"]
    assert conflict["axis"] == "height"
    assert conflict["kind"] == "position"
    assert conflict["ranges"] == [[None, -0.01], [0.15, None]]
    assert len(step["chains"]) == 2  # a conflicting chain is left unmerged


def test_an_unweighted_axis_never_conflicts(client):
    below = chain({2: [None, -0.01]})
    above = chain({1: [0.0, 0.05]})
    above["positions"][2] = [0.15, None]  # disjoint, but this side does not weight it
    answer = check(client, below, above)
    assert answer["compatible"] is True
    (merged,) = answer["steps"][0]["chains"]
    assert merged["weights"] == [0, 1, 1, 0, 0, 0]  # important if either is
    assert merged["positions"][2] == [None, -0.01]  # the free side contributes no range
    assert merged["positions"][1] == [0.0, 0.05]


def test_overlapping_ranges_merge_into_their_intersection(client):
    answer = check(client, chain({1: [0.0, 0.05], 2: [-0.1, 0.1]}), chain({2: [0.0, 0.3]}))
    (merged,) = answer["steps"][0]["chains"]
    assert merged["positions"][2] == [0.0, 0.1]
    assert merged["positions"][1] == [0.0, 0.05]


def test_chains_on_different_frames_are_not_compared_by_eq6(client):
    answer = check(client, chain({2: [None, -0.01]}), chain({2: [0.15, None]}, obj="oven"))
    assert answer["compatible"] is True
    assert len(answer["steps"][0]["chains"]) == 2
    assert "rank_tests" not in answer["steps"][0]  # not asked for


def test_force_ranges_conflict_too(client):
    a, b = chain({2: [None, None]}), chain({2: [None, None]})
    a["forces"] = [FREE, FREE, [5.0, 10.0], FREE, FREE, FREE]
    b["forces"] = [FREE, FREE, [-10.0, -5.0], FREE, FREE, FREE]
    (conflict,) = check(client, a, b)["steps"][0]["conflicts"]
    assert (conflict["axis"], conflict["kind"]) == ("height", "force")


def test_a_translation_can_be_checked_as_it_was_answered(client):
    text = (EXAMPLES / "pancake.plan").read_text(encoding="utf-8")
    translation = client.post("/v1/translate", json={"text": text}).json()
    answer = client.post("/v1/check", json=translation)
    assert answer.status_code == 200, answer.text
    checked = answer.json()["steps"]
    assert [s["name"] for s in checked] == [s["name"] for s in translation["steps"]]
    for mine, theirs in zip(checked, translation["steps"], strict=True):
        assert mine["compatible"] == theirs["compatible"]
        assert mine["chains"] == theirs["chains"]  # already merged: merging again is a no-op


def test_the_sources_give_conflicts_their_names(client):
    translation = client.post(
        "/v1/translate",
        json={"triples": [["move under", "spatula", "pancake"], ["lift", "spatula", "pancake"]]},
    ).json()
    (step,) = translation["steps"]
    chains = step["chains"]
    # Narrow the lift above the under constraint's height range to force a conflict.
    forged = copy.deepcopy(chains[0])
    forged["positions"][2] = [1.0, 2.0]
    forged["sources"][0]["name"] = "forged"
    answer = check(client, chains[0], forged)
    names = answer["steps"][0]["conflicts"][0]["constraints"]
    assert ["forged"] in names


@pytest.mark.parametrize(
    ("mutate", "where"),
    [
        (lambda c: c["positions"].__setitem__(2, [0.5, 0.1]), "lo 0.5 > hi 0.1"),
        (lambda c: c["positions"].append(FREE), "positions"),
        (lambda c: c["weights"].__setitem__(0, 2), "weights"),
        (lambda c: c["weights"].__setitem__(2, True), "weights"),  # a boolean is not 1
        (lambda c: c["positions"].__setitem__(2, ["0.1", None]), "positions"),  # nor "0.1" 0.1
        (lambda c: c.__setitem__("priority", 1.0), "priority"),  # nor 1.0 an integer
        (lambda c: c.__setitem__("linkage", "conical"), "linkage"),
        (lambda c: c.__setitem__("axes", ["x", "y", "z", "roll", "pitch", "yaw"]), "axes"),
        (lambda c: c["positions"].__setitem__(0, [1.0]), "positions"),
        (lambda c: c["positions"].__setitem__(0, ["a", 1.0]), "positions"),
        (lambda c: c.__setitem__("tool", ""), "tool"),
        (lambda c: c.__setitem__("colour", "red"), "colour"),
    ],
)
def test_invalid_chains_are_422_with_the_location(client, mutate, where):
    bad = chain({2: [None, 0.0]})
    mutate(bad)
    response = client.post("/v1/check", json={"steps": [{"name": "s", "chains": [bad]}]})
    problem = assert_problem(response, 422, "invalid-request")
    assert where in problem["detail"] or any(
        where in e["location"] or where in e["msg"] for e in problem["errors"]
    ), problem


def test_a_step_needs_chains(client):
    assert_problem(
        client.post("/v1/check", json={"steps": [{"name": "s", "chains": []}]}),
        422,
        "invalid-request",
    )
    assert_problem(client.post("/v1/check", json={"steps": []}), 422, "invalid-request")


def test_the_rank_test_finds_what_the_execution_finds(client):
    """The check's Eq. 7 findings equal those of the execution report (same samples, seed)."""
    text = (EXAMPLES / "pancake.plan").read_text(encoding="utf-8")
    translation = client.post("/v1/translate", json={"text": text}).json()
    checked = client.post(
        "/v1/check", json={**translation, "rank_test": True, "samples": 4, "seed": 3}
    )
    assert checked.status_code == 200, checked.text
    answer = checked.json()
    assert answer["robot"] == "lwr4_spatula" and answer["scene"] == "pancake"
    executed = client.post(
        "/v1/execute",
        json={
            "text": text,
            "options": {"dt": 0.02, "step_timeout": 2.0, "rank_samples": 4, "seed": 3},
        },
    ).json()["report"]
    for step, report in zip(answer["steps"], executed["steps"], strict=True):
        assert step["rank_tests"] == report["rank_test"]
    approach = answer["steps"][0]["rank_tests"]
    assert len(approach) == 3  # cp (oven), ch (world), cn (pancake): three object pairs
    for finding in approach:
        assert finding["samples"] == 4
        assert 0.0 <= finding["conflict_fraction"] <= 1.0


def test_an_incompatible_step_skips_the_rank_test(client):
    answer = check(
        client, chain({2: [None, -0.01]}), chain({2: [0.15, None]}), rank_test=True, samples=2
    )
    (step,) = answer["steps"]
    assert step["rank_tests"] is None
    assert "incompatible" in step["rank_test_skipped"]


def test_too_many_samples_are_refused(make_client):
    client = make_client(max_rank_samples=8)
    response = client.post(
        "/v1/check",
        json={
            "steps": [{"name": "s", "chains": [chain({2: [0, 1]})]}],
            "samples": 9,
            "rank_test": True,
        },
    )
    problem = assert_problem(response, 422, "limit-exceeded")
    assert (problem["limit"], problem["requested"]) == (8, 9)


def test_samples_are_not_limited_without_a_rank_test(make_client):
    # The default `samples` (32) asks for no work when nothing is sampled.
    client = make_client(max_rank_samples=8)
    assert check(client, chain({2: [0, 1]}))["compatible"] is True
    assert check(client, chain({2: [0, 1]}), samples=1000)["compatible"] is True


def test_a_robot_outside_the_robots_folder_is_refused_with_the_known_ones(client, tmp_path):
    outside = tmp_path / "evil.urdf"
    outside.write_text("<robot name='evil'/>")
    for name in (str(outside), "../robots/../../etc/passwd", "lwr4_spatula.txt", "nope.urdf"):
        response = client.post(
            "/v1/check",
            json={"steps": [{"name": "s", "chains": [chain({2: [0, 1]})]}], "robot": name},
        )
        problem = assert_problem(response, 422, "robot-not-allowed")
        assert problem["known"] == ["lwr4_spatula.urdf"]


def test_an_invalid_inline_scene_is_a_422_naming_the_field(client):
    response = client.post(
        "/v1/check",
        json={"steps": [{"name": "s", "chains": [chain({2: [0, 1]})]}], "scene": {"name": 3}},
    )
    problem = assert_problem(response, 422, "invalid-scene")
    assert "robot" in problem["detail"]  # the missing field is named


def test_an_unknown_frame_in_the_scene_is_a_422(client):
    response = client.post(
        "/v1/check",
        json={
            "steps": [
                {
                    "name": "s",
                    "chains": [
                        chain({2: [0, 1]}, tool="ladle"),
                        chain({4: [-0.2, 0.2]}, tool="ladle", obj="oven"),
                    ],
                }
            ],
            "rank_test": True,
            "samples": 2,
        },
    )
    problem = assert_problem(response, 422)
    assert "ladle" in problem["detail"]


def test_hard_axes_go_through_the_wire_and_must_be_weighted(client):
    hard = chain({2: [0.0, 0.1]}) | {"hard": [0, 0, 1, 0, 0, 0]}
    (step,) = check(client, hard)["steps"]
    assert step["chains"][0]["hard"] == [0, 0, 1, 0, 0, 0]
    unweighted = chain({2: [0.0, 0.1]}) | {"hard": [1, 0, 1, 0, 0, 0]}
    response = client.post("/v1/check", json={"steps": [{"name": "s", "chains": [unweighted]}]})
    assert_problem(response, 422, "invalid-request")
    assert "weight 0" in response.text


def test_a_hard_step_member_of_a_triples_plan_translates_to_hard_axes(client):
    body = {
        "triples": [["keep over", "spatula", "oven"], ["flip", "spatula"]],
        "steps": [{"name": "flip", "constraints": [{"constraint": 0, "hard": True}, 1]}],
    }
    response = client.post("/v1/translate", json=body)
    assert response.status_code == 200, response.text
    chains = {c["object"]: c for c in response.json()["steps"][0]["chains"]}
    assert chains["oven"]["hard"] == chains["oven"]["weights"]
    assert "hard" not in chains["world"]


def test_completion_precisions_and_control_gains_go_through_and_merge(client):
    """The per-axis fields the ontology's rules give (completionPrecision, controlGain) are
    accepted on a chain and merged: the stricter precision, the faster gain."""
    first = chain({1: [0.0, 0.05]}) | {
        "completion_precisions": [None, 0.005, None, None, None, None],
        "control_gains": [None, 12.0, None, None, None, None],
    }
    second = chain({1: [0.0, 0.1]}) | {"completion_precisions": [None, 0.002] + [None] * 4}
    (merged,) = check(client, first, second)["steps"][0]["chains"]
    assert merged["completion_precisions"] == [None, 0.002, None, None, None, None]
    assert merged["control_gains"] == [None, 12.0, None, None, None, None]
    plain = check(client, chain({1: [0.0, 0.05]}))["steps"][0]["chains"][0]
    assert "completion_precisions" not in plain and "control_gains" not in plain


def test_a_zero_control_gain_is_a_clear_error(client):
    bad = chain({1: [0.0, 0.05]}) | {"control_gains": [None, 0.0, None, None, None, None]}
    response = client.post("/v1/check", json={"steps": [{"name": "s", "chains": [bad]}]})
    assert response.status_code in (400, 422), response.text
    assert "control_gains" in response.text
