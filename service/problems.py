"""RFC 9457 problem details: one handler per domain error, plus HTTP, validation and catch-all.

Every error answer is ``application/problem+json`` with ``type``, ``title``, ``status``,
``detail``, ``instance`` (the request path) and the error's own data as extension members
(a syntax error's ``line``, ``column``, ``expected``; an unknown name's ``known`` list, ...).
``type`` is a relative URI, ``/problems/<slug>``, which this service answers with a short
description of the problem type.

Status rule: 400 = the body is not JSON at all; 413 = too large; 415 = not JSON by its content
type; 422 = JSON that does not describe a valid request (schema or domain: syntax error in the
plan text, unknown name, invalid scene, limit exceeded, rejected ontology); 401/403 = reload
credentials; 503 = the knowledge base is not loaded yet; 500 only for a bug (no traceback leaks).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from symbolink.core import ConstraintError, SymbolinkError, UnknownNameError

from .errors import ServiceError

log = logging.getLogger("symbolink.service")

PROBLEM_JSON = "application/problem+json"

#: Members RFC 9457 defines; an error's details never overwrite them.
_STANDARD = frozenset({"type", "title", "status", "detail", "instance"})


@dataclass(frozen=True, slots=True)
class ProblemType:
    """One kind of problem this service reports, served at ``/problems/<slug>``."""

    slug: str
    title: str
    status: int
    description: str

    @property
    def uri(self) -> str:
        return f"/problems/{self.slug}"


def _types(*items: ProblemType) -> dict[str, ProblemType]:
    return {item.slug: item for item in items}


PROBLEM_TYPES: dict[str, ProblemType] = _types(
    ProblemType(
        "malformed-body",
        "malformed request body",
        400,
        "The body is not valid UTF-8 JSON (or uses NaN/Infinity, which JSON does not have). "
        "The problem says where: byte offset, or line and column.",
    ),
    ProblemType(
        "body-too-large",
        "request body too large",
        413,
        "The body exceeds the configured limit (SYMBOLINK_MAX_BODY_BYTES); nothing was parsed.",
    ),
    ProblemType(
        "unsupported-media-type",
        "unsupported media type",
        415,
        "Send the body as application/json (UTF-8).",
    ),
    ProblemType(
        "invalid-request",
        "invalid request",
        422,
        "The JSON does not match the request schema; `errors` lists each location and why.",
    ),
    ProblemType(
        "syntax-error",
        "syntax error",
        422,
        "The designator, triple or plan text cannot be read; `line`, `column`, `line_text` and "
        "`expected` say where and what would have been valid.",
    ),
    ProblemType(
        "invalid-expression",
        "invalid offset expression",
        422,
        "An offset expression cannot be parsed or evaluated.",
    ),
    ProblemType(
        "unknown-name",
        "unknown name",
        422,
        "A name (step, object, frame, ...) is not known; `known` lists the valid ones and "
        "`suggestions` the close ones.",
    ),
    ProblemType(
        "invalid-constraint",
        "invalid constraint",
        422,
        "Numbers that cannot describe a linkage constraint (range with lo > hi, bad weights).",
    ),
    ProblemType(
        "ontology-error",
        "ontology error",
        422,
        "The ontology cannot be loaded, or the reasoner found it inconsistent.",
    ),
    ProblemType(
        "ontology-rejected",
        "ontology rejected",
        422,
        "A reload was refused because the new ontology is unreadable or inconsistent; the "
        "previous knowledge base keeps serving (`serving_digest`).",
    ),
    ProblemType(
        "invalid-scene", "invalid scene", 422, "The scene JSON is invalid; the detail says where."
    ),
    ProblemType(
        "invalid-robot", "invalid robot model", 422, "The robot model cannot be loaded or queried."
    ),
    ProblemType(
        "robot-not-allowed",
        "robot not allowed",
        422,
        "Robots are read only from the configured folder (SYMBOLINK_ROBOTS_DIR); `known` lists "
        "the URDF files there.",
    ),
    ProblemType(
        "controller-error",
        "controller error",
        422,
        "The controller cannot execute what was asked (incompatible step, bad options).",
    ),
    ProblemType(
        "limit-exceeded",
        "request exceeds a limit",
        422,
        "The request asks for more work than allowed (instructions, steps, members, simulated "
        "time, samples, answer size); `limit` and `requested` give the numbers, `setting` the "
        "environment variable that sets the limit.",
    ),
    ProblemType(
        "service-busy",
        "service busy",
        429,
        "Every worker is busy and the queue of waiting requests is full (SYMBOLINK_MAX_QUEUED "
        "and SYMBOLINK_MAX_QUEUED_EXECUTIONS); retry after `Retry-After` seconds.",
    ),
    ProblemType(
        "execution-timeout",
        "execution timed out",
        422,
        "An execution or rank test ran longer than SYMBOLINK_EXECUTION_WALL_TIMEOUT [s] of wall "
        "time and was stopped; `completed_steps` and `steps` say how far it got.",
    ),
    ProblemType(
        "client-closed-request",
        "client closed request",
        499,
        "The client hung up before the answer was ready; its execution was stopped. Only the "
        "server's log and metrics see this.",
    ),
    ProblemType(
        "reload-disabled",
        "reload disabled",
        403,
        "No reload token is configured (SYMBOLINK_RELOAD_TOKEN), so POST /v1/kb/reload is off.",
    ),
    ProblemType(
        "missing-credentials",
        "missing credentials",
        401,
        "Send `Authorization: Bearer <token>`.",
    ),
    ProblemType(
        "invalid-credentials", "invalid credentials", 403, "The bearer token is not the right one."
    ),
    ProblemType(
        "kb-not-ready",
        "knowledge base not ready",
        503,
        "The knowledge base is still loading, or its first load failed (see /readyz).",
    ),
    ProblemType(
        "symbolink-error", "request refused", 422, "The request was refused; see the detail."
    ),
    ProblemType(
        "internal-error",
        "internal server error",
        500,
        "A bug: the request could not be answered. The server log has the details.",
    ),
)


class ProblemResponse(JSONResponse):
    """A JSON answer that no content can make fail: non-finite numbers become null, lone
    surrogates (from ``\\ud800`` escapes in a request that an error message quotes) JSON
    escapes."""

    def render(self, content: Any) -> bytes:
        from .pipeline import encode

        return encode(content)


def problem_response(
    instance: str,
    slug: str,
    detail: str,
    *,
    status: int | None = None,
    title: str | None = None,
    headers: Mapping[str, str] | None = None,
    extensions: Mapping[str, Any] | None = None,
) -> JSONResponse:
    """A problem document of the registered type ``slug`` (``about:blank`` when unknown)."""
    kind = PROBLEM_TYPES.get(slug)
    status = status if status is not None else (kind.status if kind else 500)
    body: dict[str, Any] = {
        "type": kind.uri if kind else "about:blank",
        "title": title or (kind.title if kind else HTTPStatus(status).phrase),
        "status": status,
        "detail": detail,
        "instance": instance,
    }
    for key, value in (extensions or {}).items():
        if key not in _STANDARD:
            body[key] = value
    return ProblemResponse(
        jsonable_encoder(body),
        status_code=status,
        headers=dict(headers or {}),
        media_type=PROBLEM_JSON,
    )


def _instance(request: Request) -> str:
    return request.url.path


def _domain_handler(slug: str):
    async def handle(request: Request, exc: Exception) -> JSONResponse:
        assert isinstance(exc, SymbolinkError)
        return problem_response(
            _instance(request),
            slug,
            exc.message,
            title=PROBLEM_TYPES[slug].title,
            extensions=exc.details,
        )

    return handle


async def _service_error(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, ServiceError)
    return problem_response(
        _instance(request),
        exc.slug,
        exc.message,
        status=exc.status,
        title=exc.title,
        headers=exc.headers,
        extensions=exc.details,
    )


def _location(loc: tuple[Any, ...] | list[Any]) -> str:
    """``('body', 'triples', 0)`` → ``body.triples[0]``."""
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


async def _validation_error(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestValidationError)
    errors = [
        {
            "loc": list(error.get("loc", ())),
            "location": _location(error.get("loc", ())),
            "msg": str(error.get("msg", "")).removeprefix("Value error, "),
            "type": error.get("type", ""),
        }
        for error in exc.errors()
    ]
    first = errors[0] if errors else {"location": "body", "msg": "invalid"}
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return problem_response(
        _instance(request),
        "invalid-request",
        f"{first['location']}: {first['msg']}{more}",
        extensions={"errors": errors},
    )


async def _http_error(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, StarletteHTTPException)
    status = exc.status_code
    detail = exc.detail if isinstance(exc.detail, str) else HTTPStatus(status).description
    if status == 404 and detail == "Not Found":
        detail = f"no resource at {request.url.path}; see /docs for the API"
    return problem_response(
        _instance(request), "", detail, status=status, headers=exc.headers or None
    )


async def _internal_error(request: Request, exc: Exception) -> JSONResponse:
    if isinstance(exc, RecursionError | MemoryError):  # input too deep or too large for a step
        return problem_response(
            _instance(request),
            "limit-exceeded",
            f"the request needs more {'depth' if isinstance(exc, RecursionError) else 'memory'} "
            "than the server allows; send a smaller or flatter one",
        )
    log.exception("unhandled error on %s %s", request.method, request.url.path, exc_info=exc)
    return problem_response(
        _instance(request),
        "internal-error",
        "the server could not answer this request; the error was logged",
    )


def _domain_errors() -> list[tuple[type[Exception], str]]:
    """Domain error classes and their problem types, most specific first."""
    from symbolink.controller.errors import ControllerError, RobotModelError, SceneError
    from symbolink.grammar import ExpressionError, GrammarError
    from symbolink.kb import KnowledgeBaseError

    return [
        (GrammarError, "syntax-error"),
        (ExpressionError, "invalid-expression"),
        (UnknownNameError, "unknown-name"),
        (ConstraintError, "invalid-constraint"),
        (KnowledgeBaseError, "ontology-error"),
        (SceneError, "invalid-scene"),
        (RobotModelError, "invalid-robot"),
        (ControllerError, "controller-error"),
        (SymbolinkError, "symbolink-error"),
    ]


def install_problem_handlers(app: FastAPI) -> None:
    """Register one handler per domain error, the HTTP/validation ones and the catch-all."""
    for error_class, slug in _domain_errors():
        app.add_exception_handler(error_class, _domain_handler(slug))
    app.add_exception_handler(ServiceError, _service_error)
    app.add_exception_handler(RequestValidationError, _validation_error)
    app.add_exception_handler(StarletteHTTPException, _http_error)
    app.add_exception_handler(Exception, _internal_error)
