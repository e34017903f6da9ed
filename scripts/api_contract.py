#!/usr/bin/env python
"""The API contract run of ``tests/robustness/test_service_contract.py`` with more examples.

Runs that test file (schemathesis against the service's own OpenAPI document, in-process over
ASGI, plus the valid-body and document checks) with ``--examples`` generated requests per
operation instead of CI's 50, and reports each test's outcome. Prints one line per test, the
failures' first lines, then one line of JSON (the last line). Exit code: pytest's.

    python scripts/api_contract.py                 # 500 examples per operation
    python scripts/api_contract.py --examples 2000
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TEST_FILE = ROOT / "tests" / "robustness" / "test_service_contract.py"


class Collector:
    """A pytest plugin keeping each test's outcome, duration [s] and first failure line."""

    def __init__(self) -> None:
        self.results: list[dict[str, Any]] = []

    def pytest_runtest_logreport(self, report: Any) -> None:
        if report.when != "call" and not (report.when == "setup" and report.outcome != "passed"):
            return
        entry: dict[str, Any] = {
            "test": report.head_line or report.nodeid,
            "outcome": report.outcome,
            "seconds": round(report.duration, 2),
        }
        if report.failed:
            text = str(report.longrepr)
            lines = [
                line.strip(" |")
                for line in text.splitlines()
                if line.strip(" |").startswith(("- ST", "E  ", "Received", "Documented"))
            ]
            unique = list(dict.fromkeys(line.strip() for line in lines))
            entry["failure"] = unique[:6] or text.splitlines()[-1:]
        self.results.append(entry)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--examples", type=int, default=500, help="per operation (CI: 50)")
    parser.add_argument("-k", default=None, help="pytest -k expression to select tests")
    args = parser.parse_args(argv)
    if args.examples < 1:
        parser.error("--examples must be at least 1")

    import pytest

    os.environ["SYMBOLINK_CONTRACT_EXAMPLES"] = str(args.examples)
    collector = Collector()
    options = [str(TEST_FILE), "-q", "-p", "no:cacheprovider", "--tb=long", "-o", "addopts="]
    if args.k:
        options += ["-k", args.k]
    started = time.perf_counter()
    code = int(pytest.main(options, plugins=[collector]))
    seconds = time.perf_counter() - started

    for entry in collector.results:
        print(f"{entry['outcome']:7} {entry['seconds']:7.2f} s  {entry['test']}")
        for line in entry.get("failure", []):
            print(f"          {line}")
    outcomes = [entry["outcome"] for entry in collector.results]
    summary = {
        "script": "api_contract",
        "examples_per_operation": args.examples,
        "tests": len(outcomes),
        "passed": outcomes.count("passed"),
        "failed": outcomes.count("failed"),
        "seconds": round(seconds, 1),
        "failures": [
            {"test": entry["test"], "why": entry.get("failure", [])}
            for entry in collector.results
            if entry["outcome"] == "failed"
        ],
        "exit_code": code,
    }
    print(json.dumps(summary, separators=(",", ":")))
    return code


if __name__ == "__main__":
    sys.exit(main())
