"""Variables that name an object through other variables: a cycle, or a chain too long, is an
instruction ignored with the reason (never an endless recursion), a short chain is followed."""

from __future__ import annotations

import pytest
from symbolink.grammar import parse_text
from symbolink.kb import translate_plan
from symbolink.kb.bindings import MAX_VARIABLE_DEPTH


def _chain_of(links: int) -> str:
    """lift ?a0, with ?a_k = (an object (name ?a_k+1)) and ?a_links = pancake."""
    bindings = " ".join(f"(p{i} ?a{i} = (an object (name ?a{i + 1})))" for i in range(links))
    return f"(perform (an action (type lift) (object ?a0) {bindings} (end ?a{links} = pancake)))"


@pytest.mark.parametrize(
    "text",
    [
        "(perform (an action (type lift) (object ?a = (an object (name ?a)))))",
        "(perform (an action (type lift) (object ?a) (x ?a = (an object (name ?b)))"
        " (y ?b = (an object (name ?a)))))",
        "(perform (an action (type push) (object (an object-part (part-of ?w) (type blade)))"
        " (w ?w = (an object-part (part-of ?w) (type blade)))"
        " (destination (a location (under pancake)))))",
    ],
    ids=["itself", "two-variables", "part-of-itself"],
)
def test_a_variable_defined_in_terms_of_itself_is_ignored_with_the_reason(kb, text):
    translation = translate_plan(parse_text(text), kb)
    (ignored,) = translation.ignored
    assert "is defined in terms of itself" in ignored.reason
    assert ignored.span.line == 1
    assert all(not step.chains for step in translation.steps)


def test_a_chain_of_variables_is_followed_up_to_the_limit(kb):
    for links in (1, MAX_VARIABLE_DEPTH - 1):
        translation = translate_plan(parse_text(_chain_of(links)), kb)
        assert translation.ignored == (), (links, translation.ignored)
        (chain,) = translation.steps[0].chains
        assert chain.object == "world" and chain.tool == "pancake"  # lift ?a0 = the pancake


def test_a_chain_of_variables_longer_than_the_limit_is_ignored_not_a_recursion_error(kb):
    for links in (MAX_VARIABLE_DEPTH + 1, 2000):  # 2,000 links: ~80 KB, far past Python's stack
        translation = translate_plan(parse_text(_chain_of(links)), kb)
        (ignored,) = translation.ignored
        assert f"more than {MAX_VARIABLE_DEPTH} variables" in ignored.reason, links
