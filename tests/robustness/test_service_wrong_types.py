"""A wrong JSON type in every field of every request: a 422 problem naming the field.

Each request's body is built whole and valid once (the unchanged bodies are accepted), then one
field at a time gets a value of another JSON type; types are not coerced.
"""

from __future__ import annotations

import copy
import json
from typing import Any

import pytest
from service_fixtures import (
    assert_problem,
    bundled_scene_document,
    chain_body,
)

WRONG: dict[str, list[Any]] = {
    "str": [5, 1.5, True, [], {}],
    "float": ["1", True, [], {}],
    "int": ["1", True, 1.5, [], {}],
    "bool": ["true", 1, 0, [], {}],
    "list": ["x", 5, {}, True],
    "object": ["x", 5, [], True],
}

AXES = ["angle", "distance", "height", "roll", "pitch", "yaw"]


def _bases() -> dict[str, tuple[str, dict[str, Any]]]:
    source = {
        "action": "lift",
        "tool": "spatula",
        "object": "pancake",
        "mode": "move",
        "rules": [
            {"axis": "height", "relation": ">", "offset": 0.2, "tolerance": 0.0, "kind": "position"}
        ],
        "name": "x",
        "line": 1,
    }
    chain = chain_body(axes=AXES, forces=[[None, None]] * 6, priority=0, sources=[source])
    return {
        "translate": (
            "/v1/translate",
            {
                "triples": [["lift", "spatula"], ["keep horizontal", "spatula"]],
                "steps": [{"name": "s", "constraints": [0, {"constraint": 1, "priority": 1}]}],
                "context": {"tool_in_hand": "spatula"},
            },
        ),
        "text": ("/v1/translate", {"text": "(perform (an action (type lift) (object spatula)))"}),
        "execute": (
            "/v1/execute",
            {
                "triples": [["lift", "spatula"]],
                "robot": "lwr4_spatula.urdf",
                "scene": bundled_scene_document(),
                "options": {
                    "dt": 0.01,
                    "step_timeout": 0.1,
                    "record_every": 0.05,
                    "rank_samples": 2,
                    "seed": 1,
                },
            },
        ),
        "check": (
            "/v1/check",
            {
                "steps": [{"name": "s", "chains": [chain], "compatible": True, "conflicts": []}],
                "ignored": [],
                "rank_test": False,
                "samples": 4,
                "seed": 0,
            },
        ),
    }


C = ("steps", 0, "chains", 0)
FIELDS: list[tuple[str, tuple[Any, ...], str]] = [
    ("translate", ("triples",), "list"),
    ("translate", ("triples", 0), "list"),
    ("translate", ("triples", 0, 0), "str"),
    ("translate", ("triples", 0, 1), "str"),
    ("translate", ("steps",), "list"),
    ("translate", ("steps", 0), "object"),
    ("translate", ("steps", 0, "name"), "str"),
    ("translate", ("steps", 0, "constraints"), "list"),
    ("translate", ("steps", 0, "constraints", 0), "int"),
    ("translate", ("steps", 0, "constraints", 1, "constraint"), "int"),
    ("translate", ("steps", 0, "constraints", 1, "priority"), "int"),
    ("translate", ("context",), "object"),
    ("translate", ("context", "tool_in_hand"), "str"),
    ("text", ("text",), "str"),
    ("execute", ("robot",), "str"),
    ("execute", ("scene",), "object"),
    ("execute", ("options",), "object"),
    ("execute", ("options", "dt"), "float"),
    ("execute", ("options", "step_timeout"), "float"),
    ("execute", ("options", "record_every"), "float"),
    ("execute", ("options", "rank_samples"), "int"),
    ("execute", ("options", "seed"), "int"),
    ("execute", ("scene", "objects", "pancake", "position"), "list"),
    ("execute", ("scene", "objects", "pancake", "position", 0), "float"),
    ("execute", ("scene", "robot", "q_start", 0), "float"),
    ("execute", ("scene", "objects", "world", "gravity_aligned"), "bool"),
    ("check", ("steps",), "list"),
    ("check", ("steps", 0, "name"), "str"),
    ("check", ("steps", 0, "chains"), "list"),
    ("check", (*C,), "object"),
    ("check", ("steps", 0, "compatible"), "bool"),
    ("check", ("steps", 0, "conflicts"), "list"),
    ("check", (*C, "linkage"), "str"),
    ("check", (*C, "tool"), "str"),
    ("check", (*C, "object"), "str"),
    ("check", (*C, "axes"), "list"),
    ("check", (*C, "axes", 0), "str"),
    ("check", (*C, "positions"), "list"),
    ("check", (*C, "positions", 0), "list"),
    ("check", (*C, "positions", 0, 0), "float"),
    ("check", (*C, "forces", 2, 1), "float"),
    ("check", (*C, "weights"), "list"),
    ("check", (*C, "weights", 0), "int"),
    ("check", (*C, "priority"), "int"),
    ("check", (*C, "sources"), "list"),
    ("check", (*C, "sources", 0, "mode"), "str"),
    ("check", (*C, "sources", 0, "line"), "int"),
    ("check", (*C, "sources", 0, "rules", 0, "offset"), "float"),
    ("check", (*C, "sources", 0, "rules", 0, "tolerance"), "float"),
    ("check", ("rank_test",), "bool"),
    ("check", ("samples",), "int"),
    ("check", ("seed",), "int"),
    ("check", ("ignored",), "list"),
]


def _location(path: tuple[Any, ...]) -> str:
    text = "body"
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else f".{part}"
    return text


def _with(body: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    body = copy.deepcopy(body)
    target: Any = body
    for part in path[:-1]:
        target = target[part]
    target[path[-1]] = value
    return body


CASES = [
    pytest.param(request, path, value, id=f"{request}:{_location(path)}={json.dumps(value)}")
    for request, path, kind in FIELDS
    for value in WRONG[kind]
]


def test_the_unchanged_bodies_are_accepted(client):
    for name, (path, body) in _bases().items():
        response = client.post(path, json=body)
        assert response.status_code == 200, (name, response.text)


@pytest.mark.parametrize(("request_name", "path", "value"), CASES)
def test_a_wrong_type_in_any_field_is_422_naming_the_field(client, request_name, path, value):
    """JSON types are not coerced: `"1"` is not a number, `true` is not 1, `1` is not `true`
    (the OpenAPI document says integer, number, boolean, string)."""
    endpoint, base = _bases()[request_name]
    response = client.post(endpoint, json=_with(base, path, value))
    if path[0] == "scene" and len(path) > 1:  # the inline scene is validated as a scene file
        problem = assert_problem(response, 422, "invalid-scene")
        dotted = ".".join(str(part) for part in path[1:])
        assert dotted in problem["detail"], problem
        return
    problem = assert_problem(response, 422, "invalid-request")
    # pydantic puts the union member between the parts (`constraints[1].StepMember.constraint`)
    assert any(_names(e["loc"], ("body", *path)) for e in problem["errors"]), problem["errors"]


def _names(loc: list[Any], path: tuple[Any, ...]) -> bool:
    """``path`` is a subsequence of the error's ``loc`` that starts it."""
    rest = iter(loc)
    return loc[:1] == ["body"] and all(any(part == got for got in rest) for part in path)
