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
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from symbolink.core import ConstraintError, SymbolinkError, UnknownNameError

from .errors import ServiceError
from .problem_types import PROBLEM_TYPES

log = logging.getLogger("symbolink.service")

PROBLEM_JSON = "application/problem+json"

#: Members RFC 9457 defines; an error's details never overwrite them.
_STANDARD = frozenset({"type", "title", "status", "detail", "instance"})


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
