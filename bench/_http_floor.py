"""``bench/http_service.py --floor``: the server CPU per request of the hop and of no work.

Serves ``bench/_floor_server.py`` (the service, cache off, 1 worker, with two diagnostic routes)
and measures, in turns for ``ROUNDS`` rounds, ``/healthz``, ``POST /floor/inline`` (no work, no
hop), ``POST /floor/hop`` (no work, the worker pool's hop) and uncached ``POST /v1/translate``;
with ``--against PYTHON`` also the same server run by that interpreter, both up, in turns. The
leading underscore keeps ``bench/collect.py`` from running it as a benchmark of its own.
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from typing import Any

from _load_generators import CONNECTIONS, measure
from http_service import DURATION, ROOT, ROUNDS, TRANSLATE_BODY
from symbolink.service.local_server import free_port, stop_server, wait_ready

#: The floor's endpoints, measured in turns on one server (bench/_floor_server.py).
FLOOR_ROUTES = {
    "trivial": ("GET", "/healthz", None),
    "inline": ("POST", "/floor/inline", TRANSLATE_BODY),
    "hop": ("POST", "/floor/hop", TRANSLATE_BODY),
    "translate": ("POST", "/v1/translate", TRANSLATE_BODY),
}


@contextlib.contextmanager
def floor_serving(cache_dir: str, python: str = sys.executable) -> Iterator[tuple[str, int]]:
    """bench/_floor_server.py (the service, cache off, 1 worker, and its two diagnostic
    routes) run by ``python``, ready; its base URL and pid."""
    port = free_port()
    env = {**os.environ, "SYMBOLINK_CACHE_DIR": cache_dir, "SYMBOLINK_TRANSLATE_CACHE_SIZE": "0"}
    script = ROOT / "bench" / "_floor_server.py"
    process = subprocess.Popen(
        [python, str(script), str(port)],
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.STDOUT,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        wait_ready(base, process, timeout=120.0)
        yield base, process.pid
    finally:
        stop_server(process, timeout=20.0)


def bench_floor(cache_dir: str, rounds: int, baseline: str | None) -> dict[str, Any]:
    """Server CPU per request [µs], req/s and p99 of each of :data:`FLOOR_ROUTES`, in turns,
    for ``rounds`` rounds; with ``baseline`` also the same diagnostic server run by that
    interpreter (its checkout's service), both up, in turns."""
    pythons = {"this": sys.executable, **({"baseline": baseline} if baseline else {})}
    results: dict[str, list[dict]] = {name: [] for name in pythons}
    with contextlib.ExitStack() as stack:
        servers = {
            name: stack.enter_context(floor_serving(cache_dir, python))
            for name, python in pythons.items()
        }
        for _ in range(rounds):
            for name, (base, pid) in servers.items():
                results[name].append(
                    {
                        key: measure(base + path, method, body, DURATION, pid)
                        for key, (method, path, body) in FLOOR_ROUTES.items()
                    }
                )
    return {name: floor_figures(runs) for name, runs in results.items()}


def floor_figures(runs: list[dict[str, dict]]) -> dict[str, dict[str, list[float]]]:
    """Per endpoint: CPU µs per request, req/s and p99 [ms], one value per round."""
    return {
        key: {
            "cpu_us": [round(run[key].get("cpu_us", 0.0), 1) for run in runs],
            "rps": [round(run[key]["rps"], 1) for run in runs],
            "p99_ms": [round(run[key]["p99_ms"], 3) for run in runs],
        }
        for key in FLOOR_ROUTES
    }


def print_floor(floor: dict[str, Any]) -> None:
    """The floor table: server CPU per request of each endpoint, per run."""
    print(f"{'server':<9} {'endpoint':<28} {'CPU µs/req':>16} {'req/s':>16} {'p99 ms':>14}")
    for name, figures in floor.items():
        for key, (method, path, _) in FLOOR_ROUTES.items():
            f = figures[key]
            print(
                f"{name:<9} {method + ' ' + path:<28} "
                f"{', '.join(f'{v:.0f}' for v in f['cpu_us']):>16} "
                f"{', '.join(f'{v:.0f}' for v in f['rps']):>16} "
                f"{', '.join(f'{v:.1f}' for v in f['p99_ms']):>14}"
            )


def run_floor(against: str | None, generator: str) -> int:
    """The ``--floor`` run: measure, print the table and, last, the JSON line."""
    from symbolink.kb import load_knowledge

    with tempfile.TemporaryDirectory() as cache_dir:
        load_knowledge(cache_dir=cache_dir)  # reason once; the servers start warm
        floor = bench_floor(cache_dir, ROUNDS, against)
    print(f"The floor: 1 worker, {CONNECTIONS} connections, {DURATION} s each, {generator}")
    print_floor(floor)
    print(json.dumps({"name": "http_floor", "generator": generator, "floor": floor}))
    return 0
