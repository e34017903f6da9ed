"""The rake-and-lever actions (examples/pancake_lever.plan): the ontology states the values that
scripts/rake_lever_actions.py computes from the geometry, as ranges on the right chains."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest
from symbolink.core import SymbolicConstraint
from symbolink.core.constraints import Mode
from symbolink.kb import translate

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "rake_lever_actions.py"
GRIP_ACTIONS = {"reach beyond", "rake back", "lever upright"}


@pytest.fixture(scope="module")
def geometry():
    spec = importlib.util.spec_from_file_location("rake_lever_actions", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _chain(kb, action: str, tool: str):
    return translate(SymbolicConstraint(action, tool, "pancake", Mode.MOVE), kb)


@pytest.mark.parametrize(
    "action",
    [
        "reach beyond",
        "rake back",
        "tilt tip down",
        "rake along",
        "before",
        "slide under the rim",
        "lever up",
        "lever higher",
        "lever steeper",
        "lever upright",
        "tip over",
        "withdraw",
    ],
)
def test_each_range_is_centred_on_the_geometrys_value(kb, geometry, action):
    tool = "spatula.grip" if action in GRIP_ACTIONS else "spatula"
    chain = _chain(kb, action, tool)
    for axis, value in geometry.rules()[action].items():
        r = chain.position_range(axis)
        assert (r.lo + r.hi) / 2 == pytest.approx(value, abs=1e-4), (action, axis)
        assert r.hi - r.lo <= (0.0101 if axis in ("distance", "height") else 0.1)  # ± 5 mm
    assert chain.tool == tool and chain.object == "pancake"


def test_the_lever_is_stated_tightly_and_completes_tightly(kb):
    chain = _chain(kb, "lever higher", "spatula")
    precisions = dict(zip(chain.axes, chain.completion_precisions.tolist(), strict=True))
    assert precisions["distance"] == precisions["height"] == 0.0005  # not the default 15 mm
    assert precisions["roll"] == 0.005  # not the default 0.05 rad


def test_the_line_is_held_by_heading_and_angle_on_both_sides_of_the_axis(kb):
    near = _chain(kb, "aim straight at", "spatula.grip")
    pitch, angle = near.position_range("pitch"), near.position_range("angle")
    assert (pitch.lo, pitch.hi) == pytest.approx((-0.02, 0.02))
    assert (angle.lo + angle.hi) / 2 == pytest.approx(-math.pi / 2, abs=1e-6)
    far = _chain(kb, "aim away from", "spatula")  # past the axis along the same line
    pitch, angle = far.position_range("pitch"), far.position_range("angle")
    assert (pitch.lo, pitch.hi) == pytest.approx((math.pi - 0.02, math.pi + 0.02))
    assert (angle.lo + angle.hi) / 2 == pytest.approx(math.pi / 2, abs=1e-6)


def test_the_grip_is_a_part_of_the_spatula_aligned_with_soma(kb):
    grip = kb.object("spatula.grip")
    assert grip.part_of == "spatula"
    assert grip.soma_class == "http://www.ease-crc.org/ont/SOMA.owl#DesignedHandle"
