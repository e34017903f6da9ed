"""Shared fixtures of the controller tests: the bundled robot and scene, constraint builders.

Constraints are built directly from numbers (``core.LinkageConstraint``), never from the
knowledge base: the controller only ever sees numbers and frames.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from symbolink.controller import load_robot, load_scene
from symbolink.core import (
    ConstraintSet,
    ConstraintSource,
    Linkage,
    LinkageConstraint,
    Mode,
    SymbolicConstraint,
)

INF = math.inf
CYL = Linkage.CYLINDRICAL
CART = Linkage.CARTESIAN
BLADE = "spatula.blade"


def chain(
    linkage: Linkage,
    obj: str,
    positions: dict[str, tuple[float, float]],
    *,
    tool: str = BLADE,
    forces: dict[str, tuple[float, float]] | None = None,
    action: str = "test",
    mode: Mode = Mode.MOVE,
    priority: int = 0,
    name: str | None = None,
) -> LinkageConstraint:
    """A constraint on the named axes (weighted), the others free, with one source."""
    pos = np.tile([-INF, INF], (6, 1))
    frc = np.tile([-INF, INF], (6, 1))
    weights = np.zeros(6)
    for axis, bounds in positions.items():
        i = linkage.axes.index(axis)
        pos[i] = bounds
        weights[i] = 1
    for axis, bounds in (forces or {}).items():
        i = linkage.axes.index(axis)
        frc[i] = bounds
        weights[i] = 1
    source = ConstraintSource(SymbolicConstraint(action, tool, obj, mode, name, priority), ())
    return LinkageConstraint(linkage, tool, obj, pos, frc, weights, (source,), priority)


def pancake_steps() -> list[ConstraintSet]:
    """The paper's four steps (SPEC §8) with plausible numbers written by hand."""
    cp = chain(CYL, "oven", {"pitch": (-0.2, 0.2)}, action="point towards", mode=Mode.KEEP)
    ch = chain(
        CYL,
        "world",
        {"roll": (-0.05, 0.05), "yaw": (-0.05, 0.05)},
        action="keep horizontal",
        mode=Mode.KEEP,
    )
    cn = chain(
        CYL, "pancake", {"height": (0.0, 0.01), "distance": (0.10, 0.12)}, action="move next to"
    )
    cu = chain(
        # the blade between the oven's top and the pancake's centre plane (as the ontology says)
        CYL,
        "pancake",
        {"height": (-0.0035, 0.0), "distance": (0.0, 0.02)},
        action="move under",
    )
    cl = chain(CYL, "world", {"height": (0.2, INF)}, action="lift")
    co = chain(
        CYL,
        "oven",
        {"distance": (0.0, 0.15), "height": (0.15, INF)},
        action="keep over",
        mode=Mode.KEEP,
    )
    cf = chain(
        CYL,
        "world",
        {"roll": (-0.15, 0.15), "yaw": (0.6 * math.pi - 0.1, 0.6 * math.pi + 0.1)},
        action="flip",
    )
    return [
        ConstraintSet.build("approach", [cp, ch, cn]),
        ConstraintSet.build("under", [cp, ch, cu]),
        ConstraintSet.build("lift", [ch, co, cl]),
        ConstraintSet.build("flip", [co, cf]),
    ]


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def scene():
    return load_scene()


@pytest.fixture(scope="session")
def make_chain():
    """The :func:`chain` builder (tests must not import conftest by name)."""
    return chain


@pytest.fixture(scope="session")
def make_pancake_steps():
    return pancake_steps
