"""``symbolink.client``: a small typed client of the symbolink service, sync and async (httpx).

Needs ``httpx`` (``pip install 'symbolink[client]'``); imports nothing else of symbolink, so a
planner can use it without the knowledge base, the controller or their dependencies::

    from symbolink.client import Client
    with Client("http://127.0.0.1:8000") as service:
        answer = service.translate(text="('lift', 'spatula')")
        report = service.execute(text=open("examples/pancake.plan").read())

``AsyncClient`` has the same methods as coroutines. Answers are the service's JSON (the wire
format, ``docs/wire-format.md``) as dicts; an error answer raises :class:`ServiceError` carrying
the RFC 9457 problem document (``status``, ``type``, ``title``, ``detail`` and, for a syntax
error, ``line``, ``column``, ``expected``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import httpx

__all__ = ["AsyncClient", "Client", "ServiceError"]

#: Seconds to wait for an answer; an execution of the pancake plan takes a few.
DEFAULT_TIMEOUT = 120.0

Triple = Sequence[str | None]
JSON = dict[str, Any]


class ServiceError(Exception):
    """An error answer: ``status`` (HTTP) and ``problem`` (the problem document)."""

    def __init__(self, status: int, problem: JSON) -> None:
        self.status = status
        self.problem = problem
        title = problem.get("title") or f"HTTP {status}"
        super().__init__(f"{status} {title}: {problem.get('detail', '')}".rstrip(": "))

    @property
    def type(self) -> str | None:
        return self.problem.get("type")


def plan_body(
    text: str | None = None,
    triples: Sequence[Triple] | None = None,
    steps: Sequence[JSON] | None = None,
    context: JSON | None = None,
    **extra: Any,
) -> JSON:
    """The request body of /v1/translate and /v1/execute: ``text`` (designators, triples or a
    ``(plan ...)``) or ``triples`` (with optional ``steps``), and ``context``; ``extra`` adds
    /v1/execute's ``options``, ``robot``, ``scene``. Unset members are left out."""
    if (text is None) == (triples is None):
        raise ValueError("give exactly one of text= and triples=")
    body: JSON = {"text": text} if text is not None else {"triples": [list(t) for t in triples]}
    for key, value in (("steps", steps), ("context", context), *extra.items()):
        if value is not None:
            body[key] = list(value) if key == "steps" else value
    return body


def _answer(response: httpx.Response) -> JSON:
    if response.is_success:
        return response.json()
    try:
        problem = response.json()
    except ValueError:
        problem = {"title": response.reason_phrase, "detail": response.text[:500]}
    raise ServiceError(response.status_code, problem if isinstance(problem, dict) else {})


class Client:
    """Blocking client; ``base_url`` like ``http://127.0.0.1:8000``; ``token`` is the bearer
    token of /v1/kb/reload. Use as a context manager, or call :meth:`close`."""

    def __init__(
        self, base_url: str, *, token: str | None = None, timeout: float = DEFAULT_TIMEOUT
    ) -> None:
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self._http = httpx.Client(base_url=base_url, timeout=timeout, headers=headers)

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._http.close()

    def translate(self, text: str | None = None, triples=None, steps=None, context=None) -> JSON:
        """``POST /v1/translate``: constraint sets per step and chain, and ``ignored``."""
        return _answer(
            self._http.post("/v1/translate", json=plan_body(text, triples, steps, context))
        )

    def execute(
        self, text: str | None = None, triples=None, steps=None, context=None, **extra: Any
    ) -> JSON:
        """``POST /v1/execute``: translate and run on the robot (``options=``, ``robot=``,
        ``scene=`` as in the API); the answer holds ``report`` and ``ignored``."""
        body = plan_body(text, triples, steps, context, **extra)
        return _answer(self._http.post("/v1/execute", json=body))

    def check(self, translation: JSON, **extra: Any) -> JSON:
        """``POST /v1/check`` of a /v1/translate answer (``rank_test=True``, ...)."""
        return _answer(self._http.post("/v1/check", json={**translation, **extra}))

    def kb(self, what: str = "") -> Any:
        """``GET /v1/kb`` (digest, source, counts) or ``/v1/kb/actions|objects|synonyms``."""
        return _answer(self._http.get("/v1/kb" + (f"/{what}" if what else "")))

    def reload(self) -> JSON:
        """``POST /v1/kb/reload`` (needs ``token``)."""
        return _answer(self._http.post("/v1/kb/reload"))

    def ready(self) -> bool:
        """``GET /readyz`` answers 200: the knowledge base serves."""
        return self._http.get("/readyz").status_code == 200


class AsyncClient:
    """The same as :class:`Client`, for asyncio: every method is a coroutine."""

    def __init__(
        self, base_url: str, *, token: str | None = None, timeout: float = DEFAULT_TIMEOUT
    ) -> None:
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self._http = httpx.AsyncClient(base_url=base_url, timeout=timeout, headers=headers)

    async def __aenter__(self) -> AsyncClient:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    async def close(self) -> None:
        await self._http.aclose()

    async def translate(self, text=None, triples=None, steps=None, context=None) -> JSON:
        body = plan_body(text, triples, steps, context)
        return _answer(await self._http.post("/v1/translate", json=body))

    async def execute(self, text=None, triples=None, steps=None, context=None, **extra) -> JSON:
        body = plan_body(text, triples, steps, context, **extra)
        return _answer(await self._http.post("/v1/execute", json=body))

    async def check(self, translation: JSON, **extra: Any) -> JSON:
        return _answer(await self._http.post("/v1/check", json={**translation, **extra}))

    async def kb(self, what: str = "") -> Any:
        return _answer(await self._http.get("/v1/kb" + (f"/{what}" if what else "")))

    async def reload(self) -> JSON:
        return _answer(await self._http.post("/v1/kb/reload"))

    async def ready(self) -> bool:
        return (await self._http.get("/readyz")).status_code == 200
