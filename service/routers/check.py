"""``POST /v1/check``: compatibility (Eq. 6) of constraint sets, and the rank test (Eq. 7)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request, Response
from symbolink.core import ConstraintSet

from ..answers import write_json
from ..check_answers import CheckOut, check_answer
from ..check_models import CheckRequest
from ..disconnect import cancelled_on_disconnect
from ..errors import over_limit
from ..lean_route import LeanRoute
from ..pipeline import sized_answer
from ..problem_models import problem_responses
from ..rank import rank_work
from ..services import ServicesDep

router = APIRouter(prefix="/v1", tags=["plans"], route_class=LeanRoute)


@router.post(
    "/check",
    response_model=CheckOut,
    responses=problem_responses(400, 413, 415, 422, 429),
    summary="Check constraint sets for conflicts",
)
async def check(body: CheckRequest, request: Request, services: ServicesDep) -> Response:
    """Check each step's chains (wire format, e.g. a /v1/translate answer) for conflicts.

    Constraints on the same chain and priority conflict on an axis when both weight it and their
    position (or force) ranges do not meet; the answer lists each conflict (the first 100 per
    step; `conflict_count` counts all) and the merged chains. With `rank_test` (or a
    `robot`/`scene`) the chains on different frames are also put through the rank test over
    `samples` random robot configurations, in an execution worker bounded in wall time.
    """
    settings = services.settings
    chains = [len(step.chains) for step in body.steps]
    over_limit("chains of the request", sum(chains), settings.max_check_chains, "max_check_chains")
    # Only a rank test samples configurations: without one, `samples` (default 32) asks for no
    # work, so a server allowing fewer still checks Eq. 6.
    if body.wants_rank_test:
        over_limit("samples", body.samples, settings.max_rank_samples, "max_rank_samples")
        over_limit(
            "rank-test work (chain pairs × samples)",
            rank_work(chains, body.samples),
            settings.max_rank_work,
            "max_rank_work",
        )

    def build() -> list[ConstraintSet]:
        return [
            ConstraintSet.build(step.name, [chain.to_core() for chain in step.chains])
            for step in body.steps
        ]

    sets = await services.work.run(build)
    tests: list[Any] | None = None
    robot = scene = None
    if body.wants_rank_test:
        job = ("rank", body.robot, body.scene, tuple(sets), body.samples, body.seed)
        tests, (robot, scene) = await cancelled_on_disconnect(request, services.executions.run(job))

    def encode() -> bytes:
        return sized_answer(write_json(check_answer(sets, tests, robot, scene)), settings)

    encoded = await services.work.run(encode)
    return Response(encoded, media_type="application/json")
