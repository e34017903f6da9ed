"""``POST /v1/translate``: designator, triple or plan text (or triples) → constraint sets."""

from __future__ import annotations

from fastapi import APIRouter, Request, Response
from symbolink.core import SymbolinkError

from ..answers import TranslationOut
from ..lean_route import LeanRoute, vetted_body
from ..models import TranslateRequest
from ..pipeline import sized_answer, translate
from ..problem_models import problem_responses
from ..services import ServicesDep

router = APIRouter(prefix="/v1", tags=["plans"], route_class=LeanRoute)


@router.post(
    "/translate",
    response_model=TranslationOut,
    responses=problem_responses(400, 413, 415, 422, 429, 503),
    summary="Translate a plan into constraint sets",
)
async def translate_plan(body: TranslateRequest, request: Request, services: ServicesDep):
    """Translate designator/plan text or triples into constraint sets (docs/wire-format.md).

    Instructions that cannot be completed (unknown action, missing object) are reported in
    `ignored` with the reason; a syntax error is a 422 problem with `line`, `column` and
    `expected`. Answers to identical bodies are cached per KB digest. Parsing, translation and
    encoding run in the worker pool (429 when it and its queue are full).
    """
    kb = services.state.require()
    settings = services.settings
    raw, _ = await vetted_body(request)
    key = (kb.digest, "translate", raw)
    cached = services.cache.get(key)
    if cached is not None:
        services.metrics.cache.labels(result="hit").inc()
        return Response(cached, media_type="application/json")
    services.metrics.cache.labels(result="miss").inc()

    def work() -> tuple[bytes, int]:
        translation = translate(body, kb, settings)
        answer = sized_answer(TranslationOut.wire_bytes(translation), settings)
        return answer, len(translation.ignored)

    try:
        answer, ignored = await services.work.run(work)
    except SymbolinkError as error:
        services.metrics.translation_errors.labels(error=error.title).inc()
        raise
    if ignored:
        services.metrics.ignored.inc(ignored)
    services.cache.put(key, answer)
    return Response(answer, media_type="application/json")
