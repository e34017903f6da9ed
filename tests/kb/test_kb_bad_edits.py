"""What a knowledge engineer's edit can break, refused naming the entity (or cleaned up): a
NaN or infinite size, a blank symbolName, a HermiT run that fails or does not end."""

from __future__ import annotations

import math
import tempfile

import pytest
import rdflib
from owlready2 import reasoning as owlready_reasoning
from rdflib import Literal
from rdflib.namespace import XSD
from symbolink.kb import InconsistentOntologyError, OntologyLoadError, ReasonerError, load_knowledge

SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")


def _set(graph: rdflib.Graph, subject, prop, value) -> None:
    graph.remove((subject, prop, None))
    graph.add((subject, prop, value))


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
def test_a_size_that_is_not_finite_names_the_object_and_the_size(owl_copy, edit_owl, value):
    radius = Literal(value, datatype=XSD.double)
    edit_owl(owl_copy, lambda g: _set(g, SL.pancake, SL.radius, radius))
    with pytest.raises(OntologyLoadError) as info:
        load_knowledge(owl_copy, use_cache=False)
    assert "radius of 'pancake' is NaN or infinite; give a finite number" in str(info.value)
    assert "Exception" not in str(info.value) and "at org." not in str(info.value)


def test_a_blank_symbol_name_is_refused_naming_the_entity(owl_copy, edit_owl):
    edit_owl(owl_copy, lambda g: _set(g, SL.pancake, SL.symbolName, Literal("   ")))
    with pytest.raises(OntologyLoadError) as info:
        load_knowledge(owl_copy, use_cache=False)
    assert "symbolink.owl#pancake is '   ', blank" in str(info.value)
    assert "remove it to use 'pancake'" in str(info.value)


def test_a_failed_hermit_run_leaves_no_temporary_file(owl_copy, edit_owl, tmp_path, monkeypatch):
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))  # where owlready2's copy goes
    edit_owl(owl_copy, lambda g: g.add((SL.pancake, SL.hasSymmetry, SL.noSymmetry)))
    for _ in range(2):
        with pytest.raises(InconsistentOntologyError):
            load_knowledge(owl_copy, use_cache=False)
    assert sorted(p.name for p in scratch.iterdir()) == []


def test_a_hermit_run_that_does_not_end_in_time_is_stopped_and_said(owl_copy, monkeypatch):
    bounded = {**owlready_reasoning._subprocess_kargs, "timeout": 0.01}
    monkeypatch.setattr(owlready_reasoning, "_subprocess_kargs", bounded)
    with pytest.raises(ReasonerError) as info:
        load_knowledge(owl_copy, use_cache=False)
    assert "HermiT did not finish within 0.01 s" in str(info.value)
    assert "individuals); make the ontology smaller" in str(info.value)
