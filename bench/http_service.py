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
* in this process, one uncached request's parts (median µs of ``BREAKDOWN_N`` calls): body
  validation, parsing (one lexing pass), translation, the answer model, JSON writing.

wrk is required (``make bench`` installs it with apt when it is missing): an asyncio + httpx
generator in Python measured itself (about 100 req/s for every endpoint), not the server. Pass
``--allow-httpx`` to use it anyway; its figures are then labelled as the generator's.

Prints a table, then as the last line one JSON object. Figures, not pass/fail. Loopback only;
every run is bounded in time.
"""

from __future__ import annotations

import asyncio
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from symbolink.service.local_server import free_port, start_server, stop_server, wait_ready

ROOT = Path(__file__).resolve().parents[1]
ROUNDS = 2  # alternated measurements of the uncached server
BREAKDOWN_N = 2000
CONNECTIONS = 32
DURATION = 8  # [s] per measurement (the brief allows at most 10)
WARMUP = 1  # [s]
DESIGNATOR = """(perform (an action
  (type push)
  (object (an object-part (part-of spatula) (type blade)))
  (destination ?loc = (a location (under pancake)))))"""
TRANSLATE_BODY = json.dumps({"text": DESIGNATOR})

WRK_SCRIPT = """
wrk.method = "{method}"
{body}
wrk.headers["Content-Type"] = "application/json"
done = function(summary, latency, requests)
  local errors = summary.errors.connect + summary.errors.read + summary.errors.write
               + summary.errors.status + summary.errors.timeout
  io.write(string.format(
    'JSON {{"requests": %d, "duration_us": %d, "p50_us": %d, "p99_us": %d, "errors": %d}}\\n',
    summary.requests, summary.duration, latency:percentile(50), latency:percentile(99), errors))
end
"""


# -- load generators ----------------------------------------------------------------------------
def run_wrk(url: str, method: str, body: str | None, duration: int) -> dict[str, float]:
    with tempfile.NamedTemporaryFile("w", suffix=".lua", delete=False) as script:
        body_line = f"wrk.body = {json.dumps(body)}" if body is not None else ""
        script.write(WRK_SCRIPT.format(method=method, body=body_line))
    try:
        threads = min(2, os.cpu_count() or 1)
        out = subprocess.run(
            ["wrk", f"-t{threads}", f"-c{CONNECTIONS}", f"-d{duration}s", "-s", script.name, url],
            capture_output=True,
            text=True,
            timeout=duration + 30,
            check=True,
        ).stdout
    finally:
        os.unlink(script.name)
    line = next(line for line in out.splitlines() if line.startswith("JSON "))
    figures = json.loads(line[5:])
    return {
        "rps": figures["requests"] / (figures["duration_us"] / 1e6),
        "p50_ms": figures["p50_us"] / 1000.0,
        "p99_ms": figures["p99_us"] / 1000.0,
        "errors": figures["errors"],
    }


async def _httpx_load(url: str, method: str, body: str | None, duration: float) -> dict:
    import httpx

    latencies: list[float] = []
    errors = 0
    limits = httpx.Limits(max_connections=CONNECTIONS, max_keepalive_connections=CONNECTIONS)
    headers = {"content-type": "application/json"}
    content = body.encode() if body is not None else None
    async with httpx.AsyncClient(limits=limits, timeout=10.0) as client:
        end = time.perf_counter() + duration

        async def worker() -> None:
            nonlocal errors
            while time.perf_counter() < end:
                start = time.perf_counter()
                response = await client.request(method, url, content=content, headers=headers)
                latencies.append(time.perf_counter() - start)
                if response.status_code >= 400:
                    errors += 1

        started = time.perf_counter()
        await asyncio.gather(*(worker() for _ in range(CONNECTIONS)))
        elapsed = time.perf_counter() - started
    latencies.sort()

    def pct(p: float) -> float:
        return latencies[min(len(latencies) - 1, int(p / 100 * len(latencies)))] * 1000

    return {"rps": len(latencies) / elapsed, "p50_ms": pct(50), "p99_ms": pct(99), "errors": errors}


def run_httpx(url: str, method: str, body: str | None, duration: int) -> dict[str, float]:
    """The fallback generator, in its own process (so it does not share the server's CPU)."""
    out = subprocess.run(
        [sys.executable, __file__, "--generate", url, method, body or "", str(duration)],
        capture_output=True,
        text=True,
        timeout=duration + 60,
        check=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def process_cpu_s(pid: int) -> float | None:
    """User + system CPU time [s] of process ``pid`` (all its threads); None off Linux."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def measure(
    url: str, method: str, body: str | None, duration: int, pid: int | None = None
) -> dict[str, float]:
    """Load ``url`` for ``duration`` [s] after a warm-up; with ``pid`` (a 1-worker server) also
    the server's CPU time per answered request, ``cpu_us``."""
    generator = run_wrk if shutil.which("wrk") else run_httpx
    generator(url, method, body, WARMUP)
    before = process_cpu_s(pid) if pid is not None else None
    figures = generator(url, method, body, duration)
    after = process_cpu_s(pid) if pid is not None else None
    if before is not None and after is not None and figures["rps"] > 0:
        figures["cpu_us"] = (after - before) / (figures["rps"] * duration) * 1e6
    return figures


# -- the run ------------------------------------------------------------------------------------
def bench_server(
    workers: int, cache_dir: str, cache: bool = True, rounds: int = 1
) -> list[dict[str, dict]]:
    """``rounds`` alternated measurements of translate and the trivial endpoint."""
    port = free_port()
    env = {"SYMBOLINK_CACHE_DIR": cache_dir}
    if not cache:
        env["SYMBOLINK_TRANSLATE_CACHE_SIZE"] = "0"
    process = start_server(port, "--workers", str(workers), env=env, cwd=ROOT)
    base = f"http://127.0.0.1:{port}"
    pid = process.pid if workers == 1 else None  # uvicorn serves 1 worker in this process
    try:
        wait_ready(base, process, timeout=120.0)
        results = []
        for _ in range(rounds):
            translate = measure(f"{base}/v1/translate", "POST", TRANSLATE_BODY, DURATION, pid)
            trivial = measure(f"{base}/healthz", "GET", None, DURATION, pid)
            results.append({"translate": translate, "trivial": trivial})
        return results
    finally:
        stop_server(process, timeout=20.0)


def breakdown(cache_dir: str) -> dict[str, float]:
    """Median µs of each part of one uncached translate request, in this process."""
    import numpy as np
    from _timing import sample_us
    from symbolink.grammar import parse_text
    from symbolink.kb import load_knowledge, translate_plan
    from symbolink.service.answers import TranslationOut, write_json
    from symbolink.service.models import TranslateRequest
    from symbolink.service.pipeline import sized_answer, translate
    from symbolink.service.settings import Settings

    kb, settings = load_knowledge(cache_dir=cache_dir), Settings()
    raw = TRANSLATE_BODY.encode()
    request = TranslateRequest.model_validate_json(raw)
    plan = parse_text(DESIGNATOR)
    translation = translate_plan(plan, kb)
    model = TranslationOut.model_validate(translation)
    parts = {
        "validate": lambda: TranslateRequest.model_validate_json(raw),
        "parse": lambda: parse_text(DESIGNATOR),
        "translate": lambda: translate_plan(plan, kb),
        "answer_model": lambda: TranslationOut.model_validate(translation),
        "encode": lambda: write_json(model),
        "whole": lambda: sized_answer(
            TranslationOut.wire_bytes(translate(request, kb, settings)), settings
        ),
    }
    return {
        name: round(float(np.median(sample_us(part, BREAKDOWN_N))), 1)
        for name, part in parts.items()
    }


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


def main(argv: list[str]) -> int:
    from symbolink.kb import load_knowledge

    if not shutil.which("wrk") and "--allow-httpx" not in argv:
        print(
            "bench/http_service.py needs wrk (apt-get install wrk; `make bench` installs it); "
            "--allow-httpx measures with a Python generator instead, which measures itself",
            file=sys.stderr,
        )
        return 2
    generator = "wrk" if shutil.which("wrk") else "httpx (asyncio, separate process)"
    with tempfile.TemporaryDirectory() as cache_dir:
        load_knowledge(cache_dir=cache_dir)  # reason once; the servers start warm
        (one,) = bench_server(1, cache_dir)
        uncached_rounds = bench_server(1, cache_dir, cache=False, rounds=ROUNDS)
        (two,) = bench_server(2, cache_dir)
        parts = breakdown(cache_dir)
    s1, s2 = summary(one), summary(two)

    print(f"HTTP on loopback, {CONNECTIONS} connections, {DURATION} s each, generator: {generator}")
    print(
        f"{'workers':>7}  {'endpoint':<31} {'req/s':>7} {'p50 ms':>7} {'p99 ms':>7} "
        f"{'errors':>6} {'CPU µs/req':>10}"
    )
    rows = [
        (1, "POST /v1/translate", one["translate"]),
        (1, "GET /healthz (trivial)", one["trivial"]),
    ]
    for i, run in enumerate(uncached_rounds, 1):
        rows += [
            (1, f"POST /v1/translate (no cache) #{i}", run["translate"]),
            (1, f"GET /healthz (no-cache server) #{i}", run["trivial"]),
        ]
    rows += [
        (2, "POST /v1/translate", two["translate"]),
        (2, "GET /healthz (trivial)", two["trivial"]),
    ]
    for workers, name, r in rows:
        cpu = f"{r['cpu_us']:>10.0f}" if "cpu_us" in r else f"{'-':>10}"
        print(
            f"{workers:>7}  {name:<31} {r['rps']:>7.0f} {r['p50_ms']:>7.2f} {r['p99_ms']:>7.2f} "
            f"{int(r['errors']):>6} {cpu}"
        )
    ratios = [r["translate"]["rps"] / r["trivial"]["rps"] for r in uncached_rounds]
    uncached_ratio = sum(ratios) / len(ratios)
    cpu_ratios = [
        r["trivial"]["cpu_us"] / r["translate"]["cpu_us"]
        for r in uncached_rounds
        if "cpu_us" in r["trivial"] and "cpu_us" in r["translate"]
    ]
    print(f"ratio translate/trivial: {s1['ratio']:.2f} (1 worker), {s2['ratio']:.2f} (2 workers)")
    print(
        "ratio uncached translate/trivial (1 worker, same server): "
        + ", ".join(f"{r:.2f}" for r in ratios)
        + f" (mean {uncached_ratio:.2f}; target >= 0.5)"
    )
    if cpu_ratios:
        print(
            "  the same by the server's CPU per request (trivial/translate): "
            + ", ".join(f"{r:.2f}" for r in cpu_ratios)
        )
    print(
        "one uncached request in-process, median µs: "
        + ", ".join(f"{name} {value:.1f}" for name, value in parts.items())
    )
    figures = {
        "name": "http",
        **s1,
        "translate_uncached_rps": [round(r["translate"]["rps"], 1) for r in uncached_rounds],
        "translate_uncached_p99_ms": [round(r["translate"]["p99_ms"], 3) for r in uncached_rounds],
        "trivial_uncached_server_rps": [round(r["trivial"]["rps"], 1) for r in uncached_rounds],
        "uncached_ratio": round(uncached_ratio, 3),
        "uncached_cpu_us": [round(r["translate"].get("cpu_us", 0.0), 1) for r in uncached_rounds],
        "trivial_cpu_us": [round(r["trivial"].get("cpu_us", 0.0), 1) for r in uncached_rounds],
        "breakdown_us": parts,
        "workers2": s2,
        "baseline": "trivial async endpoint (GET /healthz, same server, same run)",
        "generator": "wrk" if shutil.which("wrk") else "httpx",
        "connections": CONNECTIONS,
        "duration_s": DURATION,
    }
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--generate":
        _, _, target, verb, payload, seconds = sys.argv
        print(json.dumps(asyncio.run(_httpx_load(target, verb, payload or None, float(seconds)))))
        sys.exit(0)
    sys.exit(main(sys.argv[1:]))
