"""The answer writer (service/answers.py ``write_json``): pydantic-core writes the bytes unless
it would spell a value differently from Python's ``json``; either way the bytes are those of
``encode(model_dump())``, so an answer never depends on which writer ran."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from symbolink.core import Ignored
from symbolink.core.designator import Span
from symbolink.service import answers
from symbolink.service.answers import IgnoredOut, Out, write_json
from symbolink.service.pipeline import encode


class Sample(Out):
    numbers: list[float | None]
    text: str
    step: str | None = None


def python_bytes(model: Out) -> bytes:
    return encode(model.model_dump(exclude_defaults=True))


finite_or_not = st.floats(allow_nan=True, allow_infinity=True)
#: Magnitudes across the whole range, the small ones (where the spellings differ) often.
spread = st.builds(
    lambda mantissa, exponent: mantissa * 10.0**exponent,
    st.floats(-10, 10),
    st.integers(-320, 300),
)


@settings(max_examples=400, deadline=None)
@given(
    numbers=st.lists(st.one_of(finite_or_not, spread, st.none()), max_size=8),
    text=st.text(max_size=30),
)
def test_the_bytes_are_pythons_for_any_numbers_and_text(numbers, text):
    model = Sample(numbers=numbers, text=text)
    assert write_json(model) == python_bytes(model)


def test_both_writers_run():
    """pydantic-core writes ordinary answers; a number it spells otherwise (1e-05) or a lone
    surrogate goes to json.dumps; all three give Python's bytes."""
    calls = []
    original = answers.encode

    def counting(wire):
        calls.append(wire)
        return original(wire)

    answers.encode = counting
    try:
        cases = [
            (Sample(numbers=[0.25, 1e-12, 1e16], text="lift"), 0),
            (Sample(numbers=[1e-05], text="x"), 1),
            (Sample(numbers=[1.5e-07], text="x"), 1),
            (Sample(numbers=[1.0], text="bad \ud800 text"), 1),
        ]
        for model, python_calls in cases:
            before = len(calls)
            assert write_json(model) == python_bytes(model)
            assert len(calls) - before == python_calls, model
    finally:
        answers.encode = original
    assert write_json(cases[1][0]) == b'{"numbers":[1e-05],"text":"x"}'


def test_members_at_their_default_are_left_out():
    ignored = Ignored("('dance', 'spatula')", "unknown action 'dance'")
    assert IgnoredOut.wire_bytes(ignored) == (
        b'{"text":"(\'dance\', \'spatula\')","reason":"unknown action \'dance\'"}'
    )
    placed = Ignored("(dance)", "unknown", step="main", span=Span(3, 5, 3, 11))
    assert IgnoredOut.wire_of(placed) == {
        "text": "(dance)",
        "reason": "unknown",
        "step": "main",
        "line": 3,
        "column": 5,
    }


def test_non_finite_numbers_are_null_in_both_writers():
    model = Sample(numbers=[math.inf, -math.inf, math.nan], text="")
    assert write_json(model) == b'{"numbers":[null,null,null],"text":""}'
