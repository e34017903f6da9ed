"""``/problems/<slug>``: what each problem ``type`` of this service means."""

from __future__ import annotations

from fastapi import APIRouter, Request
from starlette.exceptions import HTTPException

from ..problem_models import ProblemTypeOut, problem_responses
from ..problem_types import PROBLEM_TYPES

router = APIRouter(tags=["operations"])


@router.get("/problems", summary="Problem types", response_model=list[ProblemTypeOut])
async def problem_types() -> list[dict[str, object]]:
    """Every problem type this service answers with."""
    return [
        {"type": p.uri, "title": p.title, "status": p.status, "description": p.description}
        for p in PROBLEM_TYPES.values()
    ]


#: ``slug`` is read from the path rather than declared as a parameter: a declared one makes
#: FastAPI document a 422 validation error, which a string path segment can never cause.
_SLUG = {
    "parameters": [
        {
            "name": "slug",
            "in": "path",
            "required": True,
            "schema": {"type": "string", "title": "Slug"},
            "description": "A problem type's slug, e.g. `syntax-error`.",
        }
    ]
}


@router.get(
    "/problems/{slug}",
    summary="One problem type",
    response_model=ProblemTypeOut,
    responses=problem_responses(404),
    openapi_extra=_SLUG,
)
async def problem_type(request: Request) -> dict[str, object]:
    """The meaning of the problem type `/problems/<slug>` (404 for an unknown slug)."""
    slug = str(request.path_params["slug"])
    kind = PROBLEM_TYPES.get(slug)
    if kind is None:
        raise HTTPException(
            404, f"no problem type {slug!r}; known: {', '.join(sorted(PROBLEM_TYPES))}"
        )
    return {
        "type": kind.uri,
        "title": kind.title,
        "status": kind.status,
        "description": kind.description,
    }
