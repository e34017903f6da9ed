"""Grammar fuzzing: valid texts read as the AST they were built with and survive a round trip
through ``format_plan``; every other input is read or refused with a located GrammarError —
never another exception, never a hang.

The generators are ``scripts/fuzz_grammar.py``'s (the ``fuzz`` fixture); hypothesis supplies
their random source (``st.randoms``), so failures shrink, and each run explores new examples
(a failure prints the ``@reproduce_failure`` line that replays it). The edges are also pinned
one by one below. The script runs the same checks on 100,000 inputs.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from symbolink.core.designator import Form, Number
from symbolink.grammar import MAX_BYTES, MAX_DEPTH, GrammarError, format_plan, parse_text

FUZZ = settings(
    max_examples=300,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
    print_blob=True,  # a failure prints the @reproduce_failure line that replays it
)
randoms = st.randoms(use_true_random=False)


def small(fuzz, rng, depth: int = 3, width: int = 3):
    """A generator with small bounds, so that hypothesis' choice sequence stays short."""
    return fuzz.Generator(rng, depth=depth, width=width, atom=6)


def assert_clean(outcome) -> None:
    assert outcome.kind != "other", outcome.problems
    assert not outcome.problems, outcome.problems


# -- valid texts -----------------------------------------------------------------------------------
@FUZZ
@given(rng=randoms)
def test_bare_instructions_read_as_built_and_round_trip(fuzz, rng):
    text, expected, sources = small(fuzz, rng).bare()
    outcome = fuzz.read(text)  # read() also prints, re-reads and compares
    assert_clean(outcome)
    assert outcome.kind == "parsed"
    assert outcome.plan == expected
    assert [i.text for i in outcome.plan.steps[0].instructions] == sources
    again = parse_text(format_plan(outcome.plan))
    assert again == expected


@FUZZ
@given(rng=randoms)
def test_plans_read_as_built_and_round_trip(fuzz, rng):
    text, expected = small(fuzz, rng, depth=1, width=2).plan()
    outcome = fuzz.read(text)
    assert_clean(outcome)
    assert outcome.plan == expected
    assert parse_text(format_plan(outcome.plan)) == expected


def test_the_generators_cover_what_they_claim(fuzz):
    """Guard against a generator that silently stopped producing some construct."""
    import random

    gen = fuzz.Generator(random.Random(3))
    texts = [gen.bare()[0] for _ in range(200)] + [gen.plan()[0] for _ in range(100)]
    joined = "\n".join(texts)
    for needle in ("(perform", "(an action", "(and", " = ", "\\n", '\\"', "e-", "-", ";", "\r\n"):
        assert needle in joined, needle
    assert any(ord(c) > 0x3000 for c in joined)  # CJK letters
    assert "(priority" in joined and "(context" in joined and "(constraint" in joined


# -- invalid and odd texts -------------------------------------------------------------------------
@FUZZ
@given(rng=randoms)
def test_mutated_texts_are_read_or_refused_with_a_position(fuzz, rng):
    gen = small(fuzz, rng)
    base = gen.bare()[0] if rng.random() < 0.7 else small(fuzz, rng, depth=1, width=2).plan()[0]
    assert_clean(fuzz.read(fuzz.mutate(rng, base)))


@FUZZ
@given(text=st.text(alphabet=st.characters(codec=None), max_size=200))
def test_arbitrary_text_is_read_or_refused_with_a_position(fuzz, text):
    """Any code points, lone surrogates and controls included."""
    assert_clean(fuzz.read(text))


@FUZZ
@given(
    text=st.text(
        alphabet=st.sampled_from("()'\",;=?\\ \t\r\n\x00\ud800a1.e-+é"), min_size=0, max_size=120
    )
)
def test_punctuation_soup_is_read_or_refused_with_a_position(fuzz, text):
    assert_clean(fuzz.read(text))


@settings(FUZZ, max_examples=100)
@given(rng=randoms)
def test_random_bytes_through_parse_file(fuzz, rng, tmp_path_factory):
    path = tmp_path_factory.mktemp("bytes") / "input.plan"
    base = small(fuzz, rng).bare()[0]
    assert_clean(fuzz.read_bytes(fuzz.random_bytes(rng, base), str(path)))


@settings(FUZZ, max_examples=150)
@given(rng=randoms)
def test_extreme_texts_are_read_or_refused_with_a_position(fuzz, rng):
    """Deep nesting, huge atoms, NUL, surrogates, CR line ends, a BOM (random mix)."""
    base = small(fuzz, rng).bare()[0]
    assert_clean(fuzz.read(fuzz.extreme(rng, base)))


# -- the edges, one by one -------------------------------------------------------------------------
def timed(text: str, **limits):
    """The plan or the GrammarError, and None where the time used to be (no test times)."""
    try:
        return parse_text(text, **limits), None
    except GrammarError as error:
        return error, None


@pytest.mark.parametrize("depth", [MAX_DEPTH + 1, 1000, 10_000])
def test_deep_nesting_is_refused_at_the_first_paren_too_deep(depth):
    text = "(perform (an action (type lift)\n  " + "(x " * depth + ")" * depth + "))"
    error, _ = timed(text)
    assert isinstance(error, GrammarError)  # no clock: speed is scripts/fuzz_grammar.py's
    # the first '(' beyond MAX_DEPTH: perform, an and (x ...)s; line 2, after two spaces
    assert (error.line, error.column) == (2, 3 + 3 * (MAX_DEPTH - 2))
    assert f"deeper than {MAX_DEPTH}" in error.message


def test_nesting_at_the_limit_is_read():
    depth = MAX_DEPTH - 2  # perform and the designator take two levels
    plan, _ = timed("(perform (an action (type lift) " + "(x " * depth + ")" * depth + "))")
    node = plan.steps[0].instructions[0].instruction.action.properties[1]
    for _ in range(depth - 1):
        (node,) = node.values if hasattr(node, "values") else node.args
        assert isinstance(node, Form) and node.head == "x"


@pytest.mark.parametrize(
    "text",
    [
        "(" * 10_000,
        ")" * 10_000,
        "(" * 10_000 + "'",
        '(perform (an action (type lift) (note "' + "(" * 10_000 + '")))',
        "; " + "(" * 10_000 + "\n('lift',)",
    ],
    ids=["open", "close", "open-then-quote", "in-a-string", "in-a-comment"],
)
def test_ten_thousand_parens_anywhere(fuzz, text):
    assert_clean(fuzz.read(text))


def test_parens_in_strings_and_comments_do_not_count_as_nesting():
    plan, _ = timed('(perform (an action (type lift) (note "' + "(" * 10_000 + '")))')
    assert plan.steps[0].instructions[0].instruction.action.properties[1].values[0].value == (
        "(" * 10_000
    )


@pytest.mark.parametrize(
    "atom",
    [
        "a" * 200_000,
        '"' + "s" * 200_000 + '"',
        "?" + "v" * 200_000,
        "1." + "5" * 200_000,
        "1" * 300,
    ],
    ids=["symbol", "string", "variable", "decimal", "integer-300-digits"],
)
def test_very_long_atoms_are_read(fuzz, atom):
    outcome = fuzz.read(f"(perform (an action (type lift) (at {atom})))")
    assert_clean(outcome)
    assert outcome.kind == "parsed"


@pytest.mark.parametrize("digits", [309, 400, 4300, 4301, 100_000])
def test_an_integer_too_large_for_a_float_is_a_located_grammar_error(digits):
    """BUG (grammar/designator.py ``_number``): an integer literal of 309+ digits raises
    OverflowError (``math.isfinite`` of a huge int), one of 4301+ digits ValueError (Python's
    int-string conversion limit) — instead of ``GrammarError: number ... is too large``
    like ``1e999``."""
    text = "(perform (an action (type lift) (height " + "9" * digits + ")))"
    with pytest.raises(GrammarError) as info:
        parse_text(text)
    assert (info.value.line, info.value.column) == (1, 41)
    assert "too large" in info.value.message


def test_an_integer_of_300_digits_keeps_its_value():
    plan = parse_text("(perform (an action (type lift) (height " + "9" * 300 + ")))")
    (number,) = plan.steps[0].instructions[0].instruction.action.properties[1].values
    assert isinstance(number, Number) and number.value == int("9" * 300)


def test_input_over_the_size_limit_is_refused_quickly():
    error, _ = timed("(perform (an action (type " + "a" * MAX_BYTES + ")))")
    assert isinstance(error, GrammarError)  # no clock: speed is scripts/fuzz_grammar.py's
    assert f"the limit is {MAX_BYTES}" in error.message


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("('lift',\x00 'spatula')", (1, 9)),
        ("(perform\r\n  (an action\r\n    (type \x00lift)))", (3, 11)),
        ("('lift', \ud800)", (1, 10)),
        ("(perform\n\t(an action\n\t\t(type lift) ?))", (3, 15)),
        ("(perform\r(an action (type lift) ,))", (1, 33)),  # a lone CR does not end a line
        ("\ufeff('lift',)", (1, 1)),  # parse_text gets text: a BOM is a character
    ],
    ids=["nul", "nul-crlf", "lone-surrogate", "tabs", "cr-only", "bom"],
)
def test_odd_characters_are_reported_where_they_are(text, where):
    error, _ = timed(text)
    assert isinstance(error, GrammarError)
    assert (error.line, error.column) == where
    assert str(error)  # the message with its caret line prints


def test_nul_and_surrogates_inside_strings_are_just_characters():
    plan, _ = timed('(perform (an action (note "a\x00b\ud800c")))')
    value = plan.steps[0].instructions[0].instruction.action.properties[0].values[0].value
    assert value == "a\x00b\ud800c"
    assert parse_text(format_plan(plan)) == plan


def test_crlf_and_tabs_give_the_same_ast_as_lf():
    text = "(perform (an action\n\t(type push)\n\t(object (an object (type spatula)))))\n"
    lf, _ = timed(text)
    crlf, _ = timed(text.replace("\n", "\r\n"))
    assert lf == crlf


def test_a_deep_plan_read_with_a_raised_limit_prints_or_says_why():
    """BUG (grammar/printer.py): ``format_plan`` recurses once per nesting level, so a plan
    read with ``parse_text(..., max_depth=1000)`` (which reads fine) raises RecursionError
    when printed. It should print (iteratively) or raise GrammarError saying the plan is
    nested too deeply to print."""
    depth = 1000
    plan = parse_text(
        "(perform (an action (type lift) " + "(x " * depth + ")" * depth + "))",
        max_depth=depth + 2,
    )
    try:
        printed = format_plan(plan)
    except GrammarError:
        return
    assert printed.count("(x") == depth
