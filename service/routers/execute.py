"""``POST /v1/execute``: translate a plan and execute it on a simulated robot, bounded."""

from __future__ import annotations

from typing import Any

import anyio
from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool

from ..errors import LimitExceeded
from ..models import ExecuteOptionsIn, ExecuteOut, ExecuteRequest, problem_responses
from ..pipeline import encode, translate
from ..services import ServicesDep
from ..settings import Settings

router = APIRouter(prefix="/v1", tags=["plans"])


def bounded_options(options: ExecuteOptionsIn | None, steps: int, settings: Settings) -> dict:
    """``dt`` and ``step_timeout`` [s] for ``steps`` steps, within the settings' limits.

    Raises :class:`LimitExceeded` (422) for too many steps, a step timeout above the maximum, a
    control period below the minimum, or a total simulated time above ``max_sim_time``.
    """
    dt = options.dt if options is not None and options.dt is not None else None
    timeout = (
        options.step_timeout
        if options is not None and options.step_timeout is not None
        else settings.max_step_timeout
    )
    if steps > settings.max_steps:
        raise LimitExceeded(
            f"the plan has {steps} steps; at most {settings.max_steps} are executed per request",
            limit=settings.max_steps,
            requested=steps,
            what="steps",
        )
    if timeout > settings.max_step_timeout:
        raise LimitExceeded(
            f"step_timeout {timeout} s exceeds the limit of {settings.max_step_timeout} s",
            limit=settings.max_step_timeout,
            requested=timeout,
            what="step_timeout",
        )
    if dt is not None and dt < settings.min_dt:
        raise LimitExceeded(
            f"dt {dt} s is below the smallest control period {settings.min_dt} s",
            limit=settings.min_dt,
            requested=dt,
            what="dt",
        )
    total = steps * timeout
    if total > settings.max_sim_time:
        raise LimitExceeded(
            f"{steps} steps × {timeout} s = {total} s of simulated time exceeds the limit of "
            f"{settings.max_sim_time} s; lower step_timeout or split the plan",
            limit=settings.max_sim_time,
            requested=total,
            what="simulated time",
        )
    chosen: dict[str, float | int] = {"step_timeout": timeout}
    if dt is not None:
        chosen["dt"] = dt
    if options is not None:
        if options.rank_samples is not None:
            if options.rank_samples > settings.max_rank_samples:
                raise LimitExceeded(
                    f"rank_samples {options.rank_samples} exceeds the limit of "
                    f"{settings.max_rank_samples}",
                    limit=settings.max_rank_samples,
                    requested=options.rank_samples,
                    what="rank_samples",
                )
            chosen["rank_samples"] = options.rank_samples
        if options.record_every is not None:
            chosen["record_every"] = options.record_every
        if options.seed is not None:
            chosen["seed"] = options.seed
    return chosen


@router.post(
    "/execute",
    response_model=ExecuteOut,
    responses=problem_responses(400, 413, 415, 422, 503),
    summary="Translate and execute a plan in simulation",
)
async def execute(body: ExecuteRequest, services: ServicesDep) -> Response:
    """Translate the plan, then run its steps with the task-function controller (simulated).

    `robot` names a URDF file in the server's robots folder (default: the bundled arm with a
    spatula); `scene` is an inline scene (default: the bundled pancake scene). The simulated
    time is bounded: steps × step_timeout ≤ the server's limit, else 422. Executions run in
    worker threads, a bounded number at once; the rest wait.
    """
    from symbolink.controller import ExecutionOptions
    from symbolink.controller import execute as run_steps

    kb = services.state.require()
    settings = services.settings
    translation = await run_in_threadpool(translate, body, kb, settings)
    options = ExecutionOptions(**bounded_options(body.options, len(translation.steps), settings))
    runtime = services.runtime

    def run() -> dict[str, Any]:
        robot = runtime.robot(body.robot)
        scene = runtime.scene(body.scene)
        report = run_steps(translation.steps, robot, scene, options)
        return report.to_wire()

    report = await anyio.to_thread.run_sync(run, limiter=services.execution_limiter())
    reached = bool(report.get("reached", False))
    services.metrics.executions.labels(result="reached" if reached else "unreached").inc()
    answer = {"ignored": [i.to_wire() for i in translation.ignored], "report": report}
    return Response(encode(answer), media_type="application/json")
