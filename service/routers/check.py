"""``POST /v1/check``: compatibility (Eq. 6) of constraint sets, and the rank test (Eq. 7)."""

from __future__ import annotations

from typing import Any

import anyio
import numpy as np
from fastapi import APIRouter, Response
from symbolink.core import ConstraintSet

from ..errors import LimitExceeded
from ..models import CheckOut, CheckRequest, problem_responses
from ..pipeline import encode
from ..services import ServicesDep

router = APIRouter(prefix="/v1", tags=["plans"])


@router.post(
    "/check",
    response_model=CheckOut,
    responses=problem_responses(400, 413, 415, 422),
    summary="Check constraint sets for conflicts",
)
async def check(body: CheckRequest, services: ServicesDep) -> Response:
    """Check each step's chains (wire format, e.g. a /v1/translate answer) for conflicts.

    Constraints on the same chain and priority conflict on an axis when both weight it and their
    position (or force) ranges do not meet; the answer lists each conflict and the merged chains.
    With `rank_test` (or a `robot`/`scene`) the chains on different frames are also put through
    the rank test over `samples` random robot configurations.
    """
    settings = services.settings
    # Only a rank test samples configurations: without one, `samples` (default 32) asks for no
    # work, so a server allowing fewer still checks Eq. 6.
    if body.wants_rank_test and body.samples > settings.max_rank_samples:
        raise LimitExceeded(
            f"samples {body.samples} exceeds the limit of {settings.max_rank_samples}",
            limit=settings.max_rank_samples,
            requested=body.samples,
        )
    sets = [
        ConstraintSet.build(step.name, [chain.to_core() for chain in step.chains])
        for step in body.steps
    ]
    steps = [s.to_wire() for s in sets]
    answer: dict[str, Any] = {"steps": steps, "compatible": all(s.compatible for s in sets)}
    if body.wants_rank_test:
        runtime = services.runtime

        def run() -> list[list[dict[str, Any]] | None]:
            robot = runtime.robot(body.robot)
            scene = runtime.scene(body.scene)
            answer["robot"] = robot.name
            answer["scene"] = scene.name
            return [
                rank_tests(s, index, robot, scene, body.samples, body.seed)
                for index, s in enumerate(sets)
            ]

        results = await anyio.to_thread.run_sync(run, limiter=services.execution_limiter())
        for step, tests in zip(steps, results, strict=True):
            step["rank_tests"] = tests
            if tests is None:
                step["rank_test_skipped"] = "the step is incompatible (Eq. 6 conflicts)"
    return Response(encode(answer), media_type="application/json")


def rank_tests(
    step: ConstraintSet, index: int, robot: Any, scene: Any, samples: int, seed: int
) -> list[dict[str, Any]] | None:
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
    return [finding.to_wire() for finding in findings]
