"""``POST /v1/execute``: translate a plan and execute it on a simulated robot, bounded."""

from __future__ import annotations

from fastapi import APIRouter, Request, Response

from ..answers import IgnoredOut
from ..disconnect import ClientGone, cancelled_on_disconnect
from ..errors import ExecutionTimedOut, LimitExceeded, over_limit
from ..models import ExecuteOptionsIn, ExecuteRequest
from ..pipeline import encode, translate
from ..problem_models import problem_responses
from ..report_answers import ExecuteOut
from ..services import ServicesDep
from ..settings import Settings

router = APIRouter(prefix="/v1", tags=["plans"])


def bounded_options(options: ExecuteOptionsIn | None, steps: int, settings: Settings) -> dict:
    """``dt`` and ``step_timeout`` [s] for ``steps`` steps, within the settings' limits.

    Raises :class:`LimitExceeded` (422, naming the setting) for too many steps, a step timeout
    above the maximum, a control period below the minimum, a total simulated time above
    ``max_sim_time`` or too many rank samples.
    """
    dt = options.dt if options is not None and options.dt is not None else None
    timeout = (
        options.step_timeout
        if options is not None and options.step_timeout is not None
        else settings.max_step_timeout
    )
    over_limit("steps", steps, settings.max_steps, "max_steps")
    over_limit("step_timeout", timeout, settings.max_step_timeout, "max_step_timeout", " s")
    if dt is not None and dt < settings.min_dt:
        raise LimitExceeded(
            f"dt {dt} s is below the smallest control period {settings.min_dt} s (set by "
            "SYMBOLINK_MIN_DT)",
            limit=settings.min_dt,
            requested=dt,
            what="dt",
            setting="SYMBOLINK_MIN_DT",
        )
    over_limit(
        "simulated time",
        steps * timeout,
        settings.max_sim_time,
        "max_sim_time",
        " s",
        f"{steps} steps × {timeout} s; lower step_timeout or split the plan",
    )
    chosen: dict[str, float | int | str | bool] = {"step_timeout": timeout}
    if dt is not None:
        chosen["dt"] = dt
    if options is not None:
        if options.rank_samples is not None:
            over_limit(
                "rank_samples", options.rank_samples, settings.max_rank_samples, "max_rank_samples"
            )
            chosen["rank_samples"] = options.rank_samples
        if options.record_every is not None:
            chosen["record_every"] = options.record_every
        if options.seed is not None:
            chosen["seed"] = options.seed
        chosen["mode"] = options.mode
        chosen["collisions"] = options.collisions
    return chosen


@router.post(
    "/execute",
    response_model=ExecuteOut,
    responses=problem_responses(400, 413, 415, 422, 429, 503),
    summary="Translate and execute a plan in simulation",
)
async def execute(body: ExecuteRequest, request: Request, services: ServicesDep) -> Response:
    """Translate the plan, then run its steps with the task-function controller (simulated).

    `robot` names a URDF file in the server's robots folder (default: the bundled arm with a
    spatula); `scene` is an inline scene (default: the bundled pancake scene). The simulated
    time is bounded: steps × step_timeout ≤ the server's limit, else 422. Executions run in
    worker processes, a bounded number at once, each bounded in wall time (422
    `execution-timeout` with how far it got) and stopped when the client hangs up; when the
    queue of waiting executions is full, 429 with `Retry-After`.
    """
    from symbolink.controller import ExecutionOptions

    kb = services.state.require()
    settings = services.settings
    translation = await services.work.run(lambda: translate(body, kb, settings))
    chosen = bounded_options(body.options, len(translation.steps), settings)
    ExecutionOptions(**chosen)  # invalid options are refused here, not in the worker
    job = ("execute", body.robot, body.scene, translation.steps, chosen)
    try:
        report, reached = await cancelled_on_disconnect(request, services.executions.run(job))
    except (ExecutionTimedOut, ClientGone) as error:
        kind = "timeout" if isinstance(error, ExecutionTimedOut) else "cancelled"
        services.metrics.executions.labels(result=kind).inc()
        raise
    services.metrics.executions.labels(result="reached" if reached else "unreached").inc()
    # The report is serialised by ExecuteOut's `report` model in the worker (report_answers.py).
    ignored = encode([IgnoredOut.wire_of(i) for i in translation.ignored])
    answer = b'{"ignored":' + ignored + b',"report":' + report + b"}"
    over_limit("answer size", len(answer), settings.max_answer_bytes, "max_answer_bytes", " bytes")
    return Response(answer, media_type="application/json")
