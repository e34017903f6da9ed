"""The fenced blocks of README.md and docs/*.md, as the doc runner (test_docs_run.py) reads them.

A block is run (or checked) according to its info string:

* ``sh`` / ``bash`` / ``console``: every command in it runs (a command continues over lines
  ending in ``\\`` and over open quotes); ``symbolink`` commands in-process, everything else
  (``curl``, pipes into ``jq``) under bash, against a live server that stands in for
  ``localhost:8000``. Each must exit 0.
* ``json``: must parse; when it follows a command block with only blank lines between, it is
  that block's last command's answer and must equal it (as parsed JSON). An answer shown in
  part — with ``...`` — is an *excerpt*: every string and number it shows must appear in the
  answer.
* ``lisp`` / ``plan``: must parse with the grammar (and a plan must hold together).
* ``python``: runs, with the names of ``symbolink.controller`` and a ``translation`` / ``steps``
  of the pancake plan defined.
* Anything else (output listings, tables, YAML): shown, not run.

A block opts out with an HTML comment on the line just above its fence, which readers of the
rendered page do not see, and which must give the reason::

    <!-- doc-runner: skip (the answer when my.owl is broken, which this page describes) -->

Commands that are never run, wherever they appear, are listed with their reasons in
``test_docs_run.NOT_RUN`` (``make``, ``docker``, a server on every interface, long runs).
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```[ \t]*$", re.S | re.M)
DIRECTIVE = re.compile(r"<!--\s*doc-runner:\s*(\w[\w-]*)\s*(?:\((.*?)\))?\s*-->\s*$")
COMMAND_KINDS = ("sh", "bash", "console", "shell")


@dataclass(frozen=True)
class Block:
    """One fenced block: where it is, its info string, its text, the directive above it
    (``skip``) with its reason, and whether only blank lines separate it from the block
    before (``follows``)."""

    path: Path
    line: int
    info: str
    text: str
    directive: str | None = None
    reason: str | None = None
    follows: bool = False

    @property
    def where(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def documents() -> list[Path]:
    """README.md and every docs/*.md."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def blocks(path: Path) -> list[Block]:
    text = path.read_text(encoding="utf-8")
    found: list[Block] = []
    previous_end = None
    for match in FENCE.finditer(text):
        before = text[: match.start()]
        line = before.count("\n") + 1
        preceding = before.rstrip("\n").rpartition("\n")[2]
        directive = DIRECTIVE.search(preceding)
        between = text[previous_end : match.start()] if previous_end is not None else "x"
        found.append(
            Block(
                path=path,
                line=line,
                info=match.group(1).strip().split(" ")[0].lower(),
                text=match.group(2),
                directive=directive.group(1) if directive else None,
                reason=(directive.group(2) or "").strip() if directive else None,
                follows=between.strip() == "" or (directive is not None and _only(between)),
            )
        )
        previous_end = match.end()
    return found


def _only(between: str) -> bool:
    return all(not line.strip() or DIRECTIVE.search(line) for line in between.splitlines())


def commands(text: str) -> list[str]:
    """The shell commands of a block: comments dropped, continued lines joined."""
    result: list[str] = []
    pending = ""
    continued = False
    for raw in text.splitlines():
        line = raw.rstrip()
        if not pending and (not line.strip() or line.lstrip().startswith("#")):
            continue
        joint = " " if continued else "\n"
        pending = f"{pending}{joint}{line}" if pending else line
        continued = pending.endswith("\\")
        if continued:
            pending = pending[:-1]
            continue
        try:
            shlex.split(pending, comments=True)
        except ValueError:  # an open quote: the command goes on
            continue
        result.append(pending)
        pending = ""
    if pending:
        result.append(pending)
    return result
