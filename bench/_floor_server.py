"""The service with two diagnostic routes, for ``bench/http_service.py --floor`` only.

``python bench/_floor_server.py PORT`` serves ``create_app_from_env()`` as ``symbolink serve``
does with 1 worker (uvicorn, the same HTTP protocol class), with two routes added in front:

* ``POST /floor/inline``: the JSON body the body guard decoded, answered with the bytes of the
  benchmark designator's translation (computed once at start-up), on the event loop: what a
  translate request costs without any of its work (no validation, parse, translation or
  encoding) and without the hop to the worker pool;
* ``POST /floor/hop``: the same, but the answer is returned by a job in the worker pool (the
  pool of ``/v1/translate``, with its bound): the hop alone.

Not part of the service: the routes exist only in this process. The leading underscore keeps
``bench/collect.py`` from running it as a benchmark.
"""

from __future__ import annotations

import sys

from starlette.requests import Request
from starlette.responses import Response
from starlette.routing import Route


def _answer() -> bytes:
    """The bytes ``/v1/translate`` answers to the benchmark's body."""
    from http_service import DESIGNATOR
    from symbolink.grammar import parse_text
    from symbolink.kb import load_knowledge, translate_plan
    from symbolink.service.answers import TranslationOut

    return TranslationOut.wire_bytes(translate_plan(parse_text(DESIGNATOR), load_knowledge()))


def app():
    """The service app with ``/floor/inline`` and ``/floor/hop`` in front of its routes."""
    from symbolink.service.app import create_app_from_env
    from symbolink.service.lean_route import vetted_body

    service = create_app_from_env()
    answer = _answer()

    async def inline(request: Request) -> Response:
        await vetted_body(request)
        return Response(answer, media_type="application/json")

    async def hop(request: Request) -> Response:
        await vetted_body(request)
        body = await request.app.state.services.work.run(lambda: answer)
        return Response(body, media_type="application/json")

    service.router.routes[:0] = [
        Route("/floor/inline", inline, methods=["POST"]),
        Route("/floor/hop", hop, methods=["POST"]),
    ]
    return service


def main(port: int) -> None:
    import uvicorn
    from symbolink.cli.serve import PROTOCOL

    uvicorn.run(app(), host="127.0.0.1", port=port, log_level="warning", http=PROTOCOL)


if __name__ == "__main__":
    main(int(sys.argv[1]))
