"""Liveness, readiness and Prometheus metrics."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response

from ..kb_answers import HealthOut, ReadyOut
from ..pipeline import encode
from ..services import ServicesDep

router = APIRouter(tags=["operations"])


@router.get("/healthz", summary="Liveness", response_model=HealthOut)
async def healthz() -> dict[str, str]:
    """200 while the process serves HTTP (the knowledge base may still be loading)."""
    return {"status": "ok"}


@router.get(
    "/readyz",
    summary="Readiness",
    response_model=ReadyOut,
    responses={
        503: {
            "description": "No knowledge base is serving yet (loading or failed).",
            "model": ReadyOut,
        }
    },
)
async def readyz(services: ServicesDep) -> Response:
    """200 once a knowledge base serves (with its digest), 503 before.

    `last_reload` is the latest load attempt (startup, api or watch) and `last_error` the latest
    failed one: a failed reload leaves the service ready on the previous snapshot.
    """
    state = services.state
    snapshot = state.current
    body: dict[str, Any] = {
        "status": "ready" if snapshot is not None else "loading",
        "kb": snapshot,
        "last_reload": state.last_attempt,
        "last_error": state.last_failure,
        "watch": services.settings.watch,
    }
    if snapshot is None and state.last_attempt is not None and not state.last_attempt.ok:
        body["status"] = "failed"
    answer = encode(ReadyOut.wire_of(body))
    status = 200 if snapshot is not None else 503
    return Response(answer, status_code=status, media_type="application/json")


@router.get("/metrics", summary="Prometheus metrics", response_class=Response)
async def metrics(services: ServicesDep) -> Response:
    """This process' metrics in the Prometheus text format."""
    payload, content_type = services.metrics.exposition()
    return Response(payload, media_type=content_type)
