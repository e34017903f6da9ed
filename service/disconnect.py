"""Run an awaitable, cancelled as soon as the client hangs up."""

from __future__ import annotations

from collections.abc import Awaitable
from typing import TypeVar

import anyio
from fastapi import Request

from .errors import ServiceError

T = TypeVar("T")


class ClientGone(ServiceError):
    """The client closed the connection before the answer was ready (nobody reads the answer;
    status 499 is nginx's "client closed request", for the logs and metrics)."""

    title = "client closed request"
    status = 499
    slug = "client-closed-request"


async def _wait_for_disconnect(request: Request) -> None:
    # After the body has been read, receive() waits until the client disconnects (or the
    # answer has been sent, which cannot happen before the work ends).
    while True:
        message = await request.receive()
        if message["type"] == "http.disconnect":
            return
        await anyio.sleep(0.05)  # a late empty body message: do not spin


async def cancelled_on_disconnect(request: Request, work: Awaitable[T]) -> T:
    """``await work``; cancelled (and :class:`ClientGone` raised) when the client hangs up."""
    result: list[T] = []
    failure: Exception | None = None
    gone = False
    async with anyio.create_task_group() as tasks:

        async def watch() -> None:
            nonlocal gone
            await _wait_for_disconnect(request)
            gone = True
            tasks.cancel_scope.cancel()

        tasks.start_soon(watch)
        try:
            result.append(await work)
        except Exception as error:  # re-raised as it is, not in an exception group
            failure = error
        tasks.cancel_scope.cancel()
    if failure is not None:
        raise failure
    if gone or not result:
        raise ClientGone("the client closed the connection; the work was stopped")
    return result[0]
