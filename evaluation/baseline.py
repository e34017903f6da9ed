"""The paper's pose-based baseline: fixed relative oven–tool poses, all six axes pinned.

For each step the targets are the six linkage values of the tool in the oven's frame at the end
of that step in one constraint-based trial at the nominal oven pose.
"""

from __future__ import annotations

import numpy as np
from symbolink.controller import ExecutionOptions, RobotModel, Scene, StepController
from symbolink.core import (
    INF,
    AxisRule,
    ConstraintSet,
    ConstraintSource,
    Linkage,
    LinkageConstraint,
    Mode,
    Relation,
    SymbolicConstraint,
)


def relative_values(
    q: np.ndarray, robot: RobotModel, scene: Scene, linkage: Linkage, tool: str, reference: str
) -> np.ndarray:
    """The six linkage values ([m]/[rad]) of ``tool`` in ``reference``'s frame at ``q`` [rad].

    Uses the executor's own kinematics (a free probe chain), so the targets mean exactly what
    the controller will measure.
    """
    probe = ConstraintSet.build("probe", [LinkageConstraint.free(linkage, tool, reference)])
    controller = StepController(
        probe, robot, scene, ExecutionOptions(rank_samples=0, collisions=False)
    )
    return np.array(controller.evaluate(np.asarray(q, dtype=float))[0].values)


def pinned_step(
    name: str, linkage: Linkage, tool: str, reference: str, targets: np.ndarray
) -> ConstraintSet:
    """A step whose one chain pins all six axes of ``tool`` in ``reference`` to ``targets``."""
    targets = np.asarray(targets, dtype=float)
    rules = tuple(
        AxisRule(axis, Relation.EQUAL, float(value), 0.0)
        for axis, value in zip(linkage.axes, targets, strict=True)
    )
    source = ConstraintSource(
        SymbolicConstraint("fixed pose", tool, reference, Mode.MOVE, name=f"pose-{name}"), rules
    )
    constraint = LinkageConstraint(
        linkage,
        tool,
        reference,
        np.column_stack((targets, targets)),
        np.tile([-INF, INF], (6, 1)),
        np.ones(6),
        (source,),
    )
    return ConstraintSet.build(name, [constraint])
