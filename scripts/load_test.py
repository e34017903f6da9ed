#!/usr/bin/env python
"""Load test of a real ``symbolink serve`` on 127.0.0.1: mixed translate/check/execute traffic.

Starts the server in a subprocess on a free loopback port (one worker), builds a pool of request
bodies from the server's own knowledge base (``/v1/kb/synonyms``, ``/v1/kb/objects``), warms the
server up with every body of the pool, measures its resident memory (RSS), then sends
``--requests`` requests over ``--connections`` concurrent keep-alive connections (a small
asyncio HTTP/1.1 client), drawn with the weights ``--mix`` (translate/check/execute), and
measures RSS again.
Executions use tiny limits (``step_timeout`` 0.05 s at ``dt`` 0.01 s: 5 control cycles, no rank
test) so they stay cheap.

The answer cache is on by default with a pool of ``--pool`` distinct translate bodies, all sent
during the warm-up: the cache is as full before the measured run as after it, so RSS growth is not
the cache's (``--no-cache`` sets ``SYMBOLINK_TRANSLATE_CACHE_SIZE=0`` instead).

Pass: no error (every answer 2xx, no connection error) and RSS after ≤ 1.10 × RSS before.
Prints a human summary, then one line of JSON (the last line). Exit code 0 on pass, 1 on fail.
Everything is bounded: ``--max-seconds`` for the whole run.

    python scripts/load_test.py                      # 20,000 requests, 64 connections, 70/20/10
    python scripts/load_test.py --requests 40000 --no-cache
"""

from __future__ import annotations

import argparse
import asyncio
import json
import random
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx
import psutil
from _load_client import ENDPOINTS, Recorder, run_load
from symbolink.service.local_server import free_port, start_server, stop_server, wait_ready

ROOT = Path(__file__).resolve().parents[1]
TINY = {"step_timeout": 0.05, "dt": 0.01, "rank_samples": 0}
TOOLS = ("spatula", "spatula.blade", None)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--requests", type=int, default=20_000, help="measured requests")
    parser.add_argument("--connections", type=int, default=64, help="concurrent connections")
    parser.add_argument(
        "--mix", default="70/20/10", help="translate/check/execute weights (default 70/20/10)"
    )
    parser.add_argument("--warmup", type=int, default=3000, help="warm-up requests (plus pool)")
    parser.add_argument("--pool", type=int, default=256, help="distinct translate bodies")
    parser.add_argument("--no-cache", action="store_true", help="answer cache off")
    parser.add_argument("--seed", type=int, default=7, help="seed of the body pool and the mix")
    parser.add_argument("--max-seconds", type=float, default=180.0, help="bound of the whole run")
    parser.add_argument("--rss-tolerance", type=float, default=0.10, help="allowed RSS growth")
    parser.add_argument("--port", type=int, default=0, help="port (default: a free one)")
    args = parser.parse_args(argv)
    weights = [float(w) for w in args.mix.split("/")]
    if len(weights) != 3 or min(weights) < 0 or sum(weights) <= 0:
        parser.error(f"--mix needs three non-negative weights a/b/c, got {args.mix!r}")
    args.weights = weights
    return args


def build_pool(base: str, size: int, rng: random.Random) -> dict[str, list[bytes]]:
    """Request bodies from the server's own KB: translate triples, their answers as check
    bodies, and small executions."""
    with httpx.Client(base_url=base, timeout=30) as http:
        phrases = sorted({s["phrase"] for s in http.get("/v1/kb/synonyms").json()})
        objects = sorted(o["name"] for o in http.get("/v1/kb/objects").json())
        translate: list[bytes] = []
        seen: set[bytes] = set()
        while len(translate) < size:
            triples = []
            for _ in range(rng.randint(1, 3)):
                triple = [rng.choice(phrases), rng.choice(TOOLS), rng.choice([*objects, None])]
                triples.append(triple[: rng.randint(1, 3)])
            body = json.dumps({"triples": triples, "context": {"tool_in_hand": "spatula"}})
            if body.encode() not in seen:
                seen.add(body.encode())
                translate.append(body.encode())
        check: list[bytes] = []
        for body in translate:
            answer = http.post(
                "/v1/translate", content=body, headers={"content-type": "application/json"}
            ).json()
            steps = [step for step in answer["steps"] if step["chains"]]
            if steps:
                check.append(json.dumps({"steps": steps, "samples": 4}).encode())
        execute = [
            json.dumps({"triples": plan, "options": TINY}).encode()
            for plan in (
                [["lift", "spatula"]],
                [["keep horizontal", "spatula"], ["lift", "spatula"]],
                [["move under", "spatula", "pancake"]],
                [["move over", "spatula", "pancake"]],
                [["point towards", "spatula", "oven"], ["keep horizontal", "spatula"]],
            )
        ]
    return {"translate": translate, "check": check, "execute": execute}


def warm_up(
    base: str,
    pool: dict[str, list[bytes]],
    args: argparse.Namespace,
    rng: random.Random,
    deadline: float,
) -> None:
    """Every body of the pool once per endpoint (fills the answer cache), then the mix."""
    for endpoint in ENDPOINTS:
        asyncio.run(
            run_load(
                base,
                {endpoint: pool[endpoint]},
                len(pool[endpoint]),
                min(args.connections, 16),
                [1.0 if e == endpoint else 0.0 for e in ENDPOINTS],
                rng,
                deadline,
                None,
            )
        )
    asyncio.run(
        run_load(base, pool, args.warmup, args.connections, args.weights, rng, deadline, None)
    )


def figures(
    args: argparse.Namespace,
    pool: dict[str, list[bytes]],
    recorder: Recorder,
    wall: float,
    rss: tuple[int, int],
    metrics: str,
) -> dict[str, Any]:
    """The measured run's figures: requests, errors, latencies, RSS [MiB] before and after."""
    rss_before, rss_after = rss
    sent = sum(len(v) for v in recorder.latency.values())
    non_2xx = sum(
        count
        for counter in recorder.status.values()
        for status, count in counter.items()
        if not (isinstance(status, int) and 200 <= status < 300)
    )
    return dict(
        requests=sent,
        requested=args.requests,
        connections=args.connections,
        mix=args.mix,
        cache="off" if args.no_cache else "on (pool sent during warm-up)",
        pool={k: len(v) for k, v in pool.items()},
        wall_s=round(wall, 2),
        throughput_rps=round(sent / wall, 1) if wall else None,
        errors=non_2xx + sum(recorder.errors.values()),
        connection_errors=dict(recorder.errors),
        endpoints=recorder.summary(),
        rss_before_mib=round(rss_before / 2**20, 1),
        rss_after_mib=round(rss_after / 2**20, 1),
        rss_growth=round(rss_after / rss_before - 1.0, 4),
        server_5xx=sum(
            float(line.rsplit(" ", 1)[1])
            for line in metrics.splitlines()
            if line.startswith("symbolink_http_requests_total{") and 'status="5' in line
        ),
    )


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    deadline = time.monotonic() + args.max_seconds
    rng = random.Random(args.seed)
    port = args.port or free_port()
    base = f"http://127.0.0.1:{port}"
    log = Path(tempfile.mkdtemp(prefix="symbolink-load-")) / "server.log"
    env = {
        "SYMBOLINK_TRANSLATE_CACHE_SIZE": "0" if args.no_cache else "1024",
        "SYMBOLINK_MAX_RANK_SAMPLES": "8",
        # every connection may wait for an execution worker: queue them all (no 429 by design)
        "SYMBOLINK_MAX_QUEUED_EXECUTIONS": str(args.connections),
        "SYMBOLINK_MAX_QUEUED": str(args.connections),
    }
    with log.open("wb") as output:
        process = start_server(port, env=env, output=output, cwd=ROOT)
    result: dict[str, Any] = {"script": "load_test", "base": base, "server_log": str(log)}
    try:
        wait_ready(base, process, timeout=max(1.0, deadline - time.monotonic()))
        server = psutil.Process(process.pid)
        pool = build_pool(base, args.pool, rng)
        warm_up(base, pool, args, rng, deadline)
        rss_before = server.memory_info().rss
        recorder = Recorder()
        wall = asyncio.run(
            run_load(
                base,
                pool,
                args.requests,
                args.connections,
                args.weights,
                rng,
                deadline,
                recorder,
            )
        )
        rss_after = server.memory_info().rss
        with httpx.Client(base_url=base, timeout=10) as http:
            metrics = http.get("/metrics").text
        result.update(figures(args, pool, recorder, wall, (rss_before, rss_after), metrics))
        growth = rss_after / rss_before - 1.0
        sent = result["requests"]
        result["ok"] = bool(
            sent == args.requests and result["errors"] == 0 and growth <= args.rss_tolerance
        )
    finally:
        result["server_exit"] = stop_server(process)
    _print_summary(result)
    print(json.dumps(result, separators=(",", ":")))
    return 0 if result.get("ok") else 1


def _print_summary(result: dict[str, Any]) -> None:
    if "requests" not in result:
        return
    print(
        f"{result['requests']} requests ({result['mix']}) over {result['connections']} "
        f"connections in {result['wall_s']} s = {result['throughput_rps']} req/s; "
        f"errors {result['errors']}; cache {result['cache']}"
    )
    for endpoint, figures in result["endpoints"].items():
        print(
            f"  {endpoint:9} n={figures['requests']:6} p50 {figures['p50_ms']:7.2f} ms  "
            f"p90 {figures['p90_ms']:7.2f} ms  p99 {figures['p99_ms']:7.2f} ms  "
            f"max {figures['max_ms']:7.2f} ms  status {figures['status']}"
        )
    print(
        f"  server RSS {result['rss_before_mib']} MiB before, {result['rss_after_mib']} MiB after "
        f"({100 * result['rss_growth']:+.2f} %)"
    )


if __name__ == "__main__":
    sys.exit(main())
