"""Reading the ontology into a private owlready2 world and reasoning on it with HermiT.

Only the cold path of :func:`symbolink.kb.load_knowledge` imports this module (and with it
owlready2). The global ``owlready2.default_world`` and ``onto_path`` are never used.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import tempfile
import xml.etree.ElementTree as ElementTree
from collections.abc import Sequence
from pathlib import Path
from xml.parsers import expat

import owlready2
from owlready2 import reasoning as _reasoning

from .errors import InconsistentOntologyError, OntologyLoadError, ReasonerError

RDF_NS = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
OWL_NS = "http://www.w3.org/2002/07/owl#"

#: Seconds allowed for one reasoner run (HermiT classifies this ontology in about one).
REASONER_TIMEOUT = 120.0


def check_rdfxml(data: bytes, path: str) -> None:
    """Refuse bytes that are not a well-formed RDF/XML document without imports.

    Raises :class:`OntologyLoadError` with the XML parser's line and column for text that is
    not XML or is truncated, and for documents whose root is not ``rdf:RDF`` (Turtle and
    OWL/XML are not read: save as RDF/XML in Protégé). ``owl:imports`` is refused because
    resolving it would mean downloading: merge the imported ontology instead.
    """
    if not data.strip():
        raise OntologyLoadError(path, "the file is empty")
    try:
        root = ElementTree.fromstring(data)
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
    if root.tag != f"{{{RDF_NS}}}RDF":
        raise OntologyLoadError(
            path,
            f"the XML root element is {root.tag!r}, not rdf:RDF; save the ontology as RDF/XML",
        )
    imports = [e.get(f"{{{RDF_NS}}}resource", "?") for e in root.iter(f"{{{OWL_NS}}}imports")]
    if imports:
        raise OntologyLoadError(
            path,
            "owl:imports is not supported (it would be downloaded): "
            + ", ".join(imports)
            + "; merge the imported axioms into this file",
        )


def load_world(data: bytes, path: str) -> tuple[owlready2.World, str]:
    """A new private world holding the ontology parsed from ``data`` (RDF/XML bytes), and the
    ontology's IRI."""
    check_rdfxml(data, path)
    world = owlready2.World()
    iri = Path(path).absolute().as_uri()  # only names the ontology until its own IRI is read
    try:
        ontology = world.get_ontology(iri).load(fileobj=io.BytesIO(data))
    except owlready2.OwlReadyError as error:
        raise OntologyLoadError(path, f"owlready2 cannot parse it: {_message(error)}") from None
    except Exception as error:  # owlready2's parser raises assorted errors on odd input
        raise OntologyLoadError(path, f"owlready2 cannot parse it: {error}") from None
    return world, ontology.base_iri


def reason(world: owlready2.World, path: str) -> None:
    """Run HermiT once on ``world``; the inferred types and object-property values are added
    to it. Refuses an inconsistent ontology or one with unsatisfiable classes."""
    try:
        owlready2.sync_reasoner_hermit(world, infer_property_values=True, debug=0)
    except owlready2.OwlReadyInconsistentOntologyError:
        raise InconsistentOntologyError(path, explain_inconsistency(world)) from None
    except owlready2.OwlReadyJavaError as error:
        raise ReasonerError(f"HermiT failed on {path}: {_message(error)}") from None
    except OSError as error:
        raise ReasonerError(
            f"cannot run the reasoner (Java {owlready2.JAVA_EXE!r}) on {path}: {error}"
        ) from None
    unsatisfiable = sorted(
        c.iri for c in world.inconsistent_classes() if c is not owlready2.Nothing
    )
    if unsatisfiable:
        raise InconsistentOntologyError(
            path,
            "classes equivalent to owl:Nothing (no individual can belong to them): "
            + ", ".join(unsatisfiable),
            classes=unsatisfiable,
        )


def explain_inconsistency(world: owlready2.World) -> str:
    """The axioms that together make ``world`` inconsistent, one per line, from Pellet's
    ``explain`` (bundled with owlready2, run on the same Java). Best effort: a sentence saying
    why there is no explanation when Pellet cannot give one."""
    fd, triples = tempfile.mkstemp(suffix=".nt", prefix="symbolink-explain-")
    try:
        with os.fdopen(fd, "wb") as handle:
            world.save(handle, format="ntriples")
        command = [
            owlready2.JAVA_EXE,
            f"-Xmx{owlready2.JAVA_MEMORY}M",
            "-cp",
            _reasoning._PELLET_CLASSPATH,
            "pellet.Pellet",
            "explain",
            "--ignore-imports",
            triples,
        ]
        result = subprocess.run(
            command, capture_output=True, text=True, timeout=REASONER_TIMEOUT, check=False
        )
    except (OSError, subprocess.SubprocessError) as error:
        return f"HermiT found the ontology inconsistent; no explanation available ({error})"
    finally:
        with contextlib.suppress(OSError):
            os.unlink(triples)
    lines = [line.strip() for line in result.stdout.splitlines()]
    axioms = [
        line.split(")", 1)[1].strip() if line[:1].isdigit() and ")" in line else line
        for line in lines
        if line and not line.startswith(("Axiom:", "Explanation(s)"))
    ]
    if not axioms:
        return "HermiT found the ontology inconsistent; Pellet gave no explanation" + (
            f": {result.stderr.strip()[:500]}" if result.stderr.strip() else ""
        )
    return "these axioms contradict each other:\n  " + "\n  ".join(axioms)


def owlapi_command(path: str | os.PathLike[str], *options: str) -> list[str]:
    """The command line that checks ``path`` with HermiT's own command line, which parses
    with the OWL API (as Protégé does). Default option ``-k``: check consistency."""
    uri = Path(path).absolute().as_uri()
    return [
        owlready2.JAVA_EXE,
        f"-Xmx{owlready2.JAVA_MEMORY}M",
        "-cp",
        _reasoning._HERMIT_CLASSPATH,
        "org.semanticweb.HermiT.cli.CommandLine",
        *(options or ("-k",)),
        uri,
    ]


def check_with_owlapi(path: str | os.PathLike[str], options: Sequence[str] = ("-k",)) -> str:
    """Run :func:`owlapi_command` and return its output; raises :class:`OntologyLoadError`
    when the OWL API cannot parse the file or HermiT reports a problem."""
    command = owlapi_command(path, *options)
    try:
        result = subprocess.run(
            command, capture_output=True, text=True, timeout=REASONER_TIMEOUT, check=False
        )
    except (OSError, subprocess.SubprocessError) as error:
        raise ReasonerError(f"cannot run HermiT on {path}: {error}") from None
    output = result.stdout + result.stderr
    if result.returncode != 0:
        raise OntologyLoadError(str(path), f"HermiT/OWL API: {output.strip()[-2000:]}")
    return output


def _message(error: BaseException) -> str:
    return str(error).strip() or type(error).__name__
