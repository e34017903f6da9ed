"""The RFC 9457 problem document every error answer is, and its place in the OpenAPI document."""

from __future__ import annotations

from http import HTTPStatus
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from . import examples


class _Answer(BaseModel):
    model_config = ConfigDict(extra="allow")


class ProblemOut(_Answer):
    """An RFC 9457 problem document; extension members depend on ``type``."""

    model_config = ConfigDict(json_schema_extra={"examples": [examples.PROBLEM]})

    type: str
    title: str
    status: int
    detail: str
    instance: str


class ProblemTypeOut(BaseModel):
    """What a problem ``type`` of this service means (``/problems/<slug>``)."""

    model_config = ConfigDict(extra="forbid")

    type: str = Field(description="The type's URI, e.g. `/problems/syntax-error`.")
    title: str
    status: int
    description: str


#: Where the OpenAPI document keeps :class:`ProblemOut` (``app.py`` puts it there).
PROBLEM_SCHEMA_REF = "#/components/schemas/ProblemOut"


def problem_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` entries: a problem document (``application/problem+json``, the
    only media type error answers have) for each status."""
    # No "model": FastAPI would put its schema under the route's media type, application/json.
    return {
        status: {
            "description": HTTPStatus(status).phrase + " (problem details)",
            "content": {"application/problem+json": {"schema": {"$ref": PROBLEM_SCHEMA_REF}}},
        }
        for status in statuses
    }


def problem_schema() -> dict[str, Any]:
    """The JSON schema of :class:`ProblemOut` for the document's ``components/schemas``."""
    return ProblemOut.model_json_schema(ref_template="#/components/schemas/{model}")
