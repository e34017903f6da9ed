"""The requests ``scripts/fuzz_http.py`` sends: hypothesis strategies for paths, headers and bodies.

Bodies are arbitrary JSON (strings with lone surrogates and control characters, huge and tiny
floats, long integers, deep nesting), request-shaped JSON with such values in every field (plan
text from grammar fragments mixed with random characters, triples, steps, check chains, inline
scenes with extreme numbers), valid requests with one leaf replaced, and raw bytes.
:func:`requests` draws one ``(method, path, body, headers)``.
"""

from __future__ import annotations

import json
from typing import Any

from hypothesis import strategies as st

PATHS = ("/v1/translate", "/v1/check", "/v1/execute")
LISTINGS = ("/v1/kb/actions", "/v1/kb/objects", "/v1/kb/synonyms")


# -- values ---------------------------------------------------------------------------------------
#: Every code point, lone surrogates and control characters included.
ANY_CHAR = st.characters(min_codepoint=0, max_codepoint=0x10FFFF, exclude_categories=())
NASTY = st.sampled_from(
    ["\ud800", "\udfff", "\x00", "\x1b[2J", "\x07", "\u202e", "\ufeff", "\r\n", "\\", '"', "é"]
)
WORDS = st.sampled_from(
    [
        "lift", "flip", "move under", "keep horizontal", "point towards", "move next to",
        "keep over", "spatula", "spatula.blade", "pancake", "oven", "world", "dance", "",
    ]
)  # fmt: skip
TEXTS = st.one_of(
    st.text(ANY_CHAR, max_size=30), WORDS, st.builds("".join, st.lists(NASTY, max_size=5))
)
FLOATS = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from([1e308, -1e308, 5e-324, 0.0, -0.0, 1.7976931348623157e308]),
)
INTS = st.one_of(st.integers(-(2**70), 2**70), st.sampled_from([0, 1, -1, 10**40, 2**63]))
SCALARS = st.one_of(st.none(), st.booleans(), INTS, FLOATS, TEXTS)
JSON_VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(TEXTS, inner, max_size=4)),
    max_leaves=25,
)

# -- request-shaped bodies ------------------------------------------------------------------------
FRAGMENTS = st.sampled_from(
    [
        "(", ")", "'", '"', ",", ";", "\n", "(perform (an action (type lift) (object spatula)))",
        "('lift', 'spatula')", "(plan p ", "(step s ", "(constraint c ", "(context (tool ",
        "?x = ", "(a location (on oven))", "1e308", "-0", "nan", "inf",
    ]
)  # fmt: skip
PLAN_TEXT = st.builds("".join, st.lists(st.one_of(FRAGMENTS, TEXTS, NASTY), max_size=20))
TRIPLE = st.one_of(
    st.lists(WORDS, min_size=1, max_size=3),
    st.lists(st.one_of(WORDS, TEXTS, st.none()), min_size=0, max_size=4),
)
RANGE = st.lists(st.one_of(st.none(), FLOATS, INTS), min_size=1, max_size=3)


def _maybe(value: Any) -> Any:
    """Mostly a value of the field's type, sometimes any JSON value."""
    return st.one_of(value, value, value, JSON_VALUES)


CHAIN = st.fixed_dictionaries(
    {
        "linkage": _maybe(st.sampled_from(["cylindrical", "cartesian"])),
        "tool": _maybe(WORDS),
        "object": _maybe(WORDS),
        "positions": _maybe(st.lists(RANGE, min_size=6, max_size=6)),
        "weights": _maybe(st.lists(st.sampled_from([0, 1]), min_size=6, max_size=6)),
    },
    optional={"priority": _maybe(INTS), "forces": st.lists(RANGE, min_size=6, max_size=6)},
)
OPTIONS = st.fixed_dictionaries(
    {},
    optional={
        "dt": _maybe(FLOATS),
        "step_timeout": _maybe(st.sampled_from([0.05, 0.1, 0.5, 1e308])),
        "rank_samples": _maybe(st.integers(0, 10)),
        "seed": _maybe(INTS),
        "record_every": _maybe(FLOATS),
    },
)
SCENE = st.fixed_dictionaries(
    {
        "objects": st.dictionaries(
            WORDS,
            st.fixed_dictionaries(
                {},
                optional={
                    "position": st.lists(FLOATS, max_size=4),
                    "quaternion": st.lists(FLOATS, max_size=5),
                    "on": WORDS,
                    "shape": JSON_VALUES,
                },
            ),
            max_size=3,
        )
    },
    optional={"name": TEXTS, "robot": JSON_VALUES},
)
PLAN = st.one_of(
    st.fixed_dictionaries(
        {"text": PLAN_TEXT},
        optional={"context": _maybe(st.fixed_dictionaries({"tool_in_hand": _maybe(WORDS)}))},
    ),
    st.fixed_dictionaries(
        {"triples": st.lists(TRIPLE, min_size=1, max_size=6)},
        optional={
            "steps": st.lists(
                st.fixed_dictionaries(
                    {"name": TEXTS, "constraints": st.lists(st.integers(-1, 8), max_size=4)}
                ),
                max_size=3,
            ),
            "context": st.fixed_dictionaries({"tool_in_hand": _maybe(WORDS)}),
        },
    ),
)
SHAPED = {
    "/v1/translate": PLAN,
    "/v1/execute": st.builds(
        lambda plan, extra: {**plan, **extra},
        PLAN,
        st.fixed_dictionaries(
            {"options": OPTIONS}, optional={"scene": SCENE, "robot": _maybe(WORDS)}
        ),
    ),
    "/v1/check": st.fixed_dictionaries(
        {
            "steps": st.lists(
                st.fixed_dictionaries({"name": TEXTS, "chains": st.lists(CHAIN, max_size=4)}),
                max_size=3,
            )
        },
        optional={
            "rank_test": st.booleans(),
            "samples": _maybe(st.integers(1, 10)),
            "scene": SCENE,
            "robot": _maybe(WORDS),
        },
    ),
}

RAW = st.sampled_from(
    [
        b"", b"{", b"[" * 10_000 + b"]" * 10_000, b'{"text": NaN}', b'{"text": "x", "a": Infinity}',
        b'{"triples": [["lift", "spatula"]], "steps": [{"name": "s", "constraints": [1e999]}]}',
        b'{"text": ' + b"9" * 5000 + b"}", b'{"text": "\xff\xfe"}', b'{"text": "\\ud800"}',
        b'{"text": "(lift' + b"(" * 5000 + b'"}', b"null", b"[]", b'"text"', b'{"text": null}',
        b'{"scene": {"objects": {"x": {"quaternion": [1e308, 1e308, 0, 0]}}}, "text": "x"}',
    ]
)  # fmt: skip
CONTENT_TYPES = st.sampled_from(
    ["application/json", "application/json; charset=utf-8", "text/plain", "application/x+json", ""]
)


def _valid_bodies() -> dict[str, list[dict[str, Any]]]:
    from symbolink.service import examples

    fast = {"dt": 0.05, "step_timeout": 0.5, "rank_samples": 2}
    execute = [{**body, "options": fast} for body in examples.EXECUTE_REQUESTS]
    return {
        "/v1/translate": list(examples.TRANSLATE_REQUESTS),
        "/v1/execute": execute,
        "/v1/check": [
            {**b, "samples": 4} if "samples" in b else b for b in examples.CHECK_REQUESTS
        ],
    }


VALID = _valid_bodies()


def _leaves(value: Any, path: tuple = ()) -> list[tuple]:
    if isinstance(value, dict):
        return [path] + [leaf for k, v in value.items() for leaf in _leaves(v, (*path, k))]
    if isinstance(value, list):
        return [path] + [leaf for i, v in enumerate(value) for leaf in _leaves(v, (*path, i))]
    return [path]


def _replaced(value: Any, path: tuple, new: Any) -> Any:
    if not path:
        return new
    head, *rest = path
    copy = list(value) if isinstance(value, list) else dict(value)
    copy[head] = _replaced(value[head], tuple(rest), new)
    return copy


@st.composite
def mutated(draw, path: str) -> Any:
    """A valid body of ``path`` (the documented examples) with one or two places replaced:
    a string spliced with nasty characters, a number made extreme, any JSON value."""
    body = draw(st.sampled_from(VALID[path]))
    for _ in range(draw(st.integers(0, 2))):
        where = draw(st.sampled_from(_leaves(body)))
        old: Any = body
        for key in where:
            old = old[key]
        if isinstance(old, str):
            at = draw(st.integers(0, len(old)))
            new: Any = old[:at] + draw(st.one_of(NASTY, TEXTS)) + old[at:]
        elif isinstance(old, float | int) and not isinstance(old, bool):
            new = draw(st.one_of(FLOATS, INTS))
        else:
            new = draw(JSON_VALUES)
        body = _replaced(body, where, new)
    return body


@st.composite
def requests(draw) -> tuple[str, str, bytes | None, dict[str, str]]:
    """One request: (method, path, body, headers)."""
    if draw(st.integers(0, 19)) == 0:
        header = draw(st.sampled_from(["*", '"x"', "W/*", ", ,", '"' + "a" * 3000 + '"']))
        return "GET", draw(st.sampled_from(LISTINGS)), None, {"If-None-Match": header}
    path = draw(st.sampled_from(PATHS))
    kind = draw(st.integers(0, 9))
    if kind < 3:
        body = json.dumps(draw(mutated(path))).encode()  # ensure_ascii: surrogates as escapes
    elif kind < 6:
        body = json.dumps(draw(SHAPED[path])).encode()
    elif kind < 8:
        body = json.dumps(draw(JSON_VALUES)).encode()
    else:
        body = draw(RAW)
    content_type = "application/json" if kind < 8 else draw(CONTENT_TYPES)
    return "POST", path, body, {"content-type": content_type} if content_type else {}
