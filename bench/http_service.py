"""HTTP throughput and latency of ``POST /v1/translate`` against a trivial endpoint.

Starts ``symbolink serve`` on a free loopback port (1 worker, then 2), loads it with ``wrk``
(32 connections, a few seconds per measurement) and measures:

* ``POST /v1/translate`` with the paper's pancake designator (identical bodies: answered from the
  (KB digest, body) cache after the first request — a planner repeating itself),
* ``GET /healthz``, a trivial ``async def`` endpoint, on the same server in the same run (the
  baseline: what the HTTP stack alone costs),
* with 1 worker also ``POST /v1/translate`` with the cache off (every request parsed and
  translated) and ``GET /healthz`` on that same server, alternated for ``ROUNDS`` rounds:
  ``uncached_ratio`` (their mean ratio) is the issue-11 target (≥ 0.5, p99 ≤ 10 ms at 32
  connections);
* for 1-worker servers the server process' CPU time per answered request [µs] (from
  ``/proc``): on a machine shared with other work, requests/s move with the neighbours' load,
  CPU per request much less;
* in this process, one uncached request's parts (median µs of ``BREAKDOWN_N`` calls,
  ``bench/_http_breakdown.py``): body validation, parsing (one lexing pass), translation, the
  answer model, JSON writing;
* added figures, not the issue's protocol: uncached translate and the trivial endpoint on a
  2-worker server (the service as deployed with ``--workers 2``), and uncached translate on a
  1-worker server at ``LIGHT_CONNECTIONS`` connections (latency without a 32-deep queue: by
  Little's law the mean latency at 32 closed-loop connections is 32 / throughput);
* with ``--against PYTHON`` (another checkout's interpreter, e.g. ``../main/.venv/bin/python``)
  also an A/B: an uncached 1-worker server of that checkout and one of this checkout, both up,
  measured in turns for ``ROUNDS`` rounds (JSON ``against``: each one's figures as above).

With ``--floor`` (and optionally ``--against PYTHON``) it measures only the floor instead: the
server CPU per request of the worker pool's hop and of no work (``bench/_http_floor.py``).

wrk is required (``make bench`` installs it with apt when it is missing): an asyncio + httpx
generator in Python measured itself (about 100 req/s for every endpoint), not the server. Pass
``--allow-httpx`` to use it anyway; its figures are then labelled as the generator's.

Prints a table, then as the last line one JSON object. Figures, not pass/fail. Loopback only;
every run is bounded in time.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from _load_generators import CONNECTIONS, measure
from symbolink.service.local_server import free_port, start_server, stop_server, wait_ready

ROOT = Path(__file__).resolve().parents[1]
ROUNDS = 2  # alternated measurements of the uncached server
BREAKDOWN_N = 2000
LIGHT_CONNECTIONS = 4  # the added light-load figure: latency without a 32-deep queue
DURATION = 8  # [s] per measurement (the brief allows at most 10)
DESIGNATOR = """(perform (an action
  (type push)
  (object (an object-part (part-of spatula) (type blade)))
  (destination ?loc = (a location (under pancake)))))"""
TRANSLATE_BODY = json.dumps({"text": DESIGNATOR})


# -- the run ------------------------------------------------------------------------------------
@contextlib.contextmanager
def serving(
    workers: int, cache_dir: str, cache: bool = True, python: str = sys.executable
) -> Iterator[tuple[str, int | None]]:
    """A ready server (its base URL, and its pid when it has 1 worker), stopped on exit."""
    port = free_port()
    env = {"SYMBOLINK_CACHE_DIR": cache_dir}
    if not cache:
        env["SYMBOLINK_TRANSLATE_CACHE_SIZE"] = "0"
    process = start_server(port, "--workers", str(workers), env=env, cwd=ROOT, python=python)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_ready(base, process, timeout=120.0)
        yield base, process.pid if workers == 1 else None  # 1 worker: served in this process
    finally:
        stop_server(process, timeout=20.0)


def measure_round(base: str, pid: int | None) -> dict[str, dict]:
    """Translate, then the trivial endpoint, on the server at ``base``."""
    translate = measure(f"{base}/v1/translate", "POST", TRANSLATE_BODY, DURATION, pid)
    trivial = measure(f"{base}/healthz", "GET", None, DURATION, pid)
    return {"translate": translate, "trivial": trivial}


def bench_server(
    workers: int, cache_dir: str, cache: bool = True, rounds: int = 1
) -> list[dict[str, dict]]:
    """``rounds`` alternated measurements of translate and the trivial endpoint."""
    with serving(workers, cache_dir, cache) as (base, pid):
        return [measure_round(base, pid) for _ in range(rounds)]


def bench_light(cache_dir: str) -> dict[str, float]:
    """Uncached translate on a 1-worker server at :data:`LIGHT_CONNECTIONS` connections."""
    with serving(1, cache_dir, cache=False) as (base, pid):
        url = f"{base}/v1/translate"
        return measure(url, "POST", TRANSLATE_BODY, DURATION, pid, LIGHT_CONNECTIONS)


def bench_against(baseline: str, cache_dir: str, rounds: int) -> dict[str, list[dict]]:
    """Uncached 1-worker servers of this checkout and of the interpreter ``baseline`` (another
    checkout's venv), both running, measured in turns for ``rounds`` rounds (on a shared
    machine the neighbours' load then weighs on both alike)."""
    results: dict[str, list[dict]] = {"baseline": [], "this": []}
    with (
        serving(1, cache_dir, cache=False, python=baseline) as theirs,
        serving(1, cache_dir, cache=False) as ours,
    ):
        for _ in range(rounds):
            results["baseline"].append(measure_round(*theirs))
            results["this"].append(measure_round(*ours))
    return results


def summary(results: dict[str, dict]) -> dict[str, float]:
    translate, trivial = results["translate"], results["trivial"]
    return {
        "translate_rps": round(translate["rps"], 1),
        "trivial_rps": round(trivial["rps"], 1),
        "ratio": round(translate["rps"] / trivial["rps"], 3),
        "translate_p50_ms": round(translate["p50_ms"], 3),
        "translate_p99_ms": round(translate["p99_ms"], 3),
        "trivial_p50_ms": round(trivial["p50_ms"], 3),
        "trivial_p99_ms": round(trivial["p99_ms"], 3),
        "errors": int(translate["errors"] + trivial["errors"]),
    }


def print_rows(rows: list[tuple[int, str, dict]]) -> None:
    """The table: one line per (workers, endpoint, figures)."""
    print(
        f"{'workers':>7}  {'endpoint':<36} {'req/s':>7} {'p50 ms':>7} {'p99 ms':>7} "
        f"{'errors':>6} {'CPU µs/req':>10}"
    )
    for workers, name, r in rows:
        cpu = f"{r['cpu_us']:>10.0f}" if "cpu_us" in r else f"{'-':>10}"
        print(
            f"{workers:>7}  {name:<36} {r['rps']:>7.0f} {r['p50_ms']:>7.2f} {r['p99_ms']:>7.2f} "
            f"{int(r['errors']):>6} {cpu}"
        )


def round_rows(rounds: list[dict[str, dict]], label: str) -> list[tuple[int, str, dict]]:
    """Table rows of alternated uncached rounds of one 1-worker server."""
    rows = []
    for i, run in enumerate(rounds, 1):
        rows += [
            (1, f"POST /v1/translate (no cache{label}) #{i}", run["translate"]),
            (1, f"GET /healthz (no-cache server{label}) #{i}", run["trivial"]),
        ]
    return rows


def uncached_figures(rounds: list[dict[str, dict]]) -> dict[str, Any]:
    """The JSON figures of alternated uncached rounds (req/s, p99, CPU per request, ratio)."""
    ratios = [r["translate"]["rps"] / r["trivial"]["rps"] for r in rounds]
    return {
        "translate_uncached_rps": [round(r["translate"]["rps"], 1) for r in rounds],
        "translate_uncached_p99_ms": [round(r["translate"]["p99_ms"], 3) for r in rounds],
        "trivial_uncached_server_rps": [round(r["trivial"]["rps"], 1) for r in rounds],
        "uncached_ratio": round(sum(ratios) / len(ratios), 3),
        "uncached_cpu_us": [round(r["translate"].get("cpu_us", 0.0), 1) for r in rounds],
        "trivial_cpu_us": [round(r["trivial"].get("cpu_us", 0.0), 1) for r in rounds],
    }


def print_ratios(s1: dict, s2: dict, uncached: dict, parts: dict[str, float]) -> None:
    ratios = [
        t / h
        for t, h in zip(
            uncached["translate_uncached_rps"], uncached["trivial_uncached_server_rps"], strict=True
        )
    ]
    print(f"ratio translate/trivial: {s1['ratio']:.2f} (1 worker), {s2['ratio']:.2f} (2 workers)")
    print(
        "ratio uncached translate/trivial (1 worker, same server): "
        + ", ".join(f"{r:.2f}" for r in ratios)
        + f" (mean {uncached['uncached_ratio']:.2f}; target >= 0.5)"
    )
    cpu = zip(uncached["trivial_cpu_us"], uncached["uncached_cpu_us"], strict=True)
    cpu_ratios = [trivial / translate for trivial, translate in cpu if trivial and translate]
    if cpu_ratios:
        print(
            "  the same by the server's CPU per request (trivial/translate): "
            + ", ".join(f"{r:.2f}" for r in cpu_ratios)
        )
    print(
        "one uncached request in-process, median µs: "
        + ", ".join(f"{name} {value:.1f}" for name, value in parts.items())
    )


def table_rows(
    one: dict, uncached_rounds: list[dict], two: dict, two_uncached: dict, light: dict, ab: Any
) -> list[tuple[int, str, dict]]:
    """The printed table's rows: (workers, what, figures) of every measurement of the run."""
    rows = [
        (1, "POST /v1/translate", one["translate"]),
        (1, "GET /healthz (trivial)", one["trivial"]),
    ]
    rows += round_rows(uncached_rounds, "")
    rows += [
        (2, "POST /v1/translate", two["translate"]),
        (2, "GET /healthz (trivial)", two["trivial"]),
        (2, "POST /v1/translate (no cache)", two_uncached["translate"]),
        (2, "GET /healthz (no-cache server)", two_uncached["trivial"]),
        (1, f"POST /v1/translate (no cache), {LIGHT_CONNECTIONS} conn.", light),
    ]
    if ab is not None:
        rows += round_rows(ab["baseline"], ", baseline") + round_rows(ab["this"], ", this")
    return rows


def main(argv: list[str]) -> int:
    from symbolink.kb import load_knowledge

    if not shutil.which("wrk") and "--allow-httpx" not in argv:
        print(
            "bench/http_service.py needs wrk (apt-get install wrk; `make bench` installs it); "
            "--allow-httpx measures with a Python generator instead, which measures itself",
            file=sys.stderr,
        )
        return 2
    against = argv[argv.index("--against") + 1] if "--against" in argv else None
    generator = "wrk" if shutil.which("wrk") else "httpx (asyncio, separate process)"
    if "--floor" in argv:
        from _http_floor import run_floor

        return run_floor(against, generator)
    with tempfile.TemporaryDirectory() as cache_dir:
        load_knowledge(cache_dir=cache_dir)  # reason once; the servers start warm
        (one,) = bench_server(1, cache_dir)
        uncached_rounds = bench_server(1, cache_dir, cache=False, rounds=ROUNDS)
        (two,) = bench_server(2, cache_dir)
        (two_uncached,) = bench_server(2, cache_dir, cache=False)
        light = bench_light(cache_dir)
        ab = bench_against(against, cache_dir, ROUNDS) if against else None
        from _http_breakdown import breakdown

        parts = breakdown(cache_dir)
    s1, s2 = summary(one), summary(two)

    print(f"HTTP on loopback, {CONNECTIONS} connections, {DURATION} s each, generator: {generator}")
    print_rows(table_rows(one, uncached_rounds, two, two_uncached, light, ab))
    uncached = uncached_figures(uncached_rounds)
    print_ratios(s1, s2, uncached, parts)
    figures: dict[str, Any] = {"name": "http", **s1, **uncached, "breakdown_us": parts}
    figures["workers2"] = s2
    figures["workers2_uncached"] = summary(two_uncached)
    figures["light_uncached"] = {
        "connections": LIGHT_CONNECTIONS,
        **{key: round(value, 3) for key, value in light.items()},
    }
    if ab is not None:
        figures["against"] = {
            "python": against,
            "baseline": uncached_figures(ab["baseline"]),
            "this": uncached_figures(ab["this"]),
        }
    figures.update(
        baseline="trivial async endpoint (GET /healthz, same server, same run)",
        generator="wrk" if shutil.which("wrk") else "httpx",
        connections=CONNECTIONS,
        duration_s=DURATION,
    )
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
