"""The Protégé round trip: every accepted OWL syntax, local imports, catalogs, the cache key."""

from __future__ import annotations

import json
from pathlib import Path

import pyhornedowl
import pytest
import rdflib
from rdflib import URIRef
from rdflib.namespace import OWL
from symbolink.grammar import parse_text
from symbolink.kb import OntologyLoadError, load_knowledge, translate_plan
from symbolink.kb import loader as loader_module
from symbolink.kb.imports import MAX_IMPORT_DEPTH, read_closure
from symbolink.kb.syntaxes import ACCEPTED, detect
from symbolink.service.answers import TranslationOut

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ONTOLOGY_IRI = URIRef("http://symbolink.dev/ontology/symbolink.owl")
SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")

#: syntax name → (file name, writer): rdflib writes the RDF syntaxes, horned-owl the OWL ones.
WRITERS = {
    "RDF/XML": ("saved.owl", "rdflib", "xml"),
    "OWL/XML": ("saved.owl", "horned", "owx"),
    "N-Triples": ("saved.nt", "rdflib", "nt"),
    "Turtle": ("saved.owl", "rdflib", "turtle"),  # Protégé keeps .owl for every syntax
    "N3": ("saved.n3", "rdflib", "n3"),
    "TriG": ("saved.trig", "rdflib", "trig"),
    "JSON-LD": ("saved.jsonld", "rdflib", "json-ld"),
    "OWL Functional": ("saved.owl", "horned", "ofn"),
    "Manchester": ("saved.owl", "horned", "omn"),
}


def save_as(graph: rdflib.Graph, owl_path: Path, target: Path, syntax: str) -> Path:
    name, writer, fmt = WRITERS[syntax]
    path = target / name
    if writer == "rdflib":
        graph.serialize(destination=path, format=fmt)
    else:
        ontology = pyhornedowl.open_ontology_from_file(str(owl_path), "rdf")
        ontology.save_to_file(str(path), fmt)
    return path


def answers(kb) -> str:
    """Everything translate says about both example plans, as JSON."""
    wires = []
    for name in ("pancake.plan", "pancake_designators.plan"):
        plan = parse_text((EXAMPLES / name).read_text(encoding="utf-8"))
        wires.append(TranslationOut.wire_of(translate_plan(plan, kb)))
    return json.dumps(wires, sort_keys=True)


def test_every_syntax_is_listed_and_written():
    assert sorted(s.name for s in ACCEPTED) == sorted(WRITERS)


@pytest.mark.parametrize("syntax", list(WRITERS))
def test_the_bundled_ontology_saved_in_each_syntax_translates_identically(
    syntax, kb, graph, owl_path, tmp_path
):
    path = save_as(graph, owl_path, tmp_path, syntax)
    assert detect(path.read_bytes(), str(path)).name == syntax
    loaded = load_knowledge(path, use_cache=False)
    assert loaded.stats() == kb.stats()
    assert sorted(loaded.phrases) == sorted(kb.phrases)
    assert answers(loaded) == answers(kb)


def split_ontology(graph: rdflib.Graph, directory: Path, import_iri: str) -> Path:
    """The bundled ontology as two files: the objects' sizes in ``sizes.ttl`` (Turtle), the
    rest in ``main.owl`` (RDF/XML) importing it as ``import_iri``."""
    sizes = rdflib.Graph()
    rest = rdflib.Graph()
    size_properties = {SL.length, SL.width, SL.height, SL.radius}
    for triple in graph:
        (sizes if triple[1] in size_properties else rest).add(triple)
    sizes.serialize(destination=directory / "sizes.ttl", format="turtle")
    rest.add((ONTOLOGY_IRI, OWL.imports, URIRef(import_iri)))
    rest.serialize(destination=directory / "main.owl", format="xml")
    return directory / "main.owl"


@pytest.mark.parametrize("how", ["relative", "file-uri", "catalog"])
def test_a_local_import_is_resolved(how, kb, graph, tmp_path):
    sizes = tmp_path / "sizes.ttl"
    iri = {
        "relative": "sizes.ttl",
        "file-uri": sizes.absolute().as_uri(),
        "catalog": "http://example.org/ontologies/sizes.owl",
    }[how]
    main = split_ontology(graph, tmp_path, iri)
    if how == "catalog":
        (tmp_path / "catalog-v001.xml").write_text(
            '<?xml version="1.0" encoding="UTF-8" standalone="no"?>\n'
            '<catalog prefer="public" xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">\n'
            f'  <group id="Folder Repository" xml:base=""><uri name="{iri}" uri="sizes.ttl"/>'
            "</group>\n</catalog>\n",
            encoding="utf-8",
        )
    closure = read_closure(main)
    assert [p.name for p in closure.paths] == ["main.owl", "sizes.ttl"]
    assert closure.paths[1] == sizes.absolute()
    if how == "catalog":  # one full load (HermiT) suffices: the closure is what differs
        loaded = load_knowledge(main, use_cache=False)
        assert loaded.object("pancake").height == kb.object("pancake").height
        assert answers(loaded) == answers(kb)


def test_without_its_import_the_sizes_are_missing(graph, tmp_path):
    """The imported file really carries knowledge: dropped, the answers change."""
    main = split_ontology(graph, tmp_path, "sizes.ttl")
    (tmp_path / "sizes.ttl").write_text("", encoding="utf-8")
    with pytest.raises(OntologyLoadError, match="empty"):
        load_knowledge(main, use_cache=False)


def test_a_remote_import_is_refused_unless_the_catalog_maps_it(graph, tmp_path):
    iri = "https://example.org/ontologies/sizes.owl"
    main = split_ontology(graph, tmp_path, iri)
    with pytest.raises(OntologyLoadError, match="remote and symbolink never downloads") as info:
        load_knowledge(main, use_cache=False)
    assert iri in info.value.reason and "catalog-v001.xml" in info.value.reason


def test_a_missing_local_import_names_the_importer(graph, tmp_path):
    main = split_ontology(graph, tmp_path, "nowhere.owl")
    with pytest.raises(OntologyLoadError, match="no such file") as info:
        load_knowledge(main, use_cache=False)
    assert "nowhere.owl" in info.value.message and "main.owl" in info.value.message


def test_import_cycles_are_read_once_and_depth_is_bounded(tmp_path):
    def chain_file(index: int, target: str) -> None:
        (tmp_path / f"o{index}.ttl").write_text(
            f"<http://x.org/o{index}> a <{OWL.Ontology}> ; <{OWL.imports}> <{target}> .\n",
            encoding="utf-8",
        )

    chain_file(0, "o1.ttl")
    chain_file(1, "o0.ttl")  # a cycle
    assert [p.name for p in read_closure(tmp_path / "o0.ttl").paths] == ["o0.ttl", "o1.ttl"]
    for index in range(MAX_IMPORT_DEPTH + 2):
        chain_file(index, f"o{index + 1}.ttl")
    (tmp_path / f"o{MAX_IMPORT_DEPTH + 2}.ttl").write_text("", encoding="utf-8")
    with pytest.raises(OntologyLoadError, match=f"more than {MAX_IMPORT_DEPTH} imports deep"):
        read_closure(tmp_path / "o0.ttl")


def test_the_cache_keys_on_the_whole_import_closure(kb, graph, tmp_path, monkeypatch):
    cold = []
    original = loader_module.compile_bytes
    monkeypatch.setattr(
        loader_module, "compile_bytes", lambda *a, **k: cold.append(a[1]) or original(*a, **k)
    )
    cache = tmp_path / "cache"
    main = split_ontology(graph, tmp_path, "sizes.ttl")
    first = load_knowledge(main, cache_dir=cache)
    assert load_knowledge(main, cache_dir=cache).digest == first.digest
    assert len(cold) == 1  # the second load was warm
    sizes = rdflib.Graph().parse(tmp_path / "sizes.ttl", format="turtle")
    sizes.set((SL.pancake, SL.height, rdflib.Literal(0.02)))  # only the imported file changes
    sizes.serialize(destination=tmp_path / "sizes.ttl", format="turtle")
    changed = load_knowledge(main, cache_dir=cache)
    assert len(cold) == 2 and changed.digest != first.digest
    assert changed.object("pancake").height != first.object("pancake").height


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"Prefix(:=<http://x#>)\nOntology(<http://x>\n  Declaration(Class(:A)\n", "Functional"),
        (b"@prefix x: <http://x#> .\nx:a x:b .\n", "not well-formed Turtle"),
        (b'{"@context": ', "not well-formed JSON-LD"),
        (b"<?xml version='1.0'?><Ontology xmlns='http://www.w3.org/2002/07/owl#'/>", "OWL/XML"),
    ],
    ids=["functional", "turtle", "json-ld", "owlxml-empty"],
)
def test_broken_documents_in_other_syntaxes_are_refused_clearly(tmp_path, content, expected):
    path = tmp_path / "bad.owl"
    path.write_bytes(content)
    with pytest.raises(OntologyLoadError, match=expected):
        load_knowledge(path, use_cache=False)
