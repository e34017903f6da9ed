"""Compile (or load) the control cycle's kernels before the first real cycle.

numba compiles each kernel of :mod:`.jit` on its first call: about 15-30 s for all of them on a
cold cache, about 0.1 s when ``cache=True`` finds them on disk (the package's ``__pycache__``
or ``NUMBA_CACHE_DIR``). :func:`warm_up` runs a few cycles of a small step — every linkage
kind, both modes, collision checking on, joints inside and outside their Eq. 4 bands — on the
bundled robot and scene, so that a service or a benchmark pays this once, at start, and no
control cycle does.
"""

from __future__ import annotations

import math
import time

import numpy as np
from symbolink.core import (
    ConstraintSet,
    ConstraintSource,
    Linkage,
    LinkageConstraint,
    Mode,
    SymbolicConstraint,
)

from .options import ExecutionOptions
from .qp import HardConstraints, project_fast
from .robot_model import load_robot
from .scene_file import load_scene
from .step_controller import StepController

_TOOL = "spatula.blade"


def _chain(linkage: Linkage, obj: str, ranges: dict[str, tuple[float, float]]):
    positions = np.tile([-math.inf, math.inf], (6, 1))
    weights = np.zeros(6)
    for axis, bounds in ranges.items():
        positions[linkage.axes.index(axis)] = bounds
        weights[linkage.axes.index(axis)] = 1.0
    source = ConstraintSource(SymbolicConstraint("warm up", _TOOL, obj, Mode.MOVE), ())
    free = np.tile([-math.inf, math.inf], (6, 1))
    return LinkageConstraint(linkage, _TOOL, obj, positions, free, weights, (source,))


def warm_up_step() -> ConstraintSet:
    """A step with one chain of every linkage kind the compiled dispatch knows, which brings
    the blade next to the pancake (so that collision dampers act)."""
    return ConstraintSet.build(
        "warm up",
        [
            _chain(
                Linkage.CYLINDRICAL, "pancake", {"height": (0.0, 0.01), "distance": (0.1, 0.12)}
            ),
            _chain(Linkage.CARTESIAN, "world", {"roll": (-0.05, 0.05)}),
            _chain(Linkage.SPHERICAL, "oven", {"pitch": (-0.2, 0.2)}),
        ],
    )


def warm_up(cycles: int = 200) -> float:
    """Run ``cycles`` cycles per mode of :func:`warm_up_step` (closed loop from the scene's
    start, restarted from a perturbed start with a joint at its limit every 50); the time it
    took [s]."""
    start = time.perf_counter()
    robot, scene = load_robot(), load_scene()
    step = warm_up_step()
    rng = np.random.default_rng(0)
    q_start = np.array(scene.q_start)
    for mode in ("dls", "qp"):
        controller = StepController(step, robot, scene, ExecutionOptions(mode=mode))
        q = q_start.copy()
        for cycle in range(cycles):
            if cycle % 50 == 25:  # now and then a joint at a limit (inside its Eq. 4 band)
                q = np.clip(q_start + rng.normal(0.0, 0.1, robot.nq), robot.q_lower, robot.q_upper)
                q[cycle % robot.nq] = robot.q_upper[cycle % robot.nq]
            qdot = controller.command(q)
            q = np.clip(q + qdot * controller.options.dt, robot.q_lower, robot.q_upper)
    # the closed form as the DLS mode's daqp loop calls it (a cycle whose projection the
    # kernel could not certify): one row, violated
    bounds = np.ones(robot.nq)
    project_fast(bounds, HardConstraints(-bounds, bounds, np.ones((1, robot.nq)), np.zeros(1)))
    return time.perf_counter() - start
