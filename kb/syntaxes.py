"""The OWL syntaxes symbolink reads, how each is recognised, and how it reaches owlready2.

Protégé saves RDF/XML, OWL/XML, Turtle, Manchester and Functional syntax (all as ``.owl`` by
default), rdflib writes N-Triples, N3, TriG and JSON-LD. A document's syntax is recognised from
its first bytes (XML root element, ``{``, ``Prefix(``, ``Prefix:``) and, for the RDF text
syntaxes that look alike, from the file's extension (Turtle when it says nothing).

What reads what: owlready2 parses RDF/XML, OWL/XML and N-Triples itself; rdflib parses Turtle,
N3, TriG and JSON-LD and hands owlready2 N-Triples; py-horned-owl (horned-owl, a maintained
Rust OWL library) parses Functional and Manchester syntax and hands owlready2 RDF/XML.
Every document's ``owl:imports`` are read here (:func:`imports_of`) and removed before
owlready2 sees it (:func:`loadable`), so owlready2 never resolves — never downloads — one.
"""

from __future__ import annotations

import io
import re
import tempfile
import warnings
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path
from xml.parsers import expat

from .errors import OntologyLoadError

RDF_NS = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
OWL_NS = "http://www.w3.org/2002/07/owl#"
OWL_IMPORTS = OWL_NS + "imports"


@dataclass(frozen=True, slots=True)
class Syntax:
    """One accepted syntax: ``name`` as in messages, ``reader`` (``'owlready2'``, ``'rdflib'``
    or ``'horned'``), ``fmt`` the reader's format name."""

    name: str
    reader: str
    fmt: str


RDFXML = Syntax("RDF/XML", "owlready2", "rdfxml")
OWLXML = Syntax("OWL/XML", "owlready2", "owlxml")
NTRIPLES = Syntax("N-Triples", "owlready2", "ntriples")
TURTLE = Syntax("Turtle", "rdflib", "turtle")
N3 = Syntax("N3", "rdflib", "n3")
TRIG = Syntax("TriG", "rdflib", "trig")
JSONLD = Syntax("JSON-LD", "rdflib", "json-ld")
FUNCTIONAL = Syntax("OWL Functional", "horned", "ofn")
MANCHESTER = Syntax("Manchester", "horned", "omn")

#: Every syntax :func:`detect` can answer, in the order messages list them.
ACCEPTED = (RDFXML, OWLXML, NTRIPLES, TURTLE, N3, TRIG, JSONLD, FUNCTIONAL, MANCHESTER)
ACCEPTED_NAMES = ", ".join(s.name for s in ACCEPTED)

_BY_EXTENSION = {
    ".nt": NTRIPLES,
    ".ttl": TURTLE,
    ".n3": N3,
    ".trig": TRIG,
    ".jsonld": JSONLD,
    ".json": JSONLD,
    ".ofn": FUNCTIONAL,
    ".omn": MANCHESTER,
}
#: An XML start tag (``<rdf:RDF``, ``<Ontology``), not an N-Triples IRI (``<http://``).
_XML_START = re.compile(rb"<[A-Za-z_][\w.-]*(:[A-Za-z_][\w.-]*)?[\s>/]")
_FUNCTIONAL_START = re.compile(rb"(Prefix|Ontology)\s*\(")
_MANCHESTER_START = re.compile(rb"(Prefix|Ontology|Import|Class|ObjectProperty|Individual)\s*:")


def detect(data: bytes, path: str) -> Syntax:
    """The syntax of ``data`` (the file ``path``'s bytes); raises :class:`OntologyLoadError`
    for an empty file and for XML that is neither RDF/XML nor OWL/XML."""
    head = data.lstrip(b"\xef\xbb\xbf \t\r\n")
    if not head:
        raise OntologyLoadError(path, "the file is empty")
    if head.startswith((b"<?", b"<!")) or _XML_START.match(head):
        return _xml_syntax(data, path)
    if head[:1] in (b"{", b"["):
        return JSONLD
    extension = _BY_EXTENSION.get(Path(path).suffix.lower())
    if extension is not None:
        return extension
    if _FUNCTIONAL_START.match(head):
        return FUNCTIONAL
    if _MANCHESTER_START.match(head):
        return MANCHESTER
    return TURTLE


def _xml_syntax(data: bytes, path: str) -> Syntax:
    root = parse_xml(data, path)
    if root.tag == f"{{{RDF_NS}}}RDF":
        return RDFXML
    if root.tag == f"{{{OWL_NS}}}Ontology":
        return OWLXML
    raise OntologyLoadError(
        path,
        f"the XML root element is {root.tag!r}, not rdf:RDF (RDF/XML) nor owl:Ontology "
        f"(OWL/XML); symbolink reads {ACCEPTED_NAMES}",
    )


def parse_xml(data: bytes, path: str) -> ElementTree.Element:
    """The XML document's root; raises :class:`OntologyLoadError` with line and column."""
    try:
        return ElementTree.fromstring(data)
    except ElementTree.ParseError as error:
        line, column = error.position
        reason = expat.ErrorString(error.code)  # error.msg repeats the 0-based position
        raise OntologyLoadError(
            path,
            f"not well-formed RDF/XML at line {line}, column {column + 1}: {reason}"
            " (is the file truncated, or in another syntax? save it as RDF/XML)",
            line=line,
            column=column + 1,
        ) from None


@dataclass(frozen=True, slots=True)
class Document:
    """One file of an import closure, read: its path, bytes, syntax, and the IRIs its
    ``owl:imports`` name (as written; relative ones are relative to the file)."""

    path: Path
    data: bytes
    syntax: Syntax
    imports: tuple[str, ...]


def read_document(path: Path, data: bytes) -> Document:
    """Recognise the syntax of ``data`` and read its imports (parses the text)."""
    syntax = detect(data, str(path))
    return Document(path, data, syntax, imports_of(data, path, syntax))


def imports_of(data: bytes, path: Path, syntax: Syntax) -> tuple[str, ...]:
    """The ``owl:imports`` of the ontology document ``data``, in document order."""
    if syntax is RDFXML:
        root = parse_xml(data, str(path))
        found = [e.get(f"{{{RDF_NS}}}resource", "") for e in root.iter(f"{{{OWL_NS}}}imports")]
    elif syntax is OWLXML:
        found = _owlxml_imports(parse_xml(data, str(path)))
    elif syntax.reader == "horned":
        return imports_of(_horned_to_rdfxml(data, path, syntax), path, RDFXML)
    else:
        graph = rdflib_graph(data, path, syntax)
        found = [str(o) for o in graph.objects(None, _rdflib_imports())]
    return tuple(dict.fromkeys(i.strip() for i in found if i.strip()))


def loadable(document: Document) -> tuple[bytes, str]:
    """``(bytes, owlready2 format)`` of ``document`` without its ``owl:imports``."""
    syntax, data = document.syntax, document.data
    if syntax.reader == "horned":
        syntax, data = RDFXML, _horned_to_rdfxml(data, document.path, syntax)
    if syntax in (RDFXML, OWLXML, NTRIPLES) and not document.imports:
        return data, syntax.fmt
    if syntax is OWLXML:
        return _without_owlxml_imports(data, str(document.path)), OWLXML.fmt
    graph = rdflib_graph(data, document.path, syntax)
    graph.remove((None, _rdflib_imports(), None))
    return graph.serialize(format="nt", encoding="utf-8"), NTRIPLES.fmt


def rdflib_graph(data: bytes, path: Path, syntax: Syntax):
    """``data`` parsed by rdflib (relative IRIs resolve against the file's ``file:`` URI)."""
    import rdflib

    graph = rdflib.Dataset() if syntax is TRIG else rdflib.Graph()
    fmt = "nt" if syntax is NTRIPLES else ("xml" if syntax is RDFXML else syntax.fmt)
    try:
        with warnings.catch_warnings():  # rdflib's own N3/TriG parsers use its deprecated API
            warnings.simplefilter("ignore", DeprecationWarning)
            graph.parse(data=data, format=fmt, publicID=path.absolute().as_uri())
    except Exception as error:  # rdflib's parsers raise assorted errors on bad input
        raise OntologyLoadError(str(path), _syntax_error(syntax, error)) from None
    if syntax is TRIG:  # every named graph's triples, as one graph
        merged = rdflib.Graph()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            for s, p, o, _ in graph.quads((None, None, None, None)):
                merged.add((s, p, o))
        return merged
    return graph


def _syntax_error(syntax: Syntax, error: BaseException) -> str:
    message = " ".join(str(error).split())[:400] or type(error).__name__
    hint = "" if syntax is not TURTLE else f" (symbolink reads {ACCEPTED_NAMES})"
    return f"not well-formed {syntax.name}: {message}{hint}"


def _rdflib_imports():
    import rdflib

    return rdflib.URIRef(OWL_IMPORTS)


def _owlxml_imports(root: ElementTree.Element) -> list[str]:
    return [(e.text or "") for e in root.iter(f"{{{OWL_NS}}}Import")]


def _without_owlxml_imports(data: bytes, path: str) -> bytes:
    root = parse_xml(data, path)
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag == f"{{{OWL_NS}}}Import":
                parent.remove(child)
    buffer = io.BytesIO()
    ElementTree.ElementTree(root).write(buffer, encoding="utf-8", xml_declaration=True)
    return buffer.getvalue()


_HORNED_POSITION = re.compile(r"line_col: Pos\(\((\d+), (\d+)\)\)")


def _horned_to_rdfxml(data: bytes, path: Path, syntax: Syntax) -> bytes:
    """Functional or Manchester syntax → RDF/XML, by py-horned-owl (its OWL/XML writer
    abbreviates IRIs in a way owlready2 does not read)."""
    import pyhornedowl

    try:
        text = data.decode("utf-8")
        ontology = pyhornedowl.open_ontology_from_string(text, syntax.fmt)
    except UnicodeDecodeError as error:
        raise OntologyLoadError(str(path), f"not UTF-8 text: {error}") from None
    except Exception as error:  # horned-owl reports every parse error as ValueError
        position = _HORNED_POSITION.search(str(error))
        where = f" at line {position[1]}, column {position[2]}" if position else ""
        details = {"line": int(position[1]), "column": int(position[2])} if position else {}
        raise OntologyLoadError(
            str(path), f"not well-formed {syntax.name} syntax{where}", **details
        ) from None
    with tempfile.TemporaryDirectory(prefix="symbolink-horned-") as directory:
        target = Path(directory) / "ontology.owl"
        ontology.save_to_file(str(target), "rdf")
        return target.read_bytes()
