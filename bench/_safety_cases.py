"""The random cases of ``bench/controller_safety.py``: a step, a scene, a start and options.

Every case comes from one seeded ``numpy`` generator; ``controller_safety.py``'s docstring says
what is drawn (random chains and ranges, contradictions, force ranges, moved and tilted ovens,
starts at or within a hair of joint limits, random gains, dampings and periods) and how each case
is checked. The tests draw the same cases (``tests/robustness/test_controller_safety.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from symbolink.controller import ExecutionOptions, Pose
from symbolink.core import (
    LINEAR_AXES,
    ConstraintSet,
    ConstraintSource,
    Linkage,
    LinkageConstraint,
    Mode,
    SymbolicConstraint,
)

OBJECTS = ("oven", "pancake", "world")
TOOLS = ("spatula.blade", "spatula", "spatula.grip")
#: Where the bundled scene puts the oven [m]; cases shift it by up to ±0.3 m per axis.
OVEN_POSITION = np.array([0.75, -0.3, 0.85])
INF = math.inf


@dataclass(frozen=True, eq=False)
class Case:
    """One random case: what runs, where, from where, with which options and for how long."""

    index: int
    step: ConstraintSet
    scene: object
    q_start: np.ndarray
    options: ExecutionOptions
    features: frozenset[str] = field(default_factory=frozenset)

    @property
    def max_cycles(self) -> int:
        """The executor's bound: ``ceil(timeout / dt)`` cycles."""
        return math.ceil(self.options.step_timeout / self.options.dt - 1e-9)


def _range(rng: np.random.Generator, axis: str, features: set[str]) -> tuple[float, float]:
    """A random allowed range on ``axis`` [m] or [rad]."""
    linear = axis in LINEAR_AXES
    if axis == "distance":
        lo = rng.uniform(-0.1, 1.3)
    elif linear:
        lo = rng.uniform(-1.3, 1.3)
    else:
        lo = rng.uniform(-math.pi, math.pi) * (1.5 if rng.random() < 0.1 else 1.0)
    kind = rng.integers(6)
    if kind == 0:
        features.add("one-sided")
        return (lo, INF) if rng.random() < 0.5 else (-INF, lo)
    if kind == 1:
        features.add("unbounded")
        return (-INF, INF)
    if kind == 2:
        features.add("narrow")
        return (lo, lo + float(rng.choice([0.0, 1e-4])))
    return (lo, lo + rng.uniform(0.0, 0.6 if linear else 1.5))


def _chain(
    rng: np.random.Generator,
    linkage: Linkage,
    tool: str,
    obj: str,
    priority: int,
    label: str,
    features: set[str],
    ranges: dict[str, tuple[float, float]] | None = None,
    force: bool = False,
) -> LinkageConstraint:
    positions = np.tile([-INF, INF], (6, 1))
    forces = np.tile([-INF, INF], (6, 1))
    weights = np.zeros(6)
    if ranges is None:
        axes = rng.choice(linkage.axes, size=rng.integers(1, 7), replace=False)
        ranges = {str(axis): _range(rng, str(axis), features) for axis in axes}
    for axis, bounds in ranges.items():
        i = linkage.axes.index(axis)
        positions[i] = bounds
        weights[i] = 1
    if force:
        # press on the oven top along its normal (height/z), sometimes another axis as well
        normal = "height" if linkage is Linkage.CYLINDRICAL else "z"
        axes = [normal] + ([str(rng.choice(linkage.axes))] if rng.random() < 0.3 else [])
        for axis in axes:
            i = linkage.axes.index(axis)
            lo = rng.uniform(-40.0, 5.0)
            forces[i] = (lo, lo + rng.uniform(0.0, 20.0)) if rng.random() < 0.8 else (-INF, lo)
            weights[i] = 1
    mode = Mode.KEEP if rng.random() < 0.3 else Mode.MOVE
    source = ConstraintSource(SymbolicConstraint(label, tool, obj, mode, label, priority), ())
    return LinkageConstraint(linkage, tool, obj, positions, forces, weights, (source,), priority)


def random_step(rng: np.random.Generator, features: set[str]) -> ConstraintSet:
    """One to four chains; see the module's docstring. Always compatible (Eq. 6)."""
    while True:
        linkages = {
            obj: Linkage.CYLINDRICAL if rng.random() < 0.6 else Linkage.CARTESIAN for obj in OBJECTS
        }
        chosen: set[str] = set()
        chains = []
        for k in range(int(rng.integers(1, 4))):
            obj = OBJECTS[rng.integers(len(OBJECTS))]
            tool = TOOLS[rng.integers(len(TOOLS))] if rng.random() < 0.3 else TOOLS[0]
            priority = int(rng.integers(0, 3)) if rng.random() < 0.5 else 0
            force = obj == "oven" and rng.random() < 0.3
            chains.append(
                _chain(rng, linkages[obj], tool, obj, priority, f"c{k}", chosen, force=force)
            )
            chosen.add("force" if force else "position")
        if rng.random() < 0.2:
            chains += _contradiction(rng, linkages, chosen)
        step = ConstraintSet.build("random", chains)
        if step.compatible:
            features.update(chosen)
            if len({c.priority for c in step.chains}) > 1:
                features.add("priorities")
            if len({c.tool for c in step.chains}) > 1:
                features.add("tools")
            return step


def _contradiction(
    rng: np.random.Generator, linkages: dict[str, Linkage], features: set[str]
) -> list[LinkageConstraint]:
    """Two chains that cannot both hold, on different chains so that Eq. 6 does not see it."""
    tool = TOOLS[0]
    if rng.random() < 0.5:
        features.add("conflict-objects")  # well above the oven and well below the pancake on it
        high = "height" if linkages["oven"] is Linkage.CYLINDRICAL else "z"
        low = "height" if linkages["pancake"] is Linkage.CYLINDRICAL else "z"
        return [
            _chain(rng, linkages["oven"], tool, "oven", 0, "up", features, {high: (0.4, 0.5)}),
            _chain(
                rng, linkages["pancake"], tool, "pancake", 0, "dn", features, {low: (-0.5, -0.4)}
            ),
        ]
    features.add("conflict-priorities")  # one chain at two levels with disjoint ranges
    obj = OBJECTS[rng.integers(len(OBJECTS))]
    linkage = linkages[obj]
    axis = str(rng.choice(linkage.axes))
    return [
        _chain(rng, linkage, tool, obj, 0, "lo", features, {axis: (-0.9, -0.6)}),
        _chain(rng, linkage, tool, obj, 1, "hi", features, {axis: (0.6, 0.9)}),
    ]


def random_scene(rng: np.random.Generator, scene, features: set[str]):
    """The scene with the oven (and what is on it) at a random pose."""
    position = OVEN_POSITION + rng.uniform(-0.3, 0.3, 3)
    rpy = np.array([0.0, 0.0, rng.uniform(-math.pi, math.pi)])
    if rng.random() < 0.3:
        features.add("tilted-oven")
        rpy[:2] = rng.uniform(-0.3, 0.3, 2)
    return scene.with_object_pose("oven", Pose.from_rpy(position, rpy, "random oven"))


def random_start(robot, rng: np.random.Generator, distance: float) -> np.ndarray:
    """Uniform in the limits; about a third of the joints at a limit or within a hair of one."""
    q = rng.uniform(robot.q_lower, robot.q_upper)
    for i in np.flatnonzero(rng.random(robot.nq) < 0.33):
        inside = float(rng.choice([0.0, 1e-12, 1e-9, 1e-3, distance / 2]))
        q[i] = robot.q_lower[i] + inside if rng.random() < 0.5 else robot.q_upper[i] - inside
    return q


def random_options(rng: np.random.Generator, features: set[str]) -> ExecutionOptions:
    dt = float(rng.choice([0.005, 0.005, 0.002, 0.01]))
    cycles = int(rng.integers(100, 301))
    timeout = cycles * dt
    if rng.random() < 0.2:
        features.add("fractional-timeout")
        timeout -= rng.uniform(0.05, 0.95) * dt
    damping = float(rng.choice([1e-3, 1e-3, 1e-6, 0.0]))
    if damping == 0.0:
        features.add("no-damping")
    return ExecutionOptions(
        dt=dt,
        step_timeout=timeout,
        gain=float(rng.choice([0.5, 4.0, 4.0, 50.0, 400.0])),
        damping=damping,
        joint_limit_distance=math.radians(float(rng.choice([1.0, 10.0, 10.0, 30.0]))),
        joint_limit_velocity=float(rng.choice([0.0, 0.5, 0.5, 3.0])),
        gain_force_linear=float(rng.choice([5e-4, 5e-3])),
        contact_stiffness=float(rng.choice([500.0, 2000.0, 20000.0])),
        rank_samples=int(rng.choice([0, 3])),
        seed=int(rng.integers(1 << 30)),
    )


def random_case(
    rng: np.random.Generator, index: int, robot, scene, modes: tuple[str, ...] = ("dls",)
) -> Case:
    """Case ``index`` of the stream ``rng`` (see the module's docstring), in mode
    ``modes[index % len(modes)]``."""
    features: set[str] = set()
    options = replace(random_options(rng, features), mode=modes[index % len(modes)])
    features.add(f"mode-{options.mode}")
    step = random_step(rng, features)
    placed = random_scene(rng, scene, features)
    q_start = random_start(robot, rng, options.joint_limit_distance)
    return Case(index, step, placed, q_start, options, frozenset(features))
