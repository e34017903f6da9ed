"""``load_knowledge``: ontology file → reasoned, consistency-checked, compiled snapshot.

Cold path: read the file and every local file its ``owl:imports`` name (:mod:`.imports`), in
any syntax of :mod:`.syntaxes`, parse them into a private owlready2 ``World``, run HermiT
once, refuse an inconsistent ontology, compile the snapshot and cache it. Warm path: the same
import closure (sha256 of every file) and compiler version → the cached snapshot, without
importing owlready2.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from .cache import default_cache_dir
from .cache import read as read_cache
from .cache import write as write_cache
from .imports import Closure, read_closure, read_file
from .snapshot import COMPILER_VERSION, KnowledgeBase

#: The ontology shipped with symbolink (in the ``symbolink.ontologies`` package).
BUNDLED_ONTOLOGY = "symbolink.owl"


def bundled_ontology_path() -> Path:
    """The path of the bundled ``ontologies/symbolink.owl``."""
    return Path(str(resources.files("symbolink.ontologies").joinpath(BUNDLED_ONTOLOGY)))


def load_knowledge(
    path: str | os.PathLike[str] | None = None,
    *,
    cache_dir: str | os.PathLike[str] | None = None,
    use_cache: bool = True,
) -> KnowledgeBase:
    """Load, reason on and compile an ontology (None: the bundled one).

    ``cache_dir`` defaults to ``$SYMBOLINK_CACHE_DIR`` or the user cache folder
    (``~/.cache/symbolink`` on Linux);
    ``use_cache=False`` neither reads nor writes it. Raises :class:`OntologyLoadError` for a
    missing, unreadable, truncated or non-symbolink file, a syntax symbolink does not read, an
    import it cannot resolve locally (or beyond the closure's bounds) or knowledge that cannot
    be compiled, :class:`InconsistentOntologyError` (with the reasoner's explanation) for an
    inconsistent one, :class:`ReasonerError` when Java/HermiT cannot run.
    """
    source = Path(path) if path is not None else bundled_ontology_path()
    source_text = str(source)
    closure = read_closure(source, read_file(source))
    digest = closure.digest
    directory = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    if use_cache:
        cached = read_cache(directory, digest, COMPILER_VERSION)
        if cached is not None:
            return cached.with_source(source_text)
    snapshot = compile_bytes(closure.root.data, source_text, digest, closure=closure)
    if use_cache:
        write_cache(directory, snapshot)
    return snapshot


def cached_knowledge(
    path: str | os.PathLike[str] | None = None, *, cache_dir: str | os.PathLike[str] | None = None
) -> KnowledgeBase | None:
    """The cached snapshot of the ontology ``path`` (None: the bundled one) and its imports
    as they are on disk now, or None when the cache has none (no reasoner runs)."""
    source = Path(path) if path is not None else bundled_ontology_path()
    digest = read_closure(source, read_file(source)).digest
    directory = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    cached = read_cache(directory, digest, COMPILER_VERSION)
    return cached.with_source(str(source)) if cached is not None else None


def compile_bytes(
    data: bytes, source_path: str, digest: str | None = None, *, closure: Closure | None = None
) -> KnowledgeBase:
    """The cold path on bytes already read (``closure``: their import closure, read from
    ``source_path``'s folder when not given): parse, reason, check, compile (imports
    owlready2)."""
    from . import compiler, reasoner

    closure = closure or read_closure(Path(source_path), data)
    world, ontology_iri = reasoner.load_world(closure)
    try:
        reasoner.reason(world, source_path)
        return compiler.compile_world(
            world,
            source_path=source_path,
            digest=digest or closure.digest,
            ontology_iri=ontology_iri,
        )
    finally:
        world.close()
