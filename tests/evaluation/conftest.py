from __future__ import annotations

from pathlib import Path

import pytest
from symbolink.controller import load_robot, load_scene, start_configuration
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


@pytest.fixture(scope="session")
def low_oven_approach(pancake_translation, robot):
    """``(mounted robot, scene, approach step, start q)`` for trial ``index`` of seed 0 on the
    paper's scene, checked to be one with the oven more than 0.15 m below nominal and a
    singular start (A6 = 0): the failed approaches of docs/evaluation.md."""
    from symbolink.evaluation.protocol import PAPER_BOX
    from symbolink.evaluation.runner import _moved
    from symbolink.evaluation.scenes import choose_scene, load_choice

    def make(index: int):
        mounted, scene = load_choice(choose_scene("paper"), robot)
        offset = PAPER_BOX.sample(10, 0)[index]
        assert offset[2] < -0.15
        scene = _moved(scene, "oven", offset)
        q0 = start_configuration(mounted, scene)
        assert q0[5] == 0.0  # the start's wrist is singular
        return mounted, scene, pancake_translation.steps[0], q0

    return make


@pytest.fixture(scope="session")
def physics_script():
    """Load ``scripts/<name>.py`` (the physics scripts import each other from scripts/)."""
    import importlib.util
    import sys

    scripts = ROOT / "scripts"

    def load(name: str):
        sys.path.insert(0, str(scripts))
        try:
            spec = importlib.util.spec_from_file_location(name, scripts / f"{name}.py")
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module  # a dataclass looks its module up
            spec.loader.exec_module(module)
        finally:
            sys.path.remove(str(scripts))
        return module

    return load
