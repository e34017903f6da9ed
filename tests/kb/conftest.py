"""Shared fixtures: the bundled KB, loaded (and reasoned on) once per session."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import rdflib
from symbolink.kb import KnowledgeBase, bundled_ontology_path, load_knowledge

SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")
FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "ontologies"


@pytest.fixture(scope="session")
def owl_path() -> Path:
    return bundled_ontology_path()


@pytest.fixture(scope="session")
def kb(tmp_path_factory: pytest.TempPathFactory) -> KnowledgeBase:
    """The bundled ontology, reasoned on once (cold: the cache is a fresh directory)."""
    return load_knowledge(cache_dir=tmp_path_factory.mktemp("kb-cache"))


@pytest.fixture(scope="session")
def graph(owl_path: Path) -> rdflib.Graph:
    """The shipped file's asserted triples (no reasoning)."""
    g = rdflib.Graph()
    g.parse(owl_path, format="xml")
    return g


@pytest.fixture
def owl_copy(tmp_path: Path, owl_path: Path) -> Path:
    """A private copy of the bundled ontology to modify."""
    target = tmp_path / "copy.owl"
    shutil.copyfile(owl_path, target)
    return target


def _edit_graph(path: Path, edit) -> Path:
    g = rdflib.Graph()
    g.parse(path, format="xml")
    edit(g)
    g.serialize(destination=path, format="xml")
    return path


@pytest.fixture
def edit_owl():
    """``edit_owl(path, edit)``: apply ``edit(graph)`` to the RDF/XML file at ``path`` with
    rdflib and save it back as RDF/XML."""
    return _edit_graph
