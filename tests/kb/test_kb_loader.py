"""load_knowledge: edits on disk take effect, bad files are refused, the snapshot cache."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest
import rdflib
from rdflib import Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS
from symbolink.core import Ignored, UnknownNameError
from symbolink.core.designator import NamedInstruction, Triple
from symbolink.kb import (
    InconsistentOntologyError,
    OntologyLoadError,
    load_knowledge,
    translate_instruction,
)
from symbolink.kb import cache as cache_module
from symbolink.kb import loader as loader_module
from symbolink.kb.cache import CACHE_ENV, default_cache_dir
from symbolink.kb.snapshot import COMPILER_VERSION

SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")
FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "ontologies"
XSD_STRING = rdflib.namespace.XSD.string


@pytest.fixture
def cold_loads(monkeypatch):
    """Counts how often the cold path (parse + HermiT + compile) runs."""
    calls = []
    original = loader_module.compile_bytes

    def counting(*args, **kwargs):
        calls.append(args[1])
        return original(*args, **kwargs)

    monkeypatch.setattr(loader_module, "compile_bytes", counting)
    return calls


@pytest.fixture
def seeded(kb, tmp_path):
    """A cache directory already holding the bundled ontology's snapshot (so a copy of the
    bundled file loads warm, without running HermiT again)."""
    directory = tmp_path / "cache"
    assert cache_module.write(directory, kb) is not None
    return directory


def add_phrase(graph: rdflib.Graph) -> None:
    graph.add((SL.under, SL.movePhrase, Literal("scoot under", datatype=XSD_STRING)))


# -- an ontology changed on disk ---------------------------------------------------------------
def test_a_phrase_added_on_disk_takes_effect(kb, owl_copy, edit_owl, seeded, cold_loads):
    item = NamedInstruction(Triple("scoot under", "spatula", "pancake"))
    original = load_knowledge(owl_copy, cache_dir=seeded)
    assert cold_loads == []  # same bytes as the bundled file: a cache hit
    before = translate_instruction(item, original)
    assert isinstance(before, Ignored) and "unknown action 'scoot under'" in before.reason

    edit_owl(owl_copy, add_phrase)
    changed = load_knowledge(owl_copy, cache_dir=seeded)
    assert len(cold_loads) == 1  # the changed bytes missed the cache
    assert changed.digest != original.digest
    after = translate_instruction(item, changed)
    assert not isinstance(after, Ignored), after.reason
    assert after.sources[0].constraint.action == "under"
    assert changed.stats()["phrases"] == original.stats()["phrases"] + 1
    assert len(list(seeded.glob("kb-*.pickle"))) == 2


def test_an_inconsistent_ontology_is_refused_with_an_explanation(owl_copy, edit_owl):
    """pancake's class says rotational symmetry; hasSymmetry is functional and the two
    symmetry individuals are different."""
    edit_owl(owl_copy, lambda g: g.add((SL.pancake, SL.hasSymmetry, SL.noSymmetry)))
    with pytest.raises(InconsistentOntologyError) as info:
        load_knowledge(owl_copy, use_cache=False)
    explanation = info.value.explanation
    assert "pancake hasSymmetry noSymmetry" in explanation
    assert "Functional hasSymmetry" in explanation
    assert str(owl_copy) in info.value.message


def test_an_unsatisfiable_class_is_refused(owl_copy, edit_owl):
    def edit(g):
        weird = SL.RoundAndAngular
        g.add((weird, RDF.type, OWL.Class))
        g.add((weird, RDFS.subClassOf, SL.CylindricalObject))
        g.add((weird, RDFS.subClassOf, SL.CartesianObject))

    edit_owl(owl_copy, edit)
    with pytest.raises(InconsistentOntologyError, match="RoundAndAngular"):
        load_knowledge(owl_copy, use_cache=False)


def test_a_phrase_of_two_actions_is_refused(owl_copy, edit_owl):
    edit_owl(owl_copy, lambda g: g.add((SL.over, SL.movePhrase, Literal("lift"))))
    with pytest.raises(OntologyLoadError, match="'lift' names both"):
        load_knowledge(owl_copy, use_cache=False)


def test_axes_that_disagree_with_the_controller_are_refused(owl_copy, edit_owl):
    edit_owl(owl_copy, lambda g: g.remove((SL.yawAxis, SL.belongsToLinkage, SL.cartesian)))
    with pytest.raises(OntologyLoadError) as info:
        load_knowledge(owl_copy, use_cache=False)
    assert "cartesian linkage" in info.value.reason
    assert "x (0), y (1), z (2), roll (3), pitch (4), yaw (5)" in info.value.reason


# -- files that are not a usable ontology --------------------------------------------------------
def test_missing_file(tmp_path):
    path = tmp_path / "nope.owl"
    with pytest.raises(OntologyLoadError) as info:
        load_knowledge(path, use_cache=False)
    assert str(path) in info.value.message and "no such file" in info.value.reason


def test_directory(tmp_path):
    with pytest.raises(OntologyLoadError, match="directory"):
        load_knowledge(tmp_path, use_cache=False)


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"", "empty"),
        (b"this is not XML at all", "not well-formed Turtle: at line 1"),
        (b"@prefix x: <http://x#> .\nx:a x:b x:c .\n", "not a symbolink ontology"),
        (b"<rdf:RDF xmlns:rdf='http://www.w3.org/1999/02/22-rdf-syntax-ns#'>", "RDF/XML at line"),
        (b"<?xml version='1.0'?><ontology/>", "not rdf:RDF"),
    ],
    ids=["empty", "text", "turtle", "truncated-xml", "xml-not-rdf"],
)
def test_unusable_files_are_refused(tmp_path, content, expected):
    path = tmp_path / "bad.owl"
    path.write_bytes(content)
    with pytest.raises(OntologyLoadError, match=expected):
        load_knowledge(path, use_cache=False)


def test_truncated_file_is_refused_with_its_line(tmp_path, owl_path, cold_loads):
    data = owl_path.read_bytes()
    path = tmp_path / "truncated.owl"
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(OntologyLoadError) as info:
        load_knowledge(path, cache_dir=tmp_path / "cache")
    lines = data[: len(data) // 2].count(b"\n") + 1
    assert info.value.details["line"] == lines
    assert "truncated" in info.value.reason
    assert not (tmp_path / "cache").exists() or not list((tmp_path / "cache").iterdir())


def test_foreign_ontology_is_not_a_symbolink_ontology(tmp_path):
    with pytest.raises(OntologyLoadError, match="not a symbolink ontology") as info:
        load_knowledge(FIXTURES / "foreign.owl", use_cache=False)
    assert "Action" in info.value.reason


def test_remote_imports_are_refused_instead_of_downloaded(owl_copy, edit_owl):
    onto = URIRef("http://symbolink.dev/ontology/symbolink.owl")
    edit_owl(
        owl_copy, lambda g: g.add((onto, OWL.imports, URIRef("http://knowrob.org/kb/knowrob.owl")))
    )
    with pytest.raises(OntologyLoadError, match="is remote and symbolink never downloads"):
        load_knowledge(owl_copy, use_cache=False)


# -- the compiled-snapshot cache -------------------------------------------------------------------
def test_second_load_hits_the_cache_in_a_private_world(owl_copy, tmp_path, cold_loads):
    import owlready2

    ontologies_before = dict(owlready2.default_world.ontologies)
    onto_path_before = list(owlready2.onto_path)
    cache = tmp_path / "cache"
    first = load_knowledge(owl_copy, cache_dir=cache)
    assert len(cold_loads) == 1
    # the cold load used a private World and left owlready2's globals alone
    assert dict(owlready2.default_world.ontologies) == ontologies_before
    assert list(owlready2.onto_path) == onto_path_before

    second = load_knowledge(owl_copy, cache_dir=cache)
    assert len(cold_loads) == 1  # warm: no reasoning (its speed is bench/'s, not a test's)
    assert second == first
    assert second.stats() == first.stats()
    assert second.object("spatula.blade") == first.object("spatula.blade")

    other = tmp_path / "elsewhere.owl"
    other.write_bytes(owl_copy.read_bytes())
    moved = load_knowledge(other, cache_dir=cache)
    assert len(cold_loads) == 1  # the key is the bytes, not the path
    assert moved.source_path == str(other)


def test_corrupt_cache_entry_is_rebuilt(kb, owl_copy, seeded, cold_loads):
    (entry,) = seeded.glob("kb-*.pickle")
    entry.write_bytes(b"\x80\x05 definitely not a pickle")
    rebuilt = load_knowledge(owl_copy, cache_dir=seeded)
    assert len(cold_loads) == 1
    assert rebuilt == kb.with_source(str(owl_copy))
    with entry.open("rb") as handle:
        assert pickle.load(handle).digest == kb.digest  # rewritten, valid again


@pytest.mark.parametrize(
    "content",
    [pickle.dumps({"not": "a snapshot"}), b"", b"garbage"],
    ids=["foreign-object", "empty", "garbage"],
)
def test_unusable_cache_entries_are_ignored(kb, tmp_path, content):
    entry = cache_module.entry_path(tmp_path, kb.digest, COMPILER_VERSION)
    entry.write_bytes(content)
    assert cache_module.read(tmp_path, kb.digest, COMPILER_VERSION) is None


def test_cache_entry_of_another_compiler_version_is_not_used(kb, seeded):
    assert cache_module.read(seeded, kb.digest, COMPILER_VERSION) == kb
    assert cache_module.read(seeded, kb.digest, COMPILER_VERSION + "-next") is None


def test_use_cache_false_neither_reads_nor_writes(kb, owl_copy, seeded, monkeypatch):
    calls = []
    monkeypatch.setattr(loader_module, "compile_bytes", lambda *a, **k: calls.append(a) or kb)
    before = sorted(p.name for p in seeded.iterdir())
    load_knowledge(owl_copy, cache_dir=seeded, use_cache=False)
    assert len(calls) == 1  # did not read the seeded entry
    fresh = seeded.parent / "fresh"
    load_knowledge(owl_copy, cache_dir=fresh, use_cache=False)
    assert not fresh.exists()
    assert sorted(p.name for p in seeded.iterdir()) == before


def test_default_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "c"))
    assert default_cache_dir() == tmp_path / "c"
    monkeypatch.delenv(CACHE_ENV)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    assert default_cache_dir() == Path.home() / ".cache" / "symbolink"  # on Linux
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_dir() == tmp_path / "xdg" / "symbolink"


def test_warm_start_does_not_import_owlready2(owl_copy, seeded):
    cache = seeded
    script = (
        "import sys\n"
        "import symbolink.kb as kb\n"
        "assert 'owlready2' not in sys.modules, 'importing symbolink.kb imports owlready2'\n"
        f"k = kb.load_knowledge({str(owl_copy)!r}, cache_dir={str(cache)!r})\n"
        "assert 'owlready2' not in sys.modules, 'the warm path imports owlready2'\n"
        "print(len(k.actions))\n"
    )
    env = {**os.environ, CACHE_ENV: str(cache)}
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, env=env, check=False
    )
    assert result.returncode == 0, result.stderr
    assert int(result.stdout) == 30


def test_unknown_lookups_list_the_known_names(kb):
    with pytest.raises(UnknownNameError) as info:
        kb.object("spatual")
    assert info.value.suggestions[0] == "spatula"
    assert "spatula.blade" in info.value.known
