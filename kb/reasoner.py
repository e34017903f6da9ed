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
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

import owlready2
from owlready2 import reasoning as _reasoning

from .errors import InconsistentOntologyError, OntologyLoadError, ReasonerError
from .imports import Closure
from .syntaxes import loadable

#: Seconds allowed for one reasoner run (HermiT classifies this ontology in about one).
REASONER_TIMEOUT = 120.0


class _TrackedTempfile:
    """``tempfile`` as owlready2's reasoners see it: each file they make is recorded (per
    thread) so that :func:`reason` removes it also when HermiT fails (owlready2 removes its
    N-Triples copy of the world only on success)."""

    def __init__(self) -> None:
        self.local = threading.local()

    def NamedTemporaryFile(self, *args: object, **kwargs: object):
        # owlready2 writes, closes and (on success) removes it itself
        handle = tempfile.NamedTemporaryFile(*args, **kwargs)  # noqa: SIM115
        files = getattr(self.local, "files", None)
        if files is not None:
            files.append(handle.name)
        return handle

    def __getattr__(self, name: str) -> object:
        return getattr(tempfile, name)


_TEMPFILES = _TrackedTempfile()
_reasoning.tempfile = _TEMPFILES  # type: ignore[assignment]
# owlready2 runs HermiT with these keyword arguments: bound it as the other Java runs are
_reasoning._subprocess_kargs = {**_reasoning._subprocess_kargs, "timeout": REASONER_TIMEOUT}


@contextlib.contextmanager
def _removing_reasoner_files() -> Iterator[None]:
    """Remove the files owlready2's reasoner makes in this thread, however it ends."""
    _TEMPFILES.local.files = files = []
    try:
        yield
    finally:
        _TEMPFILES.local.files = None
        for name in files:
            with contextlib.suppress(OSError):
                os.unlink(name)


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
    _refuse_non_finite(world, path)
    try:
        with _removing_reasoner_files():
            owlready2.sync_reasoner_hermit(world, infer_property_values=True, debug=0)
    except subprocess.TimeoutExpired:
        raise ReasonerError(
            f"HermiT did not finish within {_reasoning._subprocess_kargs['timeout']:g} s on {path} "
            f"({_individuals(world)} individuals); make the ontology smaller"
        ) from None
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


def _individuals(world: owlready2.World) -> int:
    """How many named individuals ``world`` holds."""
    return sum(1 for _ in world.individuals())


def _refuse_non_finite(world: owlready2.World, path: str) -> None:
    """A ``NaN``, ``INF`` or ``-INF`` literal (valid xsd:double, which Protégé saves) is refused
    naming its individual and property: owlready2 hands it to HermiT as ``None``/``inf``, which
    HermiT rejects with a Java stack trace that names neither."""
    row = world.graph.execute(
        "SELECT s, p FROM datas WHERE typeof(o) = 'null' OR o IN (9e999, -9e999) LIMIT 1"
    ).fetchone()
    if row is not None:
        subject, prop = (
            world._unabbreviate(x).rpartition("#")[2] if x > 0 else "an anonymous node" for x in row
        )
        raise OntologyLoadError(
            path,
            f"{prop} of {subject!r} is NaN or infinite; give a finite number",
            entity=subject,
            property=prop,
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
