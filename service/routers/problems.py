"""``/problems/<slug>``: what each problem ``type`` of this service means."""

from __future__ import annotations

from fastapi import APIRouter
from starlette.exceptions import HTTPException

from ..problems import PROBLEM_TYPES

router = APIRouter(tags=["operations"])


@router.get("/problems", summary="Problem types")
async def problem_types() -> list[dict[str, object]]:
    """Every problem type this service answers with."""
    return [
        {"type": p.uri, "title": p.title, "status": p.status, "description": p.description}
        for p in PROBLEM_TYPES.values()
    ]


@router.get("/problems/{slug}", summary="One problem type")
async def problem_type(slug: str) -> dict[str, object]:
    """The meaning of the problem type `/problems/<slug>`."""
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
