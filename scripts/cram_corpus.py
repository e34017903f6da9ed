"""Measure how much of CRAM's own designator text the grammar reads.

Usage::

    python scripts/cram_corpus.py extract CRAM_DIR OUT_DIR   # CRAM_DIR: a clone or a git dir
    python scripts/cram_corpus.py measure OUT_DIR [--show N] [--json]

``extract`` reads every ``*.lisp`` file of a CRAM checkout (``fetch github:cram2/cram``) with a
small Common Lisp reader (strings, ``#\\`` characters, ``|symbols|``, ``;`` and ``#| |#``
comments, ``#+nil``/``#-(and)`` feature exclusion, quote, quasi-quote and unquote) and writes
every outermost ``(a|an|the action|motion|location|object ...)`` form, package prefixes such
as ``desig:an`` included, that stands outside comments and outside quasi-quotation, verbatim,
one JSON object a line (``file``, ``line``, ``column``, ``text``), to ``OUT_DIR/forms.jsonl``.
Keep OUT_DIR outside the repository: CRAM's text is not ours to commit.

``measure`` reads each form on its own with ``symbolink.grammar.parse_text`` and translates it
with the bundled knowledge base (``translate_plan``). Per form the outcome is one of:
``translated`` (at least one constraint, nothing ignored), ``ignored`` (read; every instruction
reported under ``ignored`` with a reason), ``partly`` (some of each) or a ``grammar error``
(the message is printed). Prints the counts, the share read without a grammar error (target
>= 95 %), the reasons grouped, and the first ``--show`` errors; the last line is JSON.
Exit 1 when a read form got neither a translation nor a reason.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

from _lisp_scanner import LispScanner, feature_holds, line_column

__all__ = ["LispScanner", "extract", "feature_holds", "lisp_files", "measure"]


def lisp_files(cram: Path) -> list[tuple[str, str]]:
    """``(path, text)`` of every ``*.lisp`` file, from a work tree or a (bare) git dir."""
    if (cram / "HEAD").is_file() and (cram / "objects").is_dir():
        git = ["git", "--git-dir", str(cram)]
        names = subprocess.run(
            [*git, "ls-tree", "-r", "--name-only", "HEAD"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.split("\n")
        files = []
        for name in sorted(n for n in names if n.endswith(".lisp")):
            blob = subprocess.run(
                [*git, "show", f"HEAD:{name}"], check=True, capture_output=True
            ).stdout
            files.append((name, blob.decode("utf-8", "replace")))
        return files
    return [
        (str(p.relative_to(cram)), p.read_text("utf-8", "replace"))
        for p in sorted(cram.rglob("*.lisp"))
    ]


def extract(cram: Path, out: Path) -> int:
    """Write the forms of ``cram`` to ``out/forms.jsonl``; the number written."""
    out.mkdir(parents=True, exist_ok=True)
    count = 0
    with (out / "forms.jsonl").open("w", encoding="utf-8") as stream:
        for name, text in lisp_files(cram):
            for start, end in LispScanner(text).scan():
                line, column = line_column(text, start)
                record = {"file": name, "line": line, "column": column, "text": text[start:end]}
                stream.write(json.dumps(record, ensure_ascii=False) + "\n")
                count += 1
    return count


# -- measuring -----------------------------------------------------------------------------
def _reason_group(reason: str) -> str:
    """A reason with its specifics removed, for grouping: ``unknown action 'going'``."""
    return re.split(r"; known:|; did you mean|; its parts|; name one", reason)[0]


def measure(out: Path, show: int) -> dict:
    from symbolink.grammar import GrammarError, parse_text
    from symbolink.kb import load_knowledge, translate_plan

    kb = load_knowledge()
    forms = [json.loads(line) for line in (out / "forms.jsonl").read_text("utf-8").splitlines()]
    outcomes: Counter[str] = Counter()
    reasons: Counter[str] = Counter()
    verbs: Counter[str] = Counter()
    errors: list[str] = []
    unanswered = 0
    for form in forms:
        try:
            plan = parse_text(form["text"], source=f"{form['file']}:{form['line']}")
        except GrammarError as error:
            outcomes["grammar error"] += 1
            errors.append(f"{form['file']}:{form['line']}: {error.message}")
            continue
        translation = translate_plan(plan, kb)
        constraints = sum(len(s.constraints) for s in translation.steps)
        ignored = translation.ignored
        if any(not item.reason for item in ignored):
            unanswered += 1
        for item in ignored:
            reasons[_reason_group(item.reason)] += 1
        for step in translation.steps:
            for chain in step.constraints:
                for source in chain.sources:
                    verbs[source.constraint.action] += 1
        outcome = (
            "partly" if constraints and ignored else "translated" if constraints else "ignored"
        )
        outcomes[outcome] += 1
    total = len(forms)
    read = total - outcomes["grammar error"]
    summary = {
        "name": "cram_corpus",
        "forms": total,
        "read": read,
        "read_share": round(read / total, 4) if total else 0.0,
        "translated": outcomes["translated"],
        "partly": outcomes["partly"],
        "ignored_with_reason": outcomes["ignored"],
        "grammar_errors": outcomes["grammar error"],
        "unanswered": unanswered,
        "constraints_by_action": dict(verbs.most_common()),
    }
    share = 100 * read / max(total, 1)
    print(f"forms {total}; read without a grammar error {read} ({share:.1f} %)")
    for key in ("translated", "partly", "ignored", "grammar error"):
        print(f"  {key:<14} {outcomes[key]}")
    print("reasons (grouped):")
    for reason, n in reasons.most_common():
        print(f"  {n:4d}  {reason}")
    for line in errors[:show]:
        print("error:", line)
    print(json.dumps(summary))
    return summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    ex = sub.add_parser("extract", help="write OUT_DIR/forms.jsonl from a CRAM checkout")
    ex.add_argument("cram", type=Path)
    ex.add_argument("out", type=Path)
    me = sub.add_parser("measure", help="read and translate OUT_DIR/forms.jsonl")
    me.add_argument("out", type=Path)
    me.add_argument("--show", type=int, default=20, help="grammar errors to print")
    args = parser.parse_args()
    if args.command == "extract":
        print(f"{extract(args.cram, args.out)} forms written to {args.out / 'forms.jsonl'}")
        return
    summary = measure(args.out, args.show)
    sys.exit(1 if summary["unanswered"] else 0)


if __name__ == "__main__":
    main()
