"""Files an ontology imports are read only when they are regular files within the closure's
byte budget: a device that never ends, a FIFO that blocks, a file larger than what is left of
the budget are refused before they are read (kb/imports.py, core/bounded_read.py)."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest
from cli_helpers import assert_one_paragraph, cli, write
from symbolink.kb import OntologyLoadError
from symbolink.kb import imports as kb_imports

PREFIXES = "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"


def _importing(tmp_path: Path, target: str) -> Path:
    """A Turtle ontology whose only statement imports ``target`` (a file: IRI)."""
    return write(tmp_path, "root.ttl", f"{PREFIXES}<http://x.test/o> a owl:Ontology ;\n"
                 f"  owl:imports <{target}> .\n")  # fmt: skip


def _closure_of(root: Path) -> Exception | None:
    """read_closure(root) in a thread (a FIFO must not block it): what it raised, or None."""
    outcome: list[Exception | None] = []

    def read() -> None:
        try:
            kb_imports.read_closure(root)
            outcome.append(None)
        except Exception as error:
            outcome.append(error)

    worker = threading.Thread(target=read, daemon=True)
    worker.start()
    worker.join(timeout=60)
    assert not worker.is_alive(), "reading the import closure blocked"
    return outcome[0]


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_a_device_that_never_ends_is_refused_before_it_is_read(tmp_path):
    error = _closure_of(_importing(tmp_path, "file:///dev/zero"))
    assert isinstance(error, OntologyLoadError)
    assert "/dev/zero" in str(error) and "is not a regular file" in str(error)


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "pipe.ttl"
    os.mkfifo(fifo)
    error = _closure_of(_importing(tmp_path, fifo.as_uri()))
    assert isinstance(error, OntologyLoadError)
    assert "is not a regular file" in str(error)


def test_an_import_larger_than_the_budget_left_is_refused_before_it_is_read(tmp_path, monkeypatch):
    big = write(tmp_path, "big.ttl", PREFIXES + "# padding\n" * 10_000)
    root = _importing(tmp_path, big.as_uri())
    budget = root.stat().st_size + 1_000
    monkeypatch.setattr(kb_imports, "MAX_CLOSURE_BYTES", budget)
    read_sizes: list[int] = []
    real_read = kb_imports.read_regular_file

    def counted(path, max_bytes, **kwargs):
        data = real_read(path, max_bytes, **kwargs)
        read_sizes.append(len(data))
        return data

    monkeypatch.setattr(kb_imports, "read_regular_file", counted)
    error = _closure_of(root)
    assert isinstance(error, OntologyLoadError)
    assert f"{big.stat().st_size} bytes; at most 1000 are read" in str(error)
    assert sum(read_sizes) <= budget  # the big file's bytes were never read


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_kb_check_says_which_import_cannot_be_read(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("SYMBOLINK_CACHE_DIR", str(tmp_path / "cache"))
    root = _importing(tmp_path, "file:///dev/zero")
    code, _, err = cli(capsys, "kb", "check", "--ontology", root)
    assert code == 2
    assert_one_paragraph(err, "/dev/zero", f"by {root}", "is not a regular file")


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_serve_says_a_device_is_not_an_ontology_file(tmp_path, capsys):
    code, _, err = cli(capsys, "serve", "--ontology", "/dev/zero")
    assert code == 2
    assert_one_paragraph(err, "'/dev/zero' is not a regular file")
    code, _, err = cli(capsys, "serve", "--ontology", tmp_path / "missing.owl")
    assert code == 2
    assert_one_paragraph(err, "missing.owl' does not exist")
