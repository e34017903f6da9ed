"""/v1/kb/reload and --watch for ontologies in other syntaxes and for a change to an import."""

from __future__ import annotations

import time

import pyhornedowl
import pytest
import rdflib
from rdflib import URIRef
from rdflib.namespace import OWL
from service_helpers import SL, TOKEN
from symbolink.kb import bundled_ontology_path

AUTH = {"Authorization": f"Bearer {TOKEN}"}
HOIST = {"triples": [["hoist", "spatula"]]}
ONTOLOGY = URIRef("http://symbolink.dev/ontology/symbolink.owl")
PHRASE = (SL.lift, SL.movePhrase, rdflib.Literal("hoist", datatype=rdflib.XSD.string))


def bundled_graph() -> rdflib.Graph:
    return rdflib.Graph().parse(bundled_ontology_path(), format="xml")


def _wait_for(condition, timeout: float = 60.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize(("fmt", "name"), [("owx", "kb.owl"), ("ofn", "kb.ofn")])
def test_reload_reads_the_other_syntaxes(make_client, tmp_path, fmt, name):
    """OWL/XML (owlready2) and Functional (horned-owl); tests/kb/test_kb_syntaxes.py loads
    every syntax, and the watch test below reloads Turtle that imports N-Triples."""
    graph = bundled_graph()
    graph.add(PHRASE)
    rdfxml = tmp_path / "edited.owl"
    graph.serialize(destination=rdfxml, format="xml")
    path = tmp_path / name
    if fmt == "turtle":
        graph.serialize(destination=path, format="turtle")
    else:
        pyhornedowl.open_ontology_from_file(str(rdfxml), "rdf").save_to_file(str(path), fmt)
    client = make_client(reload_token=TOKEN, ontology=path)
    answer = client.post("/v1/kb/reload", headers=AUTH)
    assert answer.status_code == 200, answer.text
    assert answer.json()["changed"] is True
    assert client.post("/v1/translate", json=HOIST).json()["ignored"] == []


def test_watch_reloads_when_an_imported_file_changes(make_client, tmp_path, kb):
    """main.ttl (Turtle) imports phrases.nt (N-Triples); only the import is edited."""
    graph = bundled_graph()
    graph.add((ONTOLOGY, OWL.imports, URIRef("phrases.nt")))
    main = tmp_path / "main.ttl"
    graph.serialize(destination=main, format="turtle")
    phrases = tmp_path / "phrases.nt"
    header = f"<http://example.org/phrases> <{rdflib.RDF.type}> <{OWL.Ontology}> .\n"
    phrases.write_text(header, encoding="utf-8")

    client = make_client(knowledge=None, ontology=main, watch=True, watch_interval=0.05)
    assert _wait_for(lambda: client.get("/readyz").status_code == 200)
    assert client.post("/v1/translate", json=HOIST).json()["ignored"] != []
    first = client.get("/v1/kb").json()["digest"]
    assert first != kb.digest  # the closure's digest, not the bundled file's

    triple = " ".join(term.n3() for term in PHRASE)
    phrases.write_text(header + triple + " .\n", encoding="utf-8")
    assert _wait_for(lambda: client.get("/v1/kb").json()["digest"] != first)
    assert client.post("/v1/translate", json=HOIST).json()["ignored"] == []
    assert client.get("/readyz").json()["last_reload"]["trigger"] == "watch"
