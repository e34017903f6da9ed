"""An ASGI middleware that vets request bodies before anything parses them.

For POST/PUT/PATCH with a body it answers, as a problem document:

* 413 when ``Content-Length`` exceeds the limit (without reading the body), or when the body,
  counted while it streams in (chunked uploads have no length), grows past it;
* 415 when the content type is not ``application/json`` (or ``application/*+json``), or names a
  charset other than UTF-8;
* 400 when the body is not UTF-8 (with the byte offset) or not strict JSON
  (:func:`symbolink.core.strict_json.strict_loads`: not JSON, with line and column; nesting too
  deep; ``NaN`` / ``Infinity``, not JSON, though Python's parser accepts them; an integer of
  more than 4300 digits, which ``int()`` refuses; a member given twice in one object). A number
  beyond the float range is left to the schema, which refuses it at its field (not finite).

A body that passes is handed on unchanged (replayed from memory; it is at most the limit),
and left with its JSON value in the scope for a :class:`~.lean_route.LeanRoute`.
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable, MutableMapping
from typing import Any

from starlette.datastructures import Headers
from symbolink.core.strict_json import CONSTANT, INTEGER, MEMBER, SYNTAX, JsonRefusal, strict_loads

from .lean_route import BODY_KEY
from .problems import problem_response

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

_METHODS_WITH_BODY = frozenset({"POST", "PUT", "PATCH"})


def _is_json(content_type: str) -> tuple[bool, str | None]:
    """Whether ``content_type`` is JSON, and the charset it names (lower case) if any."""
    media, _, params = content_type.partition(";")
    media = media.strip().lower()
    maintype, _, subtype = media.partition("/")
    ok = maintype == "application" and (subtype == "json" or subtype.endswith("+json"))
    charset = None
    for param in params.split(";"):
        key, _, value = param.partition("=")
        if key.strip().lower() == "charset":
            charset = value.strip().strip('"').lower()
    return ok, charset


Failure = tuple[str, str, dict[str, Any]]


def check_json_body(body: bytes) -> tuple[Failure | None, Any]:
    """Why ``body`` is not strict UTF-8 JSON, ``(slug, detail, extensions)``, or None when it
    is; and its JSON value (None when it is not JSON)."""
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as error:
        return (
            "malformed-body",
            f"the body is not valid UTF-8: {error.reason} at byte {error.start}",
            {"position": error.start},
        ), None
    try:
        return None, strict_loads(text)
    except JsonRefusal as refusal:
        return ("malformed-body", *_refusal_detail(refusal)), None


def _refusal_detail(refusal: JsonRefusal) -> tuple[str, dict[str, Any]]:
    """The problem's detail and extensions for a body :func:`.strict_loads` refused."""
    where = {"line": refusal.line, "column": refusal.column, "position": refusal.position}
    at = f"line {refusal.line}, column {refusal.column}"
    if refusal.kind == MEMBER:
        return (
            f"the member {refusal.what!r} is given twice in one JSON object; give each member "
            "once (JSON parsers differ on which one counts)",
            {"member": refusal.what},
        )
    if refusal.kind == CONSTANT:
        return (
            f"{refusal.what} is not a JSON value ({at}); JSON has no NaN or Infinity: send a "
            "finite number, or null for an unbounded range end",
            where,
        )
    if refusal.kind == INTEGER:
        return f"{refusal.what} at {at}; send a smaller number", where
    if refusal.kind == SYNTAX:
        return f"the body is not valid JSON: {refusal.what} at {at}", where
    return "the JSON body nests too deeply", {}


class BodyGuard:
    """Size, media-type and JSON checks of request bodies; ``max_bytes`` in [bytes]."""

    def __init__(self, app: ASGIApp, *, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] not in _METHODS_WITH_BODY:
            await self.app(scope, receive, send)
            return
        path = scope.get("path", "")
        headers = Headers(scope=scope)
        refusal = self._length_refusal(path, headers.get("content-length"))
        if refusal is not None:
            await _answer(scope, send, refusal)
            return
        body = await self._read_body(receive)
        if body is _CLIENT_LEFT:
            return
        if body is _TOO_LARGE:
            await _answer(scope, send, self._too_large(path, None))
            return
        if body:
            refusal = _content_refusal(path, headers.get("content-type", ""), body, scope)
            if refusal is not None:
                await _answer(scope, send, refusal)
                return

        replayed = False

        async def replay() -> Message:
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)

    def _length_refusal(self, path: str, length: str | None) -> Any:
        """The problem answer to a malformed or too large ``Content-Length``; None if fine."""
        if length is None:
            return None
        if not length.strip().isdigit():
            return problem_response(path, "malformed-body", f"bad Content-Length {length!r}")
        if int(length) > self.max_bytes:
            return self._too_large(path, int(length))
        return None

    async def _read_body(self, receive: Receive) -> bytes | object:
        """The whole body, counted while it streams in: ``_TOO_LARGE`` once it passes the
        limit, ``_CLIENT_LEFT`` when the client disconnects first."""
        chunks: list[bytes] = []
        total = 0
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                return _CLIENT_LEFT
            chunk = message.get("body", b"")
            total += len(chunk)
            if total > self.max_bytes:
                return _TOO_LARGE
            chunks.append(chunk)
            if not message.get("more_body", False):
                return b"".join(chunks)

    def _too_large(self, path: str, length: int | None) -> Any:
        said = f" ({length} bytes)" if length is not None else ""
        return problem_response(
            path,
            "body-too-large",
            f"the request body{said} exceeds the limit of {self.max_bytes} bytes",
            extensions={"limit": self.max_bytes},
            headers={"Connection": "close"},
        )


#: What :meth:`BodyGuard._read_body` returns instead of a body.
_TOO_LARGE, _CLIENT_LEFT = object(), object()


def _content_refusal(path: str, content_type: str, body: bytes, scope: Scope) -> Any:
    """The problem answer to a body that is not UTF-8 JSON (415 or 400); None when it is, and
    then the body and its JSON value are left in the scope for a lean route."""
    ok, charset = _is_json(content_type)
    if not ok or charset not in (None, "utf-8", "utf8"):
        shown = content_type or "none"
        return problem_response(
            path,
            "unsupported-media-type",
            f"content type {shown!r} is not accepted; send application/json (UTF-8)",
            extensions={"accepted": ["application/json"]},
        )
    failure, value = check_json_body(body)
    if failure is not None:
        slug, detail, extensions = failure
        return problem_response(path, slug, detail, extensions=extensions)
    scope[BODY_KEY] = (body, value)  # for a lean route: no second decoding
    return None


async def _answer(scope: Scope, send: Send, response: Any) -> None:
    """Send ``response`` without reading what is left of the request."""

    async def no_body() -> Message:
        return {"type": "http.disconnect"}

    await response(scope, no_body, send)
