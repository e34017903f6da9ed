"""Examples shown in the OpenAPI document (requests, and answers as the service gave them)."""

from __future__ import annotations

from importlib import resources
from typing import Any

#: The paper's designator (push the spatula's blade under the pancake), as a planner sends it.
PANCAKE_DESIGNATOR = """(perform (an action
  (type push)
  (object (an object-part (part-of spatula) (type blade)))
  (destination ?loc = (a location (under pancake)))))"""

TRANSLATE_REQUESTS: list[dict[str, Any]] = [
    {"text": PANCAKE_DESIGNATOR},
    {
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
    },
    {"triples": [["lift"]], "context": {"tool_in_hand": "spatula"}},
]

EXECUTE_REQUESTS: list[dict[str, Any]] = [
    {
        "triples": [["keep horizontal", "spatula"], ["lift", "spatula"]],
        "options": {"dt": 0.01, "step_timeout": 10.0},
    }
]

#: The answer to ``{"triples": [["lift"]], "context": {"tool_in_hand": "spatula"}}`` with the
#: bundled ontology: lift = (height, >, 0.2, 0), and the half height of the spatula's acting part,
#: its blade (0.0015 m), counts (interval arithmetic): its centre must be 0.2015 m above the world.
TRANSLATION: dict[str, Any] = {
    "steps": [
        {
            "name": "main",
            "chains": [
                {
                    "linkage": "cylindrical",
                    "tool": "spatula",
                    "object": "world",
                    "axes": ["angle", "distance", "height", "roll", "pitch", "yaw"],
                    "positions": [
                        [None, None],
                        [None, None],
                        [0.2015, None],
                        [None, None],
                        [None, None],
                        [None, None],
                    ],
                    "forces": [[None, None]] * 6,
                    "weights": [0, 0, 1, 0, 0, 0],
                    "sources": [
                        {
                            "action": "lift",
                            "tool": "spatula",
                            "object": "world",
                            "mode": "move",
                            "rules": [
                                {"axis": "height", "relation": ">", "offset": 0.2, "tolerance": 0.0}
                            ],
                        }
                    ],
                }
            ],
            "compatible": True,
            "conflicts": [],
            "conflict_count": 0,
        }
    ],
    "ignored": [],
}

CHECK_REQUESTS: list[dict[str, Any]] = [
    {
        "steps": [
            {
                "name": "s1",
                "chains": [
                    {
                        "linkage": "cylindrical",
                        "tool": "spatula",
                        "object": "pancake",
                        "positions": [
                            [None, None],
                            [None, None],
                            [None, -0.01],
                            [None, None],
                            [None, None],
                            [None, None],
                        ],
                        "weights": [0, 0, 1, 0, 0, 0],
                    },
                    {
                        "linkage": "cylindrical",
                        "tool": "spatula",
                        "object": "pancake",
                        "positions": [
                            [None, None],
                            [None, None],
                            [0.15, None],
                            [None, None],
                            [None, None],
                            [None, None],
                        ],
                        "weights": [0, 0, 1, 0, 0, 0],
                    },
                ],
            }
        ]
    }
]

_FREE6 = [[None, None]] * 6


def _height_chain(lo: float | None, hi: float | None) -> dict[str, Any]:
    return {
        "linkage": "cylindrical",
        "tool": "spatula",
        "object": "pancake",
        "axes": ["angle", "distance", "height", "roll", "pitch", "yaw"],
        "positions": [
            [None, None],
            [None, None],
            [lo, hi],
            [None, None],
            [None, None],
            [None, None],
        ],
        "forces": _FREE6,
        "weights": [0, 0, 1, 0, 0, 0],
        "sources": [],
    }


#: The answer to the first of CHECK_REQUESTS: below and above at once is a height conflict.
CHECK_ANSWER: dict[str, Any] = {
    "steps": [
        {
            "name": "s1",
            "chains": [_height_chain(None, -0.01), _height_chain(0.15, None)],
            "compatible": False,
            "conflicts": [
                {
                    "axis": "height",
                    "kind": "position",
                    "ranges": [[None, -0.01], [0.15, None]],
                    "constraints": [[], []],
                    "message": "position of axis 'height': ? wants [-inf, -0.01], ? wants "
                    "[0.15, +inf]",
                }
            ],
            "conflict_count": 1,
        }
    ],
    "compatible": False,
}


def _held(constraint: str, mode: str) -> dict[str, Any]:
    return {
        "constraint": constraint,
        "mode": mode,
        "tool": "spatula",
        "object": "world",
        "held_at_start": True,
        "held_at_end": True,
        "held_throughout": True,
        "first_violation": None,
    }


_Q_START = [0.0, 0.0, 0.0, -1.5707963267948966, 0.0, 0.0, 1.5707963267948966]
#: The answer to EXECUTE_REQUESTS[0] with `"collisions": false` (no pairs checked): the height
#: already held at the start, hence the hint; no trajectory recorded.
EXECUTE_ANSWER: dict[str, Any] = {
    "ignored": [],
    "report": {
        "robot": "lwr4_spatula",
        "scene": "pancake",
        "dt": 0.01,
        "controller": "dls",
        "reached": True,
        "penetrations": 0,
        "steps": [
            {
                "name": "main",
                "reached": True,
                "time": 0.0,
                "reason": None,
                "cycles": 0,
                "chains": [
                    {
                        "label": "('horizontal', 'spatula', 'world') + "
                        "('lift', 'spatula', 'world')",
                        "tool": "spatula",
                        "object": "world",
                        "linkage": "cylindrical",
                        "priority": 0,
                        "satisfied": True,
                        "axes": [
                            {
                                "axis": "height",
                                "value": 0.2,
                                "range": [0.2015, None],
                                "satisfied": True,
                            }
                        ],
                    }
                ],
                "monitoring": [
                    _held("('horizontal', 'spatula', 'world')", "keep"),
                    _held("('lift', 'spatula', 'world')", "move"),
                ],
                "events": [
                    {
                        "kind": "hint",
                        "constraint": "('lift', 'spatula', 'world')",
                        "mode": "move",
                        "time": 0.0,
                        "message": "move constraint ('lift', 'spatula', 'world') already held "
                        "at the start of the step: there was nothing to move",
                    }
                ],
                "rank_test": [],
                "conflicts": [],
                "q_start": _Q_START,
                "q_end": _Q_START,
                "controller": "dls",
                "min_distance": None,
                "min_distances": [],
                "penetrations": [],
            }
        ],
        "q_final": _Q_START,
    },
}

PROBLEM: dict[str, Any] = {
    "type": "/problems/syntax-error",
    "title": "syntax error",
    "status": 422,
    "detail": "syntax error: unexpected ')'; expected one of: '(', end of input",
    "instance": "/v1/translate",
    "source": "<request>",
    "line": 1,
    "column": 34,
    "line_text": "(perform (an action (type lift))))",
    "expected": ["'('", "end of input"],
}


#: The bundled pancake plan (``examples/pancake.plan``): seven constraints, four steps.
PANCAKE_PLAN = resources.files("symbolink.examples").joinpath("pancake.plan").read_text("utf-8")

#: Named request examples per operation (OpenAPI ``examples``: Swagger UI offers them in a list).
NAMED_REQUESTS: dict[str, dict[str, dict[str, Any]]] = {
    "/v1/translate": {
        "paper-designator": {
            "summary": "The paper's designator: push the blade under the pancake",
            "value": {"text": PANCAKE_DESIGNATOR},
        },
        "triples": {
            "summary": "Triples (action, tool, object) grouped into two steps",
            "value": TRANSLATE_REQUESTS[1],
        },
        "plan": {
            "summary": "The pancake plan: seven constraints, four steps",
            "value": {"text": PANCAKE_PLAN},
        },
        "tool-in-hand": {
            "summary": "A one-word triple completed from the context",
            "value": TRANSLATE_REQUESTS[2],
        },
    },
    "/v1/execute": {
        "lift": {
            "summary": "Keep the spatula horizontal and lift it",
            "value": EXECUTE_REQUESTS[0],
        },
        "plan": {
            "summary": "The whole pancake plan, on the bundled robot and scene",
            "value": {"text": PANCAKE_PLAN},
        },
    },
    "/v1/check": {
        "translation": {
            "summary": "A /v1/translate answer, sent as it is",
            "value": CHECK_REQUESTS[0],
        },
    },
}
