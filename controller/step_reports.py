"""What a step controller reports about its chains: the rank test (Eq. 7) between chains on
different reference objects, and every chain's important axes at the last configuration."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .rank_conflict import rank_conflict
from .report import AxisReport, ChainReport, RankFinding

if TYPE_CHECKING:  # pragma: no cover
    from .step_controller import StepController


def rank_findings(controller: StepController, rng: np.random.Generator) -> tuple[RankFinding, ...]:
    """Eq. 7 for every pair of chains on different reference objects, at random q."""
    opts = controller.options
    pairs = [
        (i, j)
        for i in range(len(controller.chains))
        for j in range(i + 1, len(controller.chains))
        if controller.chains[i].constraint.object != controller.chains[j].constraint.object
    ]
    if not pairs or opts.rank_samples == 0:
        return ()
    lower, upper = controller.robot.q_lower, controller.robot.q_upper
    samples = [
        tuple(s.jacobian for s in controller.evaluate(rng.uniform(lower, upper)))
        for _ in range(opts.rank_samples)
    ]
    findings = []
    for i, j in pairs:
        first, second = controller.chains[i], controller.chains[j]
        result = rank_conflict(
            [s[i] for s in samples],
            [s[j] for s in samples],
            tol=opts.rank_tolerance,
            weights_1=first.constraint.weights,
            weights_2=second.constraint.weights,
        )
        findings.append(
            RankFinding(
                first=first.label,
                second=second.label,
                conflict=result.conflict,
                conflict_fraction=result.conflict_fraction,
                orthogonal=result.orthogonal,
                samples=result.samples,
            )
        )
    return tuple(findings)


def chain_reports(controller: StepController) -> tuple[ChainReport, ...]:
    """Every chain's important axes at the last evaluated configuration."""
    reports = []
    for chain, state, force in zip(
        controller.chains, controller.states, controller.forces, strict=True
    ):
        c = chain.constraint
        axes = []
        for i, axis in enumerate(c.axes):
            if not c.weights[i]:
                continue
            force_range = c.force_range(i)
            bounded = not force_range.is_unbounded
            axes.append(
                AxisReport(
                    axis=axis,
                    value=float(state.values[i]),
                    range=c.position_range(i),
                    satisfied=bool(state.satisfied[i]),
                    force=(float(force[i]) if force is not None else 0.0) if bounded else None,
                    force_range=force_range if bounded else None,
                )
            )
        reports.append(
            ChainReport(
                label=chain.label,
                tool=c.tool,
                object=c.object,
                linkage=c.linkage.value,
                priority=c.priority,
                axes=tuple(axes),
            )
        )
    return tuple(reports)
