"""The rank test (SPEC Eq. 7) of a checked step, as an execution runs it; its cost up front."""

from __future__ import annotations

from typing import Any

import numpy as np
from symbolink.core import ConstraintSet


def rank_work(chains_per_step: list[int], samples: int) -> int:
    """An upper bound of the (chain pair × sample) evaluations of the rank tests of a request:
    every pair of a step's chains, ``samples`` configurations each."""
    return sum(n * (n - 1) // 2 for n in chains_per_step) * samples


def rank_tests(
    step: ConstraintSet, index: int, robot: Any, scene: Any, samples: int, seed: int
) -> list[Any] | None:
    """Eq. 7 for the step's chains on different reference objects, as an execution runs it.

    Uses the controller's own test (:meth:`StepController.rank_test`) with the seeding of
    ``execute_step``, so the findings equal those of the execution report. None for an
    incompatible step (it would not be executed).
    """
    from symbolink.controller import ExecutionOptions, StepController

    if not step.compatible:
        return None
    options = ExecutionOptions(rank_samples=samples, seed=seed)
    controller = StepController(step, robot, scene, options)
    findings = controller.rank_test(np.random.default_rng((seed, index)))
    return list(findings)
