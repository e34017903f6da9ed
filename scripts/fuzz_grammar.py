"""Fuzz the designator/plan reader: valid texts must read back, everything else must fail cleanly.

Usage: ``python scripts/fuzz_grammar.py [--n 100000] [--seed S]``.

Inputs come from four families, all driven by one seeded :class:`random.Random`:

* **valid** texts built together with the AST they must read as (nested designators,
  properties, bindings, ``(and ...)`` forms, strings with escapes, numbers with signs and
  exponents, symbols with hyphens and non-ASCII letters, triples, whole ``(plan ...)`` forms),
  laid out with comments and odd whitespace (tabs, CRLF, form feeds);
* **mutated** valid texts (characters or tokens deleted, inserted, duplicated, swapped,
  replaced; truncation);
* **extreme** texts (nesting up to 10,000 deep, atoms up to 250 kB, unbalanced parentheses,
  NUL characters, lone surrogates, CR-only line ends, a byte-order mark, random code points);
* random **bytes** read through ``parse_file`` (invalid UTF-8 among them).

Checked for every input: it is read, or it raises :class:`symbolink.grammar.GrammarError` with
``line >= 1`` and ``column >= 1`` (only the two whole-text problems, "holds no instructions"
and "input is N bytes", carry no position); no other exception. Every text that is read must
print (``format_plan``) and read back to an equal AST; a valid text must read as the AST it
was built with, and each bare instruction's ``text`` must be exactly its source.

The same generators drive ``tests/robustness/test_grammar_fuzz.py`` (through hypothesis, which
supplies the random source there). Prints counts and timings; the last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field

from _fuzz_invalid import extreme, mutate, random_bytes
from _fuzz_valid import Generator
from symbolink.core.designator import (
    Plan,
)
from symbolink.grammar import (
    MAX_BYTES,
    GrammarError,
    format_plan,
    parse_file,
    parse_text,
)

POSITIONLESS = ("the text holds no instructions", "input is ")
_ONLY_LAYOUT = re.compile(r"(?:[ \t\f\r\n]+|;[^\n]*)*")

__all__ = ["Generator", "extreme", "mutate", "random_bytes", "read", "read_bytes", "run"]


# -- checking one input ------------------------------------------------------------------------
@dataclass
class Outcome:
    """What reading one input did: ``kind`` is ``parsed``, ``grammar_error`` or ``other``;
    ``seconds`` the time to read it [s]; ``problems`` every property it broke."""

    kind: str
    seconds: float
    plan: Plan | None = None
    error: BaseException | None = None
    problems: list[str] = field(default_factory=list)


def check_error(error: GrammarError, text: str | None) -> list[str]:
    """The ways ``error`` breaks the contract: a position (1-based) unless it is a whole-text
    problem, and a message that prints."""
    problems = []
    try:
        str(error)
    except Exception as exc:  # the message itself must never fail
        problems.append(f"str(GrammarError) raised {type(exc).__name__}: {exc}")
    if error.line >= 1 and error.column >= 1:
        return problems
    if not error.message.startswith(POSITIONLESS):
        problems.append(f"no position (line {error.line}, column {error.column}): {error.message}")
    elif (
        text is not None
        and error.message.startswith(POSITIONLESS[0])
        and not _ONLY_LAYOUT.fullmatch(text)
    ):
        problems.append(f"'holds no instructions' for a text with content: {text[:60]!r}")
    return problems


def read(text: str) -> Outcome:
    """Read ``text`` with ``parse_text``, timing it, and check the outcome."""
    started = time.perf_counter()
    try:
        plan = parse_text(text, source="<fuzz>")
    except GrammarError as error:
        outcome = Outcome("grammar_error", time.perf_counter() - started, error=error)
        outcome.problems += check_error(error, text)
        return outcome
    except Exception as error:  # the property under test: nothing else may leave
        outcome = Outcome("other", time.perf_counter() - started, error=error)
        outcome.problems.append(f"{type(error).__name__}: {str(error)[:200]}")
        return outcome
    outcome = Outcome("parsed", time.perf_counter() - started, plan=plan)
    outcome.problems += round_trip(plan)
    return outcome


def read_bytes(data: bytes, path: str) -> Outcome:
    """Write ``data`` to ``path`` and read it with ``parse_file``."""
    with open(path, "wb") as stream:
        stream.write(data)
    started = time.perf_counter()
    try:
        plan = parse_file(path)
    except GrammarError as error:
        outcome = Outcome("grammar_error", time.perf_counter() - started, error=error)
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError:
            text = None
        outcome.problems += check_error(error, text)
        return outcome
    except Exception as error:
        outcome = Outcome("other", time.perf_counter() - started, error=error)
        outcome.problems.append(f"{type(error).__name__}: {str(error)[:200]}")
        return outcome
    outcome = Outcome("parsed", time.perf_counter() - started, plan=plan)
    outcome.problems += round_trip(plan)
    return outcome


def round_trip(plan: Plan) -> list[str]:
    """Problems with printing ``plan`` and reading it back (an empty list when it holds)."""
    try:
        printed = format_plan(plan)
    except Exception as error:
        return [f"format_plan raised {type(error).__name__}: {str(error)[:200]}"]
    try:
        again = parse_text(printed, max_bytes=4 * MAX_BYTES)
    except Exception as error:
        return [f"printed text does not read back ({type(error).__name__}): {str(error)[:200]}"]
    if again != plan:
        return [f"printed text reads back as another AST: {printed[:200]!r}"]
    return []


def check_valid(rng: random.Random, gen: Generator) -> tuple[str, Outcome]:
    """One valid text: it must read, as the AST it was built with."""
    gen.variables.clear()
    if rng.random() < 0.6:
        text, expected, sources = gen.bare()
    else:
        text, expected = gen.plan()
        sources = None
    outcome = read(text)
    if outcome.kind != "parsed":
        outcome.problems.append("a valid text was not read")
        return text, outcome
    if outcome.plan != expected:
        outcome.problems.append("read as another AST than the one it was built with")
    if sources is not None:
        found = [item.text for item in outcome.plan.steps[0].instructions]
        if found != sources:
            outcome.problems.append("an instruction's text is not its exact source")
    return text, outcome


# -- the run -----------------------------------------------------------------------------------
FAMILIES = (("valid", 0.3), ("mutated", 0.5), ("extreme", 0.12), ("bytes", 0.08))


def one_input(rng: random.Random, gen: Generator, family: str, path: str) -> tuple[str, Outcome]:
    """One input of ``family`` (``path``: the scratch file raw bytes are read from) and how the
    grammar read it."""
    gen.variables.clear()
    if family == "valid":
        return check_valid(rng, gen)
    base = gen.bare()[0] if rng.random() < 0.7 else gen.plan()[0]
    if family == "mutated":
        text = mutate(rng, base)
        return text, read(text)
    if family == "extreme":
        text = extreme(rng, base)
        return text, read(text)
    data = random_bytes(rng, base)
    return data.decode("latin-1"), read_bytes(data, path)


def run(n: int, seed: int, log=print) -> dict[str, object]:
    """Read ``n`` inputs from the four families; return the summary (see the module doc)."""
    rng = random.Random(seed)
    gen = Generator(rng)
    counts: Counter[str] = Counter()
    by_family: Counter[str] = Counter()
    problems: Counter[str] = Counter()
    examples: list[dict[str, str]] = []
    times: list[float] = []
    slowest = (0.0, "")
    weights = [w for _, w in FAMILIES]
    fd, path = tempfile.mkstemp(prefix="fuzz-grammar-", suffix=".plan")
    os.close(fd)
    started = time.perf_counter()
    try:
        for _ in range(n):
            family = rng.choices([f for f, _ in FAMILIES], weights)[0]
            text, outcome = one_input(rng, gen, family, path)
            by_family[family] += 1
            counts[outcome.kind] += 1
            times.append(outcome.seconds)
            if outcome.seconds > slowest[0]:
                slowest = (outcome.seconds, f"{family}: {len(text)} characters {text[:40]!r}")
            for problem in outcome.problems:
                key = problem.split(":")[0][:80]
                problems[key] += 1
                if len(examples) < 10:
                    examples.append({"family": family, "problem": problem, "input": text[:120]})
    finally:
        os.unlink(path)
    elapsed = time.perf_counter() - started
    times.sort()
    p99 = times[min(len(times) - 1, int(0.99 * len(times)))] if times else 0.0
    summary = {
        "name": "fuzz_grammar",
        "inputs": n,
        "seed": seed,
        "families": dict(by_family),
        "parsed": counts["parsed"],
        "grammar_errors": counts["grammar_error"],
        "other_exceptions": counts["other"],
        "problems": sum(problems.values()),
        "problem_kinds": dict(problems),
        "max_s": round(times[-1] if times else 0.0, 4),
        "p99_s": round(p99, 5),
        "median_s": round(times[len(times) // 2] if times else 0.0, 6),
        "wall_s": round(elapsed, 1),
    }
    _print_summary(summary, counts, problems, examples, slowest[1], log)
    return summary


def _print_summary(
    summary: dict, counts: Counter, problems: Counter, examples: list, slowest: str, log
) -> None:
    """The run's counts, broken properties with examples, and the time per input."""
    n, seed, by_family, elapsed = (
        summary["inputs"],
        summary["seed"],
        summary["families"],
        summary["wall_s"],
    )
    p99 = summary["p99_s"]
    log(f"{n} inputs (seed {seed}) in {elapsed:.1f} s: {dict(by_family)}")
    log(f"{'parsed':36} {counts['parsed']:8d}")
    log(f"{'GrammarError':36} {counts['grammar_error']:8d}")
    log(f"{'other exceptions (must be 0)':36} {counts['other']:8d}")
    log(f"{'broken properties (must be 0)':36} {sum(problems.values()):8d}")
    for key, count in problems.most_common():
        log(f"  {count:6d}  {key}")
    for example in examples:
        log(f"  e.g. [{example['family']}] {example['problem'][:150]}")
        log(f"       input {example['input']!r}")
    log(f"{'time per input: median [ms]':36} {1000 * summary['median_s']:8.3f}")
    log(f"{'time per input: p99 [ms]':36} {1000 * p99:8.2f}")
    log(f"{'time per input: max [ms]':36} {1000 * summary['max_s']:8.1f}  ({slowest})")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=100_000, help="inputs to read (default 100000)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    args = parser.parse_args(argv)
    if args.n < 1:
        parser.error(f"--n must be >= 1, got {args.n}")
    summary = run(args.n, args.seed)
    print(json.dumps(summary))
    return 0 if summary["other_exceptions"] == 0 and summary["problems"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
