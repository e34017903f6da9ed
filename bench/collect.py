"""Run every ``bench/NAME.py`` and collect its last-line JSON into ``docs/benchmarks.md``.

Each benchmark prints a readable table and, as its last line, one JSON object with its figures.
Benchmarks are figures, not tests: a slow result never fails this script; a benchmark that
crashes or prints no JSON is reported as such in the document.

Usage: ``python bench/collect.py [NAME ...]`` (default: all).
"""

from __future__ import annotations

import datetime as dt
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
OUT = ROOT / "docs" / "benchmarks.md"
SKIP = {"collect"}


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"{platform.system()} {platform.release()}"
    )


def run(name: str) -> tuple[str, dict | None, str]:
    """Run one benchmark; returns (its printed table, its JSON figures or None, error text)."""
    proc = subprocess.run(
        [sys.executable, str(BENCH / f"{name}.py")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    lines = proc.stdout.rstrip().splitlines()
    if proc.returncode != 0 or not lines:
        return proc.stdout, None, proc.stderr[-2000:] or f"exit {proc.returncode}"
    try:
        figures = json.loads(lines[-1])
    except json.JSONDecodeError:
        return proc.stdout, None, "the last line is not a JSON object"
    return "\n".join(lines[:-1]), figures, ""


def main(argv: list[str]) -> int:
    names = argv or sorted(
        p.stem for p in BENCH.glob("*.py") if p.stem not in SKIP and not p.stem.startswith("_")
    )
    parts = [
        "# Benchmarks",
        "",
        "Made by `make bench` (`bench/collect.py`); figures, not pass/fail.",
        f"Machine: {machine()}. Date: {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC.",
        "",
    ]
    for name in names:
        print(f"== {name}", flush=True)
        table, figures, error = run(name)
        print(table)
        parts += [f"## {name}", "", "```", table.strip() or "(no table)", "```", ""]
        if figures is None:
            parts += [f"**failed:** `{error.strip().splitlines()[-1] if error else '?'}`", ""]
            print(f"   FAILED: {error}", file=sys.stderr)
        else:
            parts += ["```json", json.dumps(figures, indent=2), "```", ""]
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text("\n".join(parts), encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
