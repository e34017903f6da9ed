"""Shared fixtures: the bundled KB loaded once per session, apps and clients around it.

Helpers the tests import (``assert_problem``, ``edit_owl``, ...) are in ``service_helpers.py``:
a conftest is not a module to import from (another folder's ``conftest`` may be the one found).
"""

from __future__ import annotations

import shutil
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from symbolink.kb import KnowledgeBase, bundled_ontology_path, load_knowledge
from symbolink.service.app import create_app
from symbolink.service.settings import Settings

with warnings.catch_warnings():  # starlette's note about httpx2; the client works the same
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "slow: takes several seconds (builds and installs a wheel); still run"
    )


@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("service-kb-cache")


@pytest.fixture(scope="session")
def kb(cache_dir: Path) -> KnowledgeBase:
    """The bundled ontology, loaded and reasoned on once (cold: a fresh cache directory)."""
    return load_knowledge(cache_dir=cache_dir)


@pytest.fixture(scope="session")
def client(kb: KnowledgeBase, cache_dir: Path) -> Iterator[TestClient]:
    """A client of an app serving the session's KB with default settings (no reload token)."""
    app = create_app(Settings(cache_dir=cache_dir), knowledge=kb)
    with TestClient(app) as test_client:
        yield test_client


@pytest.fixture
def make_client(kb: KnowledgeBase, cache_dir: Path) -> Iterator[Callable[..., TestClient]]:
    """``make_client(knowledge=kb, raise_server_exceptions=True, **settings)``: a fresh app."""
    opened: list[TestClient] = []

    def make(
        *, knowledge: Any = kb, raise_server_exceptions: bool = True, **settings: Any
    ) -> TestClient:
        settings.setdefault("cache_dir", cache_dir)
        app = create_app(Settings(**settings), knowledge=knowledge)
        test_client = TestClient(app, raise_server_exceptions=raise_server_exceptions)
        test_client.__enter__()
        opened.append(test_client)
        return test_client

    yield make
    for test_client in opened:
        test_client.__exit__(None, None, None)


@pytest.fixture
def owl_copy(tmp_path: Path) -> Path:
    """A private copy of the bundled ontology to modify."""
    target = tmp_path / "copy.owl"
    shutil.copyfile(bundled_ontology_path(), target)
    return target
