"""Symbolic pipeline figures: parse, translate, and knowledge-base start-up.

* ``parse_ratio``: parse + transform of the paper's designator (``symbolink.grammar.parse_text``)
  against a bare Lark LALR parse of the same text with the same grammar (target <= 1.5);
  ``cram_parse_ratio``: the same for ten designators in CRAM's own styles
  (``tests/fixtures/designators/cram_styles.lisp``: package-qualified heads, keywords, motions,
  value lists). ``--parse-only`` prints only these two figures.
* ``translate_us``: in-process ``translate_plan`` of the pancake plan after warm-up, per
  constraint instance (target p50 <= 200 µs, p99 <= 1 ms).
* ``kb_cold_s`` / ``kb_warm_s``: ``load_knowledge`` in a fresh process with an empty cache
  (HermiT runs) and with the compiled-snapshot cache filled (targets 2 s and 0.3 s); the time is
  measured inside the process around import + load, so interpreter start-up is excluded.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from importlib import resources
from pathlib import Path

import numpy as np
from _timing import percentiles, sample_us

ROOT = Path(__file__).resolve().parents[1]
PAPER_DESIGNATOR = (ROOT / "tests" / "fixtures" / "designators" / "paper.lisp").read_text()
CRAM_STYLES = (ROOT / "tests" / "fixtures" / "designators" / "cram_styles.lisp").read_text()
PLAN = ROOT / "examples" / "pancake.plan"

LOAD_SNIPPET = """
import time, sys
t = time.perf_counter()
from symbolink.kb import load_knowledge
load_knowledge(cache_dir=sys.argv[1])
print(time.perf_counter() - t)
"""


def kb_start_s(cache_dir: str) -> float:
    out = subprocess.run(
        [sys.executable, "-c", LOAD_SNIPPET, cache_dir], capture_output=True, text=True, check=True
    )
    return float(out.stdout.strip().splitlines()[-1])


def parse_figures(text: str, n: int = 3000) -> tuple[np.ndarray, np.ndarray, float]:
    """Samples [µs] of ``parse_text(text)`` and of a bare Lark LALR parse, and their median
    ratio."""
    import lark
    from symbolink.grammar import parse_text

    grammar_text = resources.files("symbolink.grammar").joinpath("designator.lark").read_text()
    bare = lark.Lark(grammar_text, parser="lalr")
    ours = sample_us(lambda: parse_text(text), n)
    baseline = sample_us(lambda: bare.parse(text), n)
    return ours, baseline, float(np.median(ours) / np.median(baseline))


def print_parse_only(
    parse_ratio: float, cram_ratio: float, cram_ours: np.ndarray, cram_base: np.ndarray
) -> None:
    """``--parse-only``: the two parse ratios and the CRAM styles' parse times [µs]."""
    print(f"parse ratio, paper designator: {parse_ratio:.3f} (target <= 1.5)")
    print(f"parse ratio, CRAM styles:      {cram_ratio:.3f} (target <= 1.5)")
    print(
        json.dumps(
            {
                "name": "symbolic-parse",
                "parse_ratio": round(parse_ratio, 3),
                "cram_parse_ratio": round(cram_ratio, 3),
                "cram_parse_us": percentiles(cram_ours),
                "cram_bare_lark_us": percentiles(cram_base),
                "baseline": "bare lark LALR parse",
            }
        )
    )


def main() -> None:
    from symbolink.grammar import parse_file
    from symbolink.kb import load_knowledge, translate_plan

    ours, baseline, parse_ratio = parse_figures(PAPER_DESIGNATOR)
    cram_ours, cram_base, cram_ratio = parse_figures(CRAM_STYLES, 1000)
    if "--parse-only" in sys.argv[1:]:
        print_parse_only(parse_ratio, cram_ratio, cram_ours, cram_base)
        return

    with tempfile.TemporaryDirectory() as cache:
        kb = load_knowledge(cache_dir=cache)
        plan = parse_file(PLAN)
        n_constraints = sum(len(step.instructions) for step in plan.steps)
        per_plan = sample_us(lambda: translate_plan(plan, kb), 2000)
        per_constraint = per_plan / n_constraints

    with tempfile.TemporaryDirectory() as cache:
        cold = [kb_start_s(tempfile.mkdtemp(dir=cache)) for _ in range(3)]
        kb_start_s(cache)  # fill
        warm = [kb_start_s(cache) for _ in range(5)]

    p_parse, p_base = percentiles(ours), percentiles(baseline)
    p_tr = percentiles(per_constraint)
    rows = [
        ("parse+transform paper designator [us]", p_parse["median"], p_parse["p99"], ""),
        ("bare Lark LALR parse (baseline) [us]", p_base["median"], p_base["p99"], ""),
        ("parse ratio", parse_ratio, float("nan"), "<= 1.5"),
        ("parse ratio, CRAM styles", cram_ratio, float("nan"), "<= 1.5"),
        ("translate per constraint [us]", p_tr["median"], p_tr["p99"], "p50 <= 200, p99 <= 1000"),
        ("KB cold start, HermiT [s] (min/max)", min(cold), max(cold), "<= 2"),
        ("KB warm start, cache [s] (min/max)", min(warm), max(warm), "<= 0.3"),
    ]
    print(f"{'figure':<40} {'median':>10} {'p99':>10}  target")
    for label, a, b, target in rows:
        print(f"{label:<40} {a:>10.3f} {b:>10.3f}  {target}")
    print(f"({n_constraints} constraint instances in {PLAN.name})")
    print(
        json.dumps(
            {
                "name": "symbolic",
                "parse_ratio": round(parse_ratio, 3),
                "cram_parse_ratio": round(cram_ratio, 3),
                "parse_us": p_parse,
                "bare_lark_us": p_base,
                "translate_us": {"p50": p_tr["median"], "p99": p_tr["p99"]},
                "kb_cold_s": round(float(np.median(cold)), 3),
                "kb_warm_s": round(float(np.median(warm)), 3),
                "baseline": "bare lark LALR parse",
            }
        )
    )


if __name__ == "__main__":
    main()
