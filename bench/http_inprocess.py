"""CPU per request of the whole service app driven in process through ASGI (no sockets, no load
generator): what the app itself costs, apart from uvicorn's I/O and the generator sharing the
cores (``bench/http_service.py`` measures the running server with wrk).

Each measurement runs in a fresh child process (uvloop, the app with its answer cache off and
its worker pool as configured, a loaded KB snapshot): ``REQUESTS`` requests from
``CONCURRENCY`` concurrent callers after a warm-up, for ``GET /healthz`` and for the uncached
``POST /v1/translate`` of the paper's pancake designator, and reports the process' CPU time
(all threads) per request [µs]. ``ROUNDS`` rounds; with ``--against PYTHON`` (another
checkout's interpreter, e.g. ``../main/.venv/bin/python``) each round also runs the child
under that interpreter, in turns with this checkout's, so both see the same neighbours' load.

Prints a table, then as the last line one JSON object. Figures, not pass/fail.
"""

from __future__ import annotations

import asyncio
import json
import subprocess
import sys
import tempfile
import time

from http_service import TRANSLATE_BODY

CONCURRENCY = 32
REQUESTS = 3000
WARMUP = 300
ROUNDS = 3
BODY = TRANSLATE_BODY.encode()  # the paper's pancake designator, as in bench/http_service.py


def _scope(method: str, path: str, body: bytes) -> dict:
    headers = [(b"host", b"127.0.0.1"), (b"content-type", b"application/json")]
    if body:
        headers.append((b"content-length", str(len(body)).encode()))
    return {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": method,
        "scheme": "http",
        "path": path,
        "raw_path": path.encode(),
        "query_string": b"",
        "root_path": "",
        "headers": headers,
        "client": ("127.0.0.1", 50000),
        "server": ("127.0.0.1", 8000),
    }


async def _request(app, method: str, path: str, body: bytes) -> None:
    """One request through the app; raises unless it is answered 200."""
    sent, status = False, None

    async def receive() -> dict:
        nonlocal sent
        if not sent:
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}
        await asyncio.Event().wait()  # the client never hangs up
        return {"type": "http.disconnect"}

    async def send(message: dict) -> None:
        nonlocal status
        if message["type"] == "http.response.start":
            status = message["status"]

    await app(_scope(method, path, body), receive, send)
    if status != 200:
        raise RuntimeError(f"{method} {path} answered {status}")


async def _load(app, method: str, path: str, body: bytes, n: int) -> float:
    """CPU µs per request of ``n`` requests from :data:`CONCURRENCY` callers."""

    async def caller() -> None:
        for _ in range(n // CONCURRENCY):
            await _request(app, method, path, body)

    start = time.process_time()
    await asyncio.gather(*(caller() for _ in range(CONCURRENCY)))
    return (time.process_time() - start) / (n // CONCURRENCY * CONCURRENCY) * 1e6


async def _child(cache_dir: str) -> dict[str, float]:
    from symbolink.kb import load_knowledge
    from symbolink.service.app import create_app
    from symbolink.service.settings import Settings

    kb = load_knowledge(cache_dir=cache_dir)
    app = create_app(Settings(translate_cache_size=0), knowledge=kb)
    figures = {}
    async with app.router.lifespan_context(app):
        for name, method, path, body in [
            ("healthz", "GET", "/healthz", b""),
            ("translate", "POST", "/v1/translate", BODY),
        ]:
            await _load(app, method, path, body, WARMUP)
            figures[f"{name}_cpu_us"] = round(await _load(app, method, path, body, REQUESTS), 1)
    return figures


def _run_child(python: str, cache_dir: str) -> dict[str, float]:
    out = subprocess.run(
        [python, __file__, "--child", cache_dir],
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv: list[str]) -> int:
    from symbolink.kb import load_knowledge

    against = argv[argv.index("--against") + 1] if "--against" in argv else None
    sides = {"this": sys.executable, **({"baseline": against} if against else {})}
    runs: dict[str, list[dict[str, float]]] = {side: [] for side in sides}
    with tempfile.TemporaryDirectory() as cache_dir:
        load_knowledge(cache_dir=cache_dir)  # reason once; the children load the snapshot
        for _ in range(ROUNDS):
            for side, python in sorted(sides.items()):  # baseline first, then this
                runs[side].append(_run_child(python, cache_dir))
    print(f"the app in process (ASGI, uvloop), {CONCURRENCY} callers, {REQUESTS} requests each")
    print(f"{'checkout':<9} {'round':>5} {'healthz CPU µs':>15} {'translate CPU µs':>17}")
    for side, rounds in runs.items():
        for i, r in enumerate(rounds, 1):
            print(f"{side:<9} {i:>5} {r['healthz_cpu_us']:>15.0f} {r['translate_cpu_us']:>17.0f}")
    figures: dict = {"name": "http_inprocess", "concurrency": CONCURRENCY, "requests": REQUESTS}
    for side, rounds in runs.items():
        figures[side] = {
            key: [r[key] for r in rounds] for key in ("healthz_cpu_us", "translate_cpu_us")
        }
    if against:
        figures["baseline"]["python"] = against
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--child":
        import uvloop

        print(json.dumps(uvloop.run(_child(sys.argv[2]))))
        sys.exit(0)
    sys.exit(main(sys.argv[1:]))
