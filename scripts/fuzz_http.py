#!/usr/bin/env python
"""End-to-end fuzzing of the HTTP service: hypothesis-generated requests through the whole ASGI
stack (body guard, validation, routes, worker pools, execution workers, problem documents).

Each case is one request to /v1/translate, /v1/check, /v1/execute or a KB listing. Bodies are
drawn from: arbitrary JSON (strings with lone surrogates and control characters, huge and tiny
floats, long integers, deep nesting); request-shaped JSON with those values in every field (plan
text from grammar fragments mixed with random characters, triples, steps, check chains, inline
scenes with extreme numbers); and raw bytes (NaN/Infinity, ``1e999``, 5,000-digit integers,
10,000-deep arrays, invalid UTF-8, truncated JSON). Headers vary too (content type,
``If-None-Match``).

Pass: no answer with a 5xx status, and every error answer is a JSON problem document. Limits
keep executions tiny (≤ 0.5 s simulated at dt ≥ 0.01 s, ≤ 8 rank samples), so cases are cheap.
Prints a summary and one line of JSON (the last line); exit 0 on pass, 1 on fail.

    python scripts/fuzz_http.py                  # 20,000 cases
    python scripts/fuzz_http.py --cases 500 --seed 3
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from collections import Counter
from typing import Any

import hypothesis
from _http_requests import requests
from hypothesis import HealthCheck, given, settings

LIMITS: dict[str, Any] = {
    "max_step_timeout": 0.5,
    "max_sim_time": 2.0,
    "min_dt": 0.01,
    "max_rank_samples": 8,
    "max_steps": 4,
    "execution_wall_timeout": 20.0,
}


# -- running --------------------------------------------------------------------------------------
def make_client():
    """A test client of an app with :data:`LIMITS` serving the bundled ontology."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from fastapi.testclient import TestClient
    from symbolink.kb import load_knowledge
    from symbolink.service.app import create_app
    from symbolink.service.settings import Settings

    app = create_app(Settings(**LIMITS), knowledge=load_knowledge())
    return TestClient(app, raise_server_exceptions=False)


def check_answer(response: Any) -> str | None:
    """Why ``response`` fails the contract, or None."""
    if response.status_code >= 500:
        return f"{response.status_code}: {response.text[:300]}"
    if response.status_code >= 400:
        try:
            problem = json.loads(response.content.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as error:
            return f"{response.status_code} answer is not JSON: {error}"
        if not isinstance(problem, dict) or "type" not in problem or "detail" not in problem:
            return f"{response.status_code} answer is not a problem document"
    return None


def run(client: Any, cases: int, seed: int) -> dict[str, Any]:
    """Send ``cases`` generated requests; the figures."""
    statuses: Counter[str] = Counter()
    paths: Counter[str] = Counter()
    failures: list[str] = []

    @settings(
        max_examples=cases,
        deadline=None,
        database=None,
        derandomize=False,
        suppress_health_check=list(HealthCheck),
    )
    @given(request=requests())
    def case(request: tuple[str, str, bytes | None, dict[str, str]]) -> None:
        method, path, body, headers = request
        response = client.request(method, path, content=body, headers=headers)
        statuses[str(response.status_code)] += 1
        paths[path] += 1
        failure = check_answer(response)
        if failure is not None:
            failures.append(f"{method} {path} {body[:200] if body else b''!r}: {failure}")

    try:
        hypothesis.seed(seed)(case)()
    except Exception as error:  # a failing case makes hypothesis shrink, then raise
        failures.append(f"hypothesis: {type(error).__name__}: {str(error)[:300]}")
    return {
        "cases": sum(statuses.values()),
        "server_errors": sum(n for s, n in statuses.items() if s.startswith("5")),
        "statuses": dict(sorted(statuses.items())),
        "paths": dict(sorted(paths.items())),
        "failures": failures[:10],
        "failed": len(failures),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, default=20_000, help="generated requests")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    started = time.monotonic()
    with make_client() as client:
        result = run(client, args.cases, args.seed)
    result["seconds"] = round(time.monotonic() - started, 1)
    result["seed"] = args.seed
    print(f"{result['cases']} cases in {result['seconds']} s, seed {args.seed}")
    print(f"statuses: {result['statuses']}")
    print(f"per path: {result['paths']}")
    print(f"5xx answers: {result['server_errors']}; contract failures: {result['failed']}")
    for failure in result["failures"]:
        print("  " + failure)
    print(json.dumps(result))
    return 0 if result["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
