"""Fixtures of the robustness tests: the fuzz and safety generators, the CLI as a subprocess.

The generators live in the scripts that run them at full size (``scripts/fuzz_grammar.py``,
``bench/controller_safety.py``); the tests load those files as modules, so a test and its
script always exercise the same inputs.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
SYMBOLINK = Path(sys.executable).with_name("symbolink")


def _load(relative: str, name: str) -> ModuleType:
    """The script ``relative`` as module ``name``, importing its sibling modules as it does
    when run (a script's folder is first on ``sys.path``)."""
    path = ROOT / relative
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while they are built
    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module


@pytest.fixture(scope="session")
def fuzz() -> ModuleType:
    """``scripts/fuzz_grammar.py`` as a module: generators, mutators and checks."""
    return _load("scripts/fuzz_grammar.py", "robustness_fuzz_grammar")


@pytest.fixture(scope="session")
def http_fuzz() -> ModuleType:
    """``scripts/fuzz_http.py`` as a module: request strategies, the client and the run."""
    return _load("scripts/fuzz_http.py", "robustness_fuzz_http")


@pytest.fixture(scope="session")
def safety() -> ModuleType:
    """``bench/controller_safety.py`` as a module: random cases and the checked run."""
    return _load("bench/controller_safety.py", "robustness_controller_safety")


@pytest.fixture(scope="session")
def run_symbolink():
    """``run_symbolink(*args)``: the installed ``symbolink`` command as a subprocess."""

    def run(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [str(SYMBOLINK), *args],
            capture_output=True,
            text=True,
            timeout=timeout,
            cwd=ROOT,
        )

    return run


# -- the app in process ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    """The service in process, with the small limits of ``service_fixtures.small_settings``."""
    from service_fixtures import client_for, small_settings

    with client_for(small_settings()) as test_client:
        yield test_client


# -- real servers (test_service_faults.py, test_service_restarts.py) ---------------------------
@pytest.fixture(scope="module")
def warm() -> str:
    """Fill the suite's snapshot cache with the bundled ontology, so servers start warm."""
    from service_fixtures import shared_kb

    return shared_kb().digest


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("server-logs")


@pytest.fixture
def running(logs) -> Iterator[list]:
    """Servers a test starts are stopped (or killed) at its end, whatever happens."""
    servers: list = []
    yield servers
    for server in servers:
        server.stop()
