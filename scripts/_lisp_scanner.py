"""A small Common Lisp reader for ``scripts/cram_corpus.py``: where the designator forms are.

:class:`LispScanner` walks a Lisp file's text (strings, ``#\\`` characters, ``|symbols|``,
``;`` and ``#| |#`` comments, ``#+``/``#-`` feature exclusion by :func:`feature_holds`, quote,
quasi-quote and unquote) and yields the ``(start, end)`` offsets of every outermost
``(a|an|the action|motion|location|object ...)`` form outside comments and quasi-quotation.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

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


def line_column(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1
