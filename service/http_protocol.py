"""uvicorn's HTTP protocol with TCP_NODELAY on every connection, whatever the listening socket.

With ``--workers N`` uvicorn binds the listening socket itself as ``socket.socket(AF_INET)``,
whose ``proto`` is 0, and asyncio's event loop only sets TCP_NODELAY on accepted sockets whose
``proto`` is IPPROTO_TCP (uvloop sets it on every TCP socket). Without it, a response written in
two parts (h11 writes the head, then the body) waits for the client's delayed ACK: about 40 ms
per request on Linux — measured here with 2 workers, h11 and asyncio: 727 req/s and 44 ms median
under 32 connections, against 5843 req/s and 5.5 ms with this protocol. Setting the option when
the connection is made removes the stall whatever the loop; ``symbolink serve`` uses this
protocol for 1 and N workers alike.
"""

from __future__ import annotations

import asyncio
import contextlib
import socket

from uvicorn.protocols.http.auto import AutoHTTPProtocol


class NoDelayHTTPProtocol(AutoHTTPProtocol):  # type: ignore[misc, valid-type]
    """uvicorn's automatic HTTP protocol (httptools or h11), with TCP_NODELAY set."""

    def connection_made(self, transport: asyncio.BaseTransport) -> None:  # type: ignore[override]
        sock = transport.get_extra_info("socket")
        if sock is not None and sock.family in (socket.AF_INET, socket.AF_INET6):
            with contextlib.suppress(OSError):
                sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        super().connection_made(transport)
