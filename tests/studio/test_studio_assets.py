"""The studio page and its assets, in process: served same-origin only, unknown assets 404
problems, the built page in the wheel, the build pinned and locked.
"""

from __future__ import annotations

import fnmatch
import json
import tomllib
from pathlib import Path

import pytest
from studio_helpers import problem_of, require_built
from symbolink.service.routers.studio import POLICY, static_dir

ROOT = Path(__file__).resolve().parents[2]


# -- the page --------------------------------------------------------------------------------
def test_the_page_and_its_assets_are_served_same_origin_only(client):
    require_built()
    page = client.get("/studio")
    assert page.status_code == 200
    assert page.headers["content-type"].startswith("text/html")
    assert page.headers["content-security-policy"] == POLICY
    assert "default-src 'self'" in POLICY and "connect-src 'self'" in POLICY
    html = page.text
    for asset in ("/studio/assets/studio.js", "/studio/assets/studio.css"):
        assert asset in html
        answer = client.get(asset)
        assert answer.status_code == 200 and answer.content
    assert (
        client.get("/studio/assets/studio.js").headers["content-type"].startswith("text/javascript")
    )
    # nothing in the page or its bundle loads from another origin
    bundle = client.get("/studio/assets/studio.js").text
    assert "//cdn." not in bundle and "fonts.googleapis" not in bundle and "unpkg.com" not in bundle


@pytest.mark.parametrize("name", ["nothing.js", "..%2Fapp.py", "index.html", "studio.exe"])
def test_unknown_assets_are_404_problems(client, name):
    require_built()
    problem_of(client.get(f"/studio/assets/{name}"), 404)


def test_the_built_page_ships_in_the_wheel():
    """Every file the build writes matches the package-data globs of symbolink.service."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    globs = config["package-data"]["symbolink.service"]
    assert config["package-dir"]["symbolink.service"] == "service"
    require_built()
    folder = static_dir().resolve()
    assert folder.parent == (ROOT / "service").resolve()
    built = [f"{folder.name}/{p.name}" for p in folder.iterdir()]
    assert "studio_static/index.html" in built
    for name in built:
        assert any(fnmatch.fnmatch(name, g) for g in globs), name


def test_the_studio_build_is_pinned_and_locked():
    package = json.loads((ROOT / "studio" / "package.json").read_text())
    lock = json.loads((ROOT / "studio" / "package-lock.json").read_text())
    for group in ("dependencies", "devDependencies"):
        for name, version in package[group].items():
            assert version[0].isdigit(), f"{name} {version} is not an exact version"
            assert lock["packages"][f"node_modules/{name}"]["version"] == version
    assert "three" in package["dependencies"]
