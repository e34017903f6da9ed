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
from dataclasses import dataclass, field
from pathlib import Path

#: Heads that open a designator (package qualifier removed, case folded) and the kinds counted.
QUANTIFIERS = frozenset({"a", "an", "the"})
KINDS = frozenset({"action", "motion", "location", "object"})
#: Characters that end a Common Lisp token.
_TERMINATING = set("()\"';`,") | set(" \t\n\r\f\v")


@dataclass
class _Frame:
    """An open list while reading: where it starts, its quasi-quotation depth, first atoms."""

    start: int
    depth: int
    excluded: bool
    heads: list[str | None] = field(default_factory=list)
    designator: bool = False


@dataclass
class _Prefix:
    """Reader prefixes waiting for the datum they apply to."""

    quasi: int = 0
    excluded: bool = False


def _bare(token: str) -> str:
    """A symbol's name without package qualifier, ``|...|`` bars or case."""
    return token.replace("|", "").rpartition(":")[2].lower()


#: The features of the Lisp CRAM runs on (SBCL on 64-bit Linux), for ``#+``/``#-``.
FEATURES = frozenset({"sbcl", "unix", "linux", "x86-64", "64-bit", "little-endian", "common-lisp"})


def feature_holds(expression: str) -> bool:
    """Whether a feature expression (``sbcl``, ``(or sbcl ccl)``, ``(and)``) holds on SBCL."""
    tokens = re.findall(r"\(|\)|[^\s()]+", expression.lower())
    stack: list[list] = [[]]
    for token in tokens:
        if token == "(":
            stack.append([])
        elif token == ")" and len(stack) > 1:
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(token.lstrip(":"))

    def holds(item) -> bool:
        if isinstance(item, str):
            return item.rpartition(":")[2] in FEATURES
        if not item:
            return False
        head, args = item[0], item[1:]
        if head == "and":
            return all(holds(a) for a in args)
        if head == "or":
            return any(holds(a) for a in args)
        if head == "not":
            return not holds(args[0]) if args else True
        return False

    return holds(stack[0][0]) if stack[0] else False


class LispScanner:
    """Finds designator forms in one file's text (see the module docstring)."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.pos = 0
        self.stack: list[_Frame] = []
        self.prefix = _Prefix()
        self.found: list[tuple[int, int]] = []

    # -- reading --------------------------------------------------------------------------
    def scan(self) -> list[tuple[int, int]]:
        text, n = self.text, len(self.text)
        while self.pos < n:
            char = text[self.pos]
            if char in " \t\n\r\f\v":
                self.pos += 1
            elif char == ";":
                end = text.find("\n", self.pos)
                self.pos = n if end < 0 else end
            elif char == "(":
                self._open()
            elif char == ")":
                self._close()
            elif char == '"':
                self._skip_string()
            elif char == "'":
                self.pos += 1
            elif char == "`":
                self.prefix.quasi += 1
                self.pos += 1
            elif char == ",":
                self.prefix.quasi -= 1
                self.pos += 2 if text.startswith((",@", ",."), self.pos) else 1
            elif char == "#":
                self._dispatch()
            else:
                self._atom()
        return self.found

    def _current_depth(self) -> tuple[int, bool]:
        outer = self.stack[-1] if self.stack else None
        depth = (outer.depth if outer else 0) + self.prefix.quasi
        excluded = (outer.excluded if outer else False) or self.prefix.excluded
        return depth, excluded

    def _datum_done(self) -> None:
        """A complete datum was read: the waiting prefixes were its own."""
        self.prefix = _Prefix()

    def _open(self) -> None:
        depth, excluded = self._current_depth()
        self.stack.append(_Frame(self.pos, depth, excluded))
        self.prefix = _Prefix()
        self.pos += 1

    def _close(self) -> None:
        self.pos += 1
        if not self.stack:
            return
        frame = self.stack.pop()
        if frame.designator:
            self.found.append((frame.start, self.pos))
        self._note_head(None)
        self._datum_done()

    def _skip_string(self) -> None:
        match = re.compile(r'"(?:[^"\\]|\\.)*"?', re.S).match(self.text, self.pos)
        self.pos = match.end() if match else len(self.text)
        self._note_head(None)
        self._datum_done()

    def _atom(self) -> None:
        start = self.pos
        text, n = self.text, len(self.text)
        while self.pos < n and text[self.pos] not in _TERMINATING:
            if text[self.pos] == "\\":
                self.pos += 1
            elif text[self.pos] == "|":
                end = text.find("|", self.pos + 1)
                self.pos = n - 1 if end < 0 else end
            self.pos += 1
        self._note_head(text[start : self.pos])
        self._datum_done()

    def _dispatch(self) -> None:
        text = self.text
        nxt = text[self.pos + 1 : self.pos + 2]
        if nxt == "|":
            self._skip_block_comment()
        elif nxt == "\\":
            self.pos += 3  # '#\' and the character itself, even '(' or ' '
            while self.pos < len(text) and text[self.pos] not in _TERMINATING:
                self.pos += 1
            self._note_head(None)
            self._datum_done()
        elif nxt in "+-":
            self._feature(nxt)
        else:  # #' #( #p #: #. #x ...: a prefix to the next datum
            self.pos += 2 if nxt in "'(.:" and nxt != "(" else 1
            if nxt.isalpha():
                self.pos += 1

    def _feature(self, sign: str) -> None:
        """``#+expr`` / ``#-expr``: read the expression; the next datum is excluded unless it
        holds (``+``) or fails (``-``)."""
        text, pos = self.text, self.pos + 2
        while pos < len(text) and text[pos] in " \t\n\r":
            pos += 1
        start, depth = pos, 0
        while pos < len(text):
            char = text[pos]
            if char == "(":
                depth += 1
            elif char == ")":
                depth -= 1
                if depth <= 0:
                    pos += 1
                    break
            elif depth == 0 and char in _TERMINATING:
                break
            pos += 1
        self.pos = pos
        holds = feature_holds(text[start:pos])
        excluded = self.prefix.excluded or holds != (sign == "+")
        self.prefix.excluded = excluded

    def _skip_block_comment(self) -> None:
        depth, text, pos = 0, self.text, self.pos
        while pos < len(text):
            if text.startswith("#|", pos):
                depth, pos = depth + 1, pos + 2
            elif text.startswith("|#", pos):
                depth, pos = depth - 1, pos + 2
                if depth == 0:
                    break
            else:
                pos += 1
        self.pos = pos

    def _note_head(self, token: str | None) -> None:
        """Record the first two elements of the innermost open list; decide designator-ness."""
        if not self.stack:
            return
        frame = self.stack[-1]
        if len(frame.heads) >= 2:
            return
        frame.heads.append(None if token is None else _bare(token))
        if len(frame.heads) == 2:
            head, kind = frame.heads
            top_level = not any(f.designator for f in self.stack[:-1])
            frame.designator = (
                head in QUANTIFIERS
                and kind in KINDS
                and frame.depth <= 0
                and not frame.excluded
                and top_level
            )


def _line_column(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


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
                line, column = _line_column(text, start)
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
