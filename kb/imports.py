"""An ontology's import closure: the file and every local file its ``owl:imports`` name.

An import IRI is resolved, in this order, through Protégé's ``catalog-v001.xml`` beside the
importing file (then beside the root file): ``<uri name="IRI" uri="local/path.owl"/>``; as a
``file:`` URI; as a path relative to the importing file. A remote IRI (``http:``, ``https:``,
…) that no catalog maps is refused: symbolink never downloads. Imports are followed
recursively (each file once, cycles allowed) up to :data:`MAX_IMPORT_DEPTH` levels,
:data:`MAX_IMPORTED_FILES` files and :data:`MAX_CLOSURE_BYTES` bytes in all.
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ElementTree
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse

from symbolink.core import bounded_read
from symbolink.core.bounded_read import UnreadableFile, read_regular_file

from .errors import OntologyLoadError
from .syntaxes import Document, read_document

#: Levels of owl:imports followed below the root file.
MAX_IMPORT_DEPTH = 8
#: Files in one closure, the root included.
MAX_IMPORTED_FILES = 64
#: Bytes of all files of one closure [bytes].
MAX_CLOSURE_BYTES = 64 * 1024 * 1024
#: The catalog file Protégé writes beside an ontology.
CATALOG_NAME = "catalog-v001.xml"


@dataclass(frozen=True, slots=True)
class Closure:
    """The root document first, then the imported ones (breadth first)."""

    documents: tuple[Document, ...]

    @property
    def root(self) -> Document:
        return self.documents[0]

    @property
    def paths(self) -> tuple[Path, ...]:
        return tuple(d.path for d in self.documents)

    @property
    def digest(self) -> str:
        """sha256 of the root file's bytes when it imports nothing (as before imports were
        read), else of every file's sha256 and path in closure order."""
        if len(self.documents) == 1:
            return hashlib.sha256(self.root.data).hexdigest()
        combined = hashlib.sha256()
        for document in self.documents:
            combined.update(hashlib.sha256(document.data).digest())
            combined.update(str(document.path).encode("utf-8", "surrogateescape") + b"\0")
        return combined.hexdigest()


def read_file(path: Path, label: str | None = None, max_bytes: int = MAX_CLOSURE_BYTES) -> bytes:
    """The bytes of the regular file ``path`` (at most ``max_bytes``);
    :class:`OntologyLoadError` naming ``label`` when it is unreadable, not a regular file (a
    FIFO or device is refused before anything is read: ``/dev/zero`` never ends) or too large."""
    label = label or str(path)
    try:
        return read_regular_file(path, max_bytes)
    except UnreadableFile as refusal:
        reasons = {
            bounded_read.MISSING: "no such file",
            bounded_read.DIRECTORY: "is a directory, not an ontology file",
            bounded_read.SPECIAL: "is not a regular file (a FIFO, socket or device)",
            bounded_read.TOO_LARGE: f"{refusal.size} bytes; at most {max_bytes} are read",
            bounded_read.GREW: f"more than {max_bytes} bytes; at most that many are read",
        }
        reason = reasons.get(refusal.kind, f"cannot read it: {refusal.reason}")
        raise OntologyLoadError(label, reason) from None


def read_closure(path: Path, data: bytes | None = None) -> Closure:
    """Read ``path`` (or use its ``data``) and every file it imports, within the bounds."""
    root = read_document(path, read_file(path) if data is None else data)
    documents = [root]
    seen = {_key(path)}
    total = len(root.data)
    queue: list[tuple[Document, int]] = [(root, 0)]
    while queue:
        document, depth = queue.pop(0)
        for iri, target in _resolved_imports(document, path):
            if _key(target) in seen:
                continue
            if depth + 1 > MAX_IMPORT_DEPTH:
                raise OntologyLoadError(
                    str(document.path),
                    f"owl:imports <{iri}> is more than {MAX_IMPORT_DEPTH} imports deep",
                )
            if len(documents) >= MAX_IMPORTED_FILES:
                raise OntologyLoadError(
                    str(path), f"the import closure has more than {MAX_IMPORTED_FILES} files"
                )
            data = read_file(
                target,
                f"{target} (imported as <{iri}> by {document.path})",
                max_bytes=max(MAX_CLOSURE_BYTES - total, 0),
            )
            total += len(data)
            if total > MAX_CLOSURE_BYTES:
                raise OntologyLoadError(
                    str(path), f"the import closure is larger than {MAX_CLOSURE_BYTES} bytes"
                )
            seen.add(_key(target))
            imported = read_document(target, data)
            documents.append(imported)
            queue.append((imported, depth + 1))
    return Closure(tuple(documents))


def _key(path: Path) -> str:
    return str(path.resolve())


def _resolved_imports(document: Document, root: Path) -> Iterator[tuple[str, Path]]:
    for iri in document.imports:
        yield iri, resolve_import(iri, document.path, root)


def resolve_import(iri: str, importer: Path, root: Path) -> Path:
    """The local file ``iri`` names, imported by ``importer`` (root file ``root``)."""
    for directory in dict.fromkeys((importer.parent, root.parent)):
        mapped = catalog(directory).get(iri)
        if mapped is not None:
            return mapped
    parsed = urlparse(iri)
    if parsed.scheme == "file":
        return Path(unquote(parsed.path))
    if not parsed.scheme or (len(parsed.scheme) == 1 and iri[1:3] in (":\\", ":/")):
        return (importer.parent / unquote(iri)).absolute()
    raise OntologyLoadError(
        str(importer),
        f"owl:imports <{iri}> is remote and symbolink never downloads; save a copy beside "
        f'the file and map it in {CATALOG_NAME} (<uri name="{iri}" uri="copy.owl"/>), '
        "or import it by a relative path or a file: URI",
        imported=iri,
    )


def catalog(directory: Path) -> dict[str, Path]:
    """The ``name → local file`` entries of ``directory/catalog-v001.xml`` (empty without
    one); relative ``uri`` values are relative to the catalog's folder."""
    path = directory / CATALOG_NAME
    try:
        data = path.read_bytes()
    except OSError:
        return {}
    try:
        root = ElementTree.fromstring(data)
    except ElementTree.ParseError as error:
        raise OntologyLoadError(str(path), f"not a well-formed XML catalog: {error}") from None
    entries: dict[str, Path] = {}
    for element in root.iter():
        if element.tag.rpartition("}")[2] != "uri":
            continue
        name, uri = element.get("name"), element.get("uri")
        if not name or not uri:
            continue
        parsed = urlparse(uri)
        if parsed.scheme == "file":
            entries[name] = Path(unquote(parsed.path))
        elif not parsed.scheme:
            entries[name] = (directory / unquote(uri)).absolute()
    return entries
