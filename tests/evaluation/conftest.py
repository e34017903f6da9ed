from __future__ import annotations

from pathlib import Path

import pytest
from symbolink.controller import load_robot, load_scene
from symbolink.grammar import parse_file
from symbolink.kb import load_knowledge, translate_plan

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def pancake_translation(tmp_path_factory):
    kb = load_knowledge(cache_dir=tmp_path_factory.mktemp("kb"))
    return translate_plan(parse_file(ROOT / "examples" / "pancake.plan"), kb)


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def scene():
    return load_scene()
