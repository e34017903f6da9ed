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
from collections.abc import Sequence
from pathlib import Path

import owlready2
from owlready2 import reasoning as _reasoning

from .errors import InconsistentOntologyError, OntologyLoadError, ReasonerError
from .imports import Closure
from .syntaxes import loadable

#: Seconds allowed for one reasoner run (HermiT classifies this ontology in about one).
REASONER_TIMEOUT = 120.0


def load_world(closure: Closure) -> tuple[owlready2.World, str]:
    """A new private world holding every document of ``closure`` (their ``owl:imports``
    removed: the closure already holds the imported files), and the root ontology's IRI."""
    world = owlready2.World()
    root_iri = ""
    for document in closure.documents:
        data, fmt = loadable(document)
        path = str(document.path)
        iri = document.path.absolute().as_uri()  # names it until its own IRI is read
        try:  # owlready2's OWL/XML parser prints a traceback before it raises: not ours to show
            with contextlib.redirect_stderr(io.StringIO()):
                ontology = world.get_ontology(iri).load(fileobj=io.BytesIO(data), format=fmt)
        except owlready2.OwlReadyError as error:
            world.close()
            raise OntologyLoadError(path, f"owlready2 cannot parse it: {_message(error)}") from None
        except Exception as error:  # owlready2's parser raises assorted errors on odd input
            world.close()
            raise OntologyLoadError(path, f"owlready2 cannot parse it: {error}") from None
        root_iri = root_iri or ontology.base_iri
    return world, root_iri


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
