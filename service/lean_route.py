"""A FastAPI route that answers its JSON-body POST without FastAPI's per-request machinery.

``/v1/translate`` and ``/v1/check`` take one JSON body model and the app's services. FastAPI's
own handler reads the body, decodes its JSON (which :class:`~.body_guard.BodyGuard` has
already done to vet it), solves the dependencies (the services, the request) and opens two
exit stacks for every request: about a third of a translation's CPU. :class:`LeanRoute`
keeps the route as FastAPI declared it (path, methods, models, responses: the OpenAPI document
is the same) and replaces only its handling: the JSON value the body guard decoded is
validated once by the route's own body field (FastAPI's validation, so every 422 is the
same), and the endpoint is called with it, the request and the services.

An endpoint of a lean route has the signature ``(body, request, services)`` and returns a
:class:`~starlette.responses.Response`; its exceptions reach the app's exception handlers as
those of any route.
"""

from __future__ import annotations

import json
from typing import Any

from fastapi.dependencies.utils import get_missing_field_error
from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from starlette.requests import Request
from starlette.types import Receive, Scope, Send

#: The scope key under which the body guard leaves a vetted body: ``(raw bytes, JSON value)``.
BODY_KEY = "symbolink.body"


async def vetted_body(request: Request) -> tuple[bytes, Any]:
    """The request's body and its JSON value (None when the body is empty), as the body guard
    decoded them; read and decoded here when no guard ran (an app built without it)."""
    vetted = request.scope.get(BODY_KEY)
    if vetted is not None:
        return vetted
    raw = await request.body()
    try:
        return raw, json.loads(raw) if raw else None
    except ValueError as error:  # as FastAPI answers a body that is not JSON
        where = getattr(error, "pos", 0)
        raise RequestValidationError(
            [{"type": "json_invalid", "loc": ("body", where), "msg": "JSON decode error"}],
            body=raw,
        ) from None


class LeanRoute(APIRoute):
    """An :class:`~fastapi.routing.APIRoute` whose requests are handled by :meth:`handle`:
    one validation of the body, no dependency solving (see the module's docstring)."""

    async def handle(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Answer one request (a method the route does not take: FastAPI's 405)."""
        if self.body_field is None or scope["method"] not in self.methods:
            await super().handle(scope, receive, send)
            return
        request = Request(scope, receive, send)
        raw, value = await vetted_body(request)
        if not raw:
            errors = [get_missing_field_error(loc=("body",))]
        else:
            value, errors = self.body_field.validate(value, {}, loc=("body",))
        if errors:
            raise RequestValidationError(errors, body=value)
        response = await self.endpoint(value, request, request.app.state.services)
        await response(scope, receive, send)
