"""``/v1/kb``: what the serving knowledge base knows, and its reload."""

from __future__ import annotations

import secrets
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Request, Response
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from starlette.concurrency import run_in_threadpool

from ..errors import InvalidCredentials, MissingCredentials, ReloadDisabled
from ..kb_answers import (
    ActionOut,
    KnowledgeInfoOut,
    ObjectOut,
    ReloadOut,
    SynonymOut,
    actions_wire,
    objects_wire,
    synonyms_wire,
)
from ..pipeline import encode
from ..problem_models import problem_responses
from ..services import ServicesDep
from ..settings import Settings

router = APIRouter(prefix="/v1/kb", tags=["knowledge base"])


def none_match(header: str | None, etag: str) -> bool:
    """Whether ``If-None-Match: header`` matches ``etag`` (RFC 9110 §13.1.2): ``*`` matches
    any current representation; entity tags compare weakly (``W/"x"`` matches ``"x"``)."""
    if header is None:
        return False
    tags = {tag.strip().removeprefix("W/") for tag in header.split(",")}
    return "*" in tags or etag.removeprefix("W/") in tags


async def _cached_listing(request: Request, services: Any, name: str, build: Any) -> Response:
    """A listing of the serving snapshot, with its digest as ETag (304 when unchanged); built
    and encoded in the worker pool once per snapshot."""
    kb = services.state.require()
    etag = f'"{kb.digest}"'
    headers = {"ETag": etag, "Cache-Control": "no-cache"}
    if none_match(request.headers.get("if-none-match"), etag):
        return Response(status_code=304, headers=headers)
    key = (kb.digest, name, b"")
    answer = services.cache.get(key)
    if answer is None:
        answer = await services.work.run(lambda: encode(build(kb)))
        services.cache.put(key, answer)
    return Response(answer, media_type="application/json", headers=headers)


_ETAG = {
    "ETag": {
        "description": "The serving snapshot's digest, quoted; send it back as `If-None-Match`.",
        "schema": {"type": "string"},
    },
    "Cache-Control": {
        "description": "`no-cache`: revalidate with the ETag.",
        "schema": {"type": "string"},
    },
}

#: The listings' answers: 200 with the ETag, 304 when ``If-None-Match`` names it, 503.
LISTING_RESPONSES: dict[int | str, dict[str, Any]] = {
    200: {"headers": _ETAG},
    304: {
        "description": "Not Modified: `If-None-Match` names the serving snapshot's ETag (no body).",
        "headers": _ETAG,
    },
    **problem_responses(503),
}


@router.get("", response_model=KnowledgeInfoOut, responses=problem_responses(503))
async def kb_info(services: ServicesDep) -> Response:
    """The serving snapshot: digest, source file, when it was loaded, counts."""
    services.state.require()
    snapshot = services.state.current
    assert snapshot is not None
    return Response(encode(KnowledgeInfoOut.wire_of(snapshot)), media_type="application/json")


@router.get("/actions", response_model=list[ActionOut], responses=LISTING_RESPONSES)
async def actions(request: Request, services: ServicesDep) -> Response:
    """Actions with their relation→axis rules, position/force kind and phrases."""
    return await _cached_listing(request, services, "kb/actions", actions_wire)


@router.get("/objects", response_model=list[ObjectOut], responses=LISTING_RESPONSES)
async def objects(request: Request, services: ServicesDep) -> Response:
    """Objects and parts with their sizes [m], linkage, parts and KnowRob alignment."""
    return await _cached_listing(request, services, "kb/objects", objects_wire)


@router.get("/synonyms", response_model=list[SynonymOut], responses=LISTING_RESPONSES)
async def synonyms(request: Request, services: ServicesDep) -> Response:
    """Every phrase the synonym lookup knows, the action it names and its move/keep mode."""
    return await _cached_listing(request, services, "kb/synonyms", synonyms_wire)


#: The reload token as an OpenAPI security scheme; a missing or non-Bearer header gives None.
bearer = HTTPBearer(
    auto_error=False,
    scheme_name="reload token",
    description="The value of SYMBOLINK_RELOAD_TOKEN.",
)


def check_token(settings: Settings, token: str | None) -> None:
    """Raise unless ``token`` (from ``Authorization: Bearer <token>``) is the reload token."""
    if not settings.reload_enabled:
        raise ReloadDisabled(
            "reloading is disabled on this server: no reload token is configured (set "
            "SYMBOLINK_RELOAD_TOKEN to enable POST /v1/kb/reload)"
        )
    if not token:
        raise MissingCredentials("send the reload token as 'Authorization: Bearer <token>'")
    expected = settings.reload_token.get_secret_value().encode()  # type: ignore[union-attr]
    if not secrets.compare_digest(token.encode(), expected):
        raise InvalidCredentials("the reload token is not valid")


@router.post(
    "/reload",
    response_model=ReloadOut,
    responses=problem_responses(401, 403, 422),
    summary="Reload the ontology (bearer token)",
)
async def reload(
    services: ServicesDep,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)],
) -> Response:
    """Load, reason and compile the configured ontology again and swap it in atomically.

    An unreadable or inconsistent ontology is refused (422, with the reasons) and the previous
    snapshot keeps serving. Needs `Authorization: Bearer <SYMBOLINK_RELOAD_TOKEN>`; with no
    token configured reloading is disabled (403). With several worker processes, each holds its
    own snapshot: this reloads the one that answers (use `--watch` to reload them all).
    """
    check_token(services.settings, credentials.credentials if credentials else None)
    previous, current = await run_in_threadpool(services.state.reload, "api")
    answer = ReloadOut.of(previous, current).model_dump(exclude_defaults=True)
    return Response(encode(answer), media_type="application/json")
