"""A live ``symbolink serve`` on a free loopback port and a headless Debian Chromium for it.

The browser is the system's (``/usr/bin/chromium``, driven by Playwright's Python client; no
browser is downloaded). Without it the browser tests are skipped with the reason — except
under ``CI=true``, where ``.ci/run`` installs it and a missing browser is a failure.
Screenshots go to ``SYMBOLINK_SCREENSHOT_DIR`` (``make studio-figure`` points it at
docs/figures) or to the test session's temporary folder.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest
from symbolink.kb import load_knowledge
from symbolink.service.app import create_app
from symbolink.service.local_server import free_port, start_server, stop_server, wait_ready
from symbolink.service.routers.studio import static_dir
from symbolink.service.settings import Settings

CHROMIUM = Path("/usr/bin/chromium")
#: Headless, no GPU (WebGL by SwiftShader, in software), nothing fetched from the network.
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]


def _missing(reason: str) -> None:
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"{reason} (CI=true: .ci/run installs it, so this is an error)")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def studio_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """The base URL of a live server (bundled KB, robot and scene) that serves /studio."""
    if not (static_dir() / "index.html").is_file():
        _missing(f"the studio page is not built ({static_dir()}); run `make studio`")
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    log = (tmp_path_factory.mktemp("studio-server") / "server.log").open("wb")
    process = start_server(port, output=log)
    try:
        wait_ready(url, process)
        yield url
    finally:
        stop_server(process)
        log.close()


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    """Chromium under Playwright's sync driver, for one test module: the driver runs an
    event loop in this thread while it is open, so it is closed before other modules run
    (their ``asyncio.run`` would refuse to start inside it)."""
    if not CHROMIUM.is_file():
        _missing(f"{CHROMIUM} is missing (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("the playwright package is not installed (pip install -e '.[dev]')")
    profile = tempfile.mkdtemp(prefix="symbolink-chromium-")
    with sync_playwright() as driver:
        context = driver.chromium.launch_persistent_context(
            profile,
            executable_path=str(CHROMIUM),
            args=CHROMIUM_ARGS,
            headless=True,
            viewport={"width": 1600, "height": 1100},
            device_scale_factor=1,
        )
        try:
            yield context
        finally:
            context.close()
            shutil.rmtree(profile, ignore_errors=True)


def _is_error(message) -> bool:
    """A console error, except the browser's note on a 4xx answer the page shows itself."""
    text = message.text
    return message.type == "error" and not (
        text.startswith("Failed to load resource: the server responded with a status of 4")
    )


@pytest.fixture
def page(browser, studio_url: str) -> Iterator[object]:
    """A fresh tab on /studio, ready (KB loaded, the first example translated); console
    errors and requests to other origins are collected and checked after the test."""
    tab = browser.new_page()
    errors: list[str] = []
    foreign: list[str] = []
    tab.on("console", lambda m: errors.append(m.text) if _is_error(m) else None)
    tab.on("pageerror", lambda e: errors.append(str(e)))
    tab.on("request", lambda r: foreign.append(r.url) if not r.url.startswith(studio_url) else None)
    tab.goto(f"{studio_url}/studio")
    tab.wait_for_selector("body[data-ready='true']", timeout=60_000)
    yield tab
    tab.close()
    assert not foreign, f"the page fetched from other origins: {foreign}"
    assert not errors, f"errors in the page: {errors}"


@pytest.fixture(scope="session")
def screenshots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = os.environ.get("SYMBOLINK_SCREENSHOT_DIR")
    path = Path(folder) if folder else tmp_path_factory.mktemp("studio-screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path


# -- the app in process (test_studio_api.py, test_studio_assets.py) ------------------------------
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient


@pytest.fixture(scope="module")
def knowledge(tmp_path_factory: pytest.TempPathFactory):
    return load_knowledge(cache_dir=tmp_path_factory.mktemp("studio-kb-cache"))


@pytest.fixture(scope="module")
def client(knowledge) -> Iterator[TestClient]:
    with TestClient(create_app(Settings(), knowledge=knowledge)) as test_client:
        yield test_client
