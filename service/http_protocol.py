"""uvicorn's httptools protocol with TCP_NODELAY and the HTTP limits a hostile client needs.

* **TCP_NODELAY** on every connection, whatever the listening socket. With ``--workers N``
  uvicorn binds the listening socket itself as ``socket.socket(AF_INET)``, whose ``proto`` is 0,
  and asyncio only sets TCP_NODELAY on accepted sockets whose ``proto`` is IPPROTO_TCP. Without
  it a response written in two parts waits for the client's delayed ACK: about 40 ms per request
  on Linux (measured here with 2 workers: 727 req/s and 44 ms median under 32 connections,
  against 5843 req/s and 5.5 ms with this protocol).
* **Header size**: a request head (request line and header lines) longer than
  ``SYMBOLINK_MAX_HEADER_BYTES`` is answered 431 and the connection closed; at most that plus one
  read (64 KiB) is ever buffered. httptools has no limit of its own.
* **Header and body read timeouts**: a connection that has not sent a whole head
  ``SYMBOLINK_HEADER_TIMEOUT`` [s] after it opened (or after its previous request began), or a
  whole body ``SYMBOLINK_BODY_TIMEOUT`` [s] after its head, is answered 408 and closed
  (slowloris). Idle keep-alive connections are closed by uvicorn's keep-alive timeout.
* **Open connections**: a process keeps at most ``SYMBOLINK_MAX_CONNECTIONS``; one more is
  answered 503 and closed at once.

The limits are read from the service's settings (the ``SYMBOLINK_*`` environment) when a
connection is made; ``symbolink serve`` uses this protocol for 1 and N workers alike.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import socket
from typing import Any

from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

from .settings import get_settings

#: [s] a refused connection stays open to drop the rest of the client's data, at most.
LINGER = 1.0

_REASONS = {
    408: "Request Timeout",
    431: "Request Header Fields Too Large",
    503: "Service Unavailable",
}


def _no_delay(transport: asyncio.BaseTransport) -> None:
    sock = transport.get_extra_info("socket")
    if sock is not None and sock.family in (socket.AF_INET, socket.AF_INET6):
        with contextlib.suppress(OSError):
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)


def raw_problem(status: int, slug: str, detail: str, **extensions: Any) -> bytes:
    """A whole HTTP/1.1 answer with a problem document, for before any app sees the request."""
    body = json.dumps(
        {
            "type": f"/problems/{slug}",
            "title": _REASONS[status].lower(),
            "status": status,
            "detail": detail,
            **extensions,
        }
    ).encode()
    head = (
        f"HTTP/1.1 {status} {_REASONS[status]}\r\n"
        "content-type: application/problem+json\r\n"
        f"content-length: {len(body)}\r\n"
        "connection: close\r\n\r\n"
    )
    return head.encode() + body


class NoDelayHTTPProtocol(HttpToolsProtocol):  # type: ignore[misc, valid-type]
    """uvicorn's httptools protocol with TCP_NODELAY, a head size limit, read timeouts and a
    bound on open connections (see the module's docstring)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        limits = get_settings()
        self.max_header_bytes = limits.max_header_bytes
        self.header_timeout = limits.header_timeout
        self.body_timeout = limits.body_timeout
        self.max_connections = limits.max_connections
        self._in_head = True
        self._head_bytes = 0
        self._discarding = False
        self._timer: asyncio.TimerHandle | None = None

    # -- connection ---------------------------------------------------------------------------
    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        _no_delay(transport)
        super().connection_made(transport)
        if len(self.connections) > self.max_connections:
            self._refuse(
                503,
                "too-many-connections",
                f"this server process keeps at most {self.max_connections} open connections "
                "(SYMBOLINK_MAX_CONNECTIONS); retry later",
            )
            return
        self._arm(self.header_timeout, "head")

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm()
        super().connection_lost(exc)

    def data_received(self, data: bytes) -> None:
        if self._discarding:  # refused: read and drop what is still coming (see _refuse)
            return
        super().data_received(data)
        if self._in_head and not self.transport.is_closing():
            self._head_bytes += len(data)  # the head is still incomplete: all of it was head
            if self._head_bytes > self.max_header_bytes:
                self._refuse(
                    431,
                    "header-too-large",
                    f"the request head exceeds {self.max_header_bytes} bytes "
                    "(SYMBOLINK_MAX_HEADER_BYTES)",
                    limit=self.max_header_bytes,
                )

    # -- parser callbacks ---------------------------------------------------------------------
    def on_message_begin(self) -> None:
        super().on_message_begin()
        self._in_head, self._head_bytes = True, 0
        self._arm(self.header_timeout, "head")

    def on_headers_complete(self) -> None:
        self._in_head = False
        self._arm(self.body_timeout, "body")
        super().on_headers_complete()

    def on_message_complete(self) -> None:
        self._disarm()
        super().on_message_complete()

    # -- timers -------------------------------------------------------------------------------
    def _arm(self, delay: float, part: str) -> None:
        self._disarm()
        self._timer = self.loop.call_later(delay, self._timed_out, part, delay)

    def _disarm(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None

    def _timed_out(self, part: str, delay: float) -> None:
        self._timer = None
        if self.transport.is_closing():
            return
        cycle = self.cycle
        if part == "body" and cycle is not None and cycle.response_started:
            self.transport.close()  # the app answered already; only the rest of the body is late
            return
        setting = "SYMBOLINK_HEADER_TIMEOUT" if part == "head" else "SYMBOLINK_BODY_TIMEOUT"
        self._refuse(
            408,
            "request-timeout",
            f"the request {part} did not arrive within {delay} s ({setting})",
            limit=delay,
        )

    def _refuse(self, status: int, slug: str, detail: str, **extensions: Any) -> None:
        """Answer, end our side (FIN), drop what the client still sends for at most
        :data:`LINGER` s, then close: closing at once with unread data would reset the
        connection and the client might never read the answer."""
        self._disarm()
        self._discarding = True
        self.transport.write(raw_problem(status, slug, detail, **extensions))
        if self.transport.can_write_eof():
            with contextlib.suppress(OSError, RuntimeError):
                self.transport.write_eof()
        self.loop.call_later(LINGER, self.transport.close)
