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

from symbolink.core.designator import (
    Binding,
    Designator,
    Form,
    NamedInstruction,
    Node,
    Number,
    Perform,
    Plan,
    Property,
    Step,
    String,
    Symbol,
    Triple,
    Variable,
)
from symbolink.grammar import (
    MAX_BYTES,
    GrammarError,
    bare_name,
    format_plan,
    parse_file,
    parse_text,
)

# -- alphabets ---------------------------------------------------------------------------------
#: Letters a symbol may start with (ASCII, Latin-1, Greek, Cyrillic, CJK, underscore).
LETTERS = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_éßñøλΩжЯ字ä"
#: Punctuation a symbol may start with.
SYMBOL_PUNCT = ":*<>!/"
#: Characters after the first: letters, digits (an Arabic-Indic one too), punctuation.
SYMBOL_REST = LETTERS + "0123456789٣" + ":*<>!/+.-" + "----"
#: Words a planner would write; any of them is a valid symbol.
WORDS = (
    "type",
    "push",
    "object",
    "object-part",
    "part-of",
    "spatula",
    "blade",
    "pancake",
    "location",
    "under",
    "destination",
    "desired-effect",
    "pose",
    "succeeds",
    "lift",
    "damaged",
    "on",
    "counter",
    "and",
    "nan",
    "NaN",
    "inf",
    "a",
    "the",
    "an",
    "perform",
    "plan",
    "x->y",
    "<>",
    "*",
    "ü-ber",
)
#: Heads a plain list or a property cannot have (they make designators or perform forms).
RESERVED_HEADS = frozenset({"a", "an", "the", "perform", "plan"})
QUANTIFIERS = ("a", "an", "the")
#: Characters inside strings: anything but the quote and the backslash (added as escapes).
STRING_CHARS = (
    "abc xyz ABC 019 ()[];?=,.-_ éλж字 \n\t\r\x00\x07\x1b\u2028\ufeff\ud800\udfff🥞" + '"' + "'"
)
#: Escapes a string may contain and what they stand for.
ESCAPES = {"\\n": "\n", "\\t": "\t", "\\r": "\r", "\\\\": "\\", '\\"': '"', "\\'": "'"}
#: Characters comments may contain (no newline: it ends the comment).
COMMENT_CHARS = "abc ()\"';?=,\t\r\x00éλ字\ud800🥞"
#: Characters the mutator inserts.
INSERTS = "()()\"'\\;?=,.+-:eE0123456789 \t\r\n\x00\x0c\ufeff\ud800\udc00é字 aZ_#|`[]{}~^$%&@"
#: Tokens the mutator inserts.
TOKENS = (
    "(",
    ")",
    "(perform",
    "(an action",
    "(a",
    "(plan",
    "(step",
    "(constraint",
    "(priority",
    "(context",
    "?x =",
    "=",
    ",",
    "'lift'",
    '"x',
    "'",
    "1e999",
    "-.5e-3",
    "nan",
    ";",
    "\\",
    "?",
    "))",
    "((",
)

SEPARATORS = (" ", " ", " ", "\t", "\n", "\r\n", "\x0c", "  \t ", "\n\n", "\r\n\t")
#: What ``Generator.sep`` picks from (None: a comment); weights by repetition.
_LAYOUT = (*SEPARATORS, *SEPARATORS, *SEPARATORS, None)
#: What ``Generator.string_text`` picks from: characters, and escapes one time in four.
_STRING_PIECES = (*STRING_CHARS, *(tuple(ESCAPES) * (len(STRING_CHARS) // 18 + 1)))
#: The two whole-text problems that carry no line and column.
POSITIONLESS = ("the text holds no instructions", "input is ")
_ONLY_LAYOUT = re.compile(r"(?:[ \t\f\r\n]+|;[^\n]*)*")


# -- valid texts, each with the AST it must read as --------------------------------------------
@dataclass
class Generator:
    """Builds valid designator/plan text together with its expected AST.

    ``rng`` is any :class:`random.Random` (hypothesis's ``st.randoms()`` in the tests);
    ``depth`` bounds list nesting, ``width`` the number of values in a list, ``atom`` the
    length of generated names and strings [characters].
    """

    rng: random.Random
    depth: int = 4
    width: int = 4
    atom: int = 10
    variables: list[str] = field(default_factory=list)

    # -- layout
    def sep(self, required: bool = True) -> str:
        """Whitespace or a comment between tokens; may be empty when not ``required``."""
        r = self.rng
        pick = r.randrange(len(_LAYOUT) if required else len(_LAYOUT) + 4)
        if pick >= len(_LAYOUT):
            return ""
        layout = _LAYOUT[pick]
        if layout is not None:
            return layout
        comment = "".join(r.choice(COMMENT_CHARS) for _ in range(r.randint(0, self.atom)))
        return " ;" + comment + r.choice(("\n", "\r\n"))

    # -- atoms
    def symbol_text(self, avoid: frozenset[str] = frozenset()) -> str:
        r = self.rng
        while True:
            if r.random() < 0.4:
                name = r.choice(WORDS)
            else:
                first = r.choice(SYMBOL_PUNCT) if r.random() < 0.1 else r.choice(LETTERS)
                rest = "".join(r.choice(SYMBOL_REST) for _ in range(r.randint(0, self.atom)))
                name = first + rest
            # case and package do not count: desig:an and AN open designators too
            if bare_name(name) not in avoid:
                return name

    def kind_text(self) -> str:
        """A designator kind as the reader stores it: lower case, no package qualifier."""
        while True:
            kind = bare_name(self.symbol_text())
            if kind and (kind[0].isalpha() or kind[0] in SYMBOL_PUNCT or kind[0] == "_"):
                return kind

    def symbol(self) -> tuple[str, Node]:
        name = self.symbol_text()
        return name, Symbol(name)

    def number(self) -> tuple[str, Node]:
        r = self.rng
        sign = r.choice(("", "", "-", "+"))

        def digits(n_max: int) -> str:
            return "".join(r.choice("0123456789") for _ in range(r.randint(1, n_max)))

        shape = r.randrange(5)
        if shape == 0:
            text = sign + digits(18)
            return text, Number(int(text))
        if shape == 1:
            mantissa = digits(6) + "." + (digits(6) if r.random() < 0.7 else "")
        elif shape == 2:
            mantissa = "." + digits(6)
        else:
            mantissa = digits(6) + (("." + digits(4)) if r.random() < 0.5 else "")
        exponent = ""
        if shape >= 3 or r.random() < 0.3:
            exponent = r.choice("eE") + r.choice(("", "+", "-")) + str(r.randint(0, 290))
        text = sign + mantissa + exponent
        return text, Number(float(text))

    def string_text(self, quote: str, first_letter: bool = False) -> tuple[str, str]:
        """Source text of a string in ``quote`` and the value it stands for."""
        r = self.rng
        text, value = [], []
        if first_letter:
            letter = r.choice(LETTERS)
            text.append(letter)
            value.append(letter)
        for _ in range(r.randint(0, self.atom)):
            piece = r.choice(_STRING_PIECES)
            if piece in ESCAPES:
                text.append(piece)
                value.append(ESCAPES[piece])
            elif piece not in (quote, "\\"):
                text.append(piece)
                value.append(piece)
        return quote + "".join(text) + quote, "".join(value)

    def string(self) -> tuple[str, Node]:
        text, value = self.string_text(self.rng.choice("\"'"))
        return text, String(value)

    def variable_name(self) -> str:
        r = self.rng
        if self.variables and r.random() < 0.5:
            return r.choice(self.variables)
        name = r.choice(LETTERS + "0123456789") + "".join(
            r.choice(SYMBOL_REST) for _ in range(r.randint(0, self.atom // 2))
        )
        self.variables.append(name)
        return name

    def variable(self) -> tuple[str, Node]:
        name = self.variable_name()
        return "?" + name, Variable(name)

    # -- lists
    def value(self, depth: int, binding: bool = True) -> tuple[str, Node]:
        r = self.rng
        makers = [self.symbol, self.number, self.string, self.variable]
        if binding:
            makers.append(lambda: self.binding(depth))
        if depth > 0:
            makers += [
                lambda: self.form(depth - 1),
                lambda: self.form(depth - 1),
                lambda: self.designator(depth - 1),
                lambda: self.perform(depth - 1),
            ]
        makers.append(self.triple)
        return r.choice(makers)()

    def values(self, depth: int) -> tuple[str, tuple[Node, ...]]:
        texts, nodes = [], []
        for _ in range(self.rng.randint(0, self.width)):
            text, node = self.value(depth)
            texts.append(text)
            nodes.append(node)
        return "".join(self.sep() + t for t in texts), tuple(nodes)

    def binding(self, depth: int) -> tuple[str, Node]:
        var_text, var = self.variable()
        value_text, value = self.value(depth, binding=False)
        text = var_text + self.sep(False) + "=" + self.sep(False) + value_text
        return text, Binding(var, value)

    def form(self, depth: int) -> tuple[str, Node]:
        head = "and" if self.rng.random() < 0.2 else self.symbol_text(RESERVED_HEADS)
        inner, args = self.values(depth)
        return "(" + self.sep(False) + head + inner + self.sep(False) + ")", Form(head, args)

    def properties(self, depth: int) -> tuple[str, tuple[Property, ...]]:
        texts, props = [], []
        for _ in range(self.rng.randint(0, self.width)):
            key = self.symbol_text(RESERVED_HEADS)
            inner, values = self.values(depth)
            texts.append(self.sep(False) + "(" + self.sep(False) + key + inner + self.sep(False))
            texts[-1] += ")"
            props.append(Property(key, values))
        return "".join(texts), tuple(props)

    def designator(self, depth: int, kind: str | None = None) -> tuple[str, Node]:
        quantifier = self.rng.choice(QUANTIFIERS)
        kind = kind or self.kind_text()
        inner, props = self.properties(depth)
        head = "(" + self.sep(False) + quantifier + self.sep() + kind
        return head + inner + self.sep(False) + ")", Designator(quantifier, kind, props)

    def perform(self, depth: int) -> tuple[str, Node]:
        action_text, action = self.designator(depth, "action")
        text = "(" + self.sep(False) + "perform" + self.sep(False) + action_text
        return text + self.sep(False) + ")", Perform(action)

    def triple(self) -> tuple[str, Node]:
        r = self.rng
        count = r.randint(1, 3)
        texts, values = [], []
        for index in range(count):
            text, value = self.string_text(r.choice("'\""), first_letter=index == 0)
            texts.append(text)
            values.append(value)
        body = (self.sep(False) + "," + self.sep(False)).join(texts)
        if r.random() < (0.5 if count == 1 else 0.3):  # ('lift',) and ('a', 'b',)
            body += self.sep(False) + ","
        tool = values[1] if count > 1 and values[1] else None
        obj = values[2] if count > 2 and values[2] else None
        return "(" + self.sep(False) + body + self.sep(False) + ")", Triple(values[0], tool, obj)

    def instruction(self) -> tuple[str, Node]:
        r = self.rng
        kind = r.randrange(3)
        if kind == 0:
            return self.perform(self.depth)
        if kind == 1:
            return self.designator(self.depth, "action")
        return self.triple()

    # -- whole texts
    def bare(self) -> tuple[str, Plan, list[str]]:
        """Bare instructions: the text, its plan, and each instruction's exact source."""
        texts, items = [], []
        for _ in range(self.rng.randint(1, 3)):
            text, node = self.instruction()
            texts.append(text)
            items.append(NamedInstruction(node))
        source = self.sep(False) + "".join(t + self.sep(False) for t in texts)
        step = Step("main", tuple(items))
        return source, Plan("main", (step,)), texts

    def plan(self) -> tuple[str, Plan]:
        """A ``(plan ...)`` form with context, named constraints, steps and priorities."""
        r = self.rng
        names = _distinct(lambda: self.symbol_text(RESERVED_HEADS), r.randint(0, 4))
        constraints = {}
        clauses = []
        for name in names:
            text, node = self.instruction()
            constraints[name] = node
            text = f"({self.sep(False)}constraint{self.sep()}{name}{self.sep()}{text})"
            clauses.append((text, []))
        keys = _distinct(lambda: self.symbol_text(RESERVED_HEADS), r.randint(0, 3))
        start = 0
        while start < len(keys):
            stop = r.randint(start + 1, len(keys))
            entries, pairs = [], []
            for key in keys[start:stop]:
                kind = r.randrange(3)
                if kind == 0:
                    text, node = self.symbol()
                    value = node.name
                elif kind == 1:
                    text, node = self.string()
                    value = node.value
                else:
                    text, node = self.number()
                    value = str(node.value)
                entries.append(f"({key}{self.sep()}{text})")
                pairs.append((key, value))
            clauses.append(("(context" + "".join(self.sep() + e for e in entries) + ")", pairs))
            start = stop
        steps = []
        step_clauses = []
        for step_name in _distinct(lambda: self.symbol_text(RESERVED_HEADS), r.randint(1, 3)):
            member_texts, members = self._members(names, constraints)
            step_clauses.append((f"(step{self.sep()}{step_name}{member_texts})", []))
            steps.append(Step(step_name, tuple(members)))
        # clauses in any order, except that steps keep theirs (it is the execution order)
        r.shuffle(clauses)
        ordered = []
        while clauses or step_clauses:
            pool = clauses if clauses and (not step_clauses or r.random() < 0.5) else step_clauses
            ordered.append(pool.pop(0))
        plan_name = self.symbol_text()
        body = "".join(self.sep() + clause for clause, _ in ordered)
        context = tuple(pair for _, pairs in ordered for pair in pairs)
        head = f"({self.sep(False)}plan{self.sep()}{plan_name}"
        text = f"{self.sep(False)}{head}{body}){self.sep(False)}"
        return text, Plan(plan_name, tuple(steps), context)

    def _members(
        self, names: list[str], constraints: dict[str, Node]
    ) -> tuple[str, list[NamedInstruction]]:
        r = self.rng
        unused = list(names)
        r.shuffle(unused)
        texts: list[str] = []
        members: list[NamedInstruction] = []

        def one(priority: int) -> str:
            if unused and r.random() < 0.6:
                name = unused.pop()
                members.append(NamedInstruction(constraints[name], name, priority))
                return name
            text, node = self.instruction()
            members.append(NamedInstruction(node, None, priority))
            return text

        for _ in range(r.randint(1, 4)):
            if r.random() < 0.3:
                level = r.randint(0, 3)
                inner = "".join(self.sep() + one(level) for _ in range(r.randint(1, 3)))
                texts.append(f"(priority{self.sep()}{level}{inner})")
            else:
                texts.append(one(0))
        return "".join(self.sep() + t for t in texts), members


def _distinct(make, count: int) -> list[str]:
    out: list[str] = []
    for _ in range(count * 4):
        if len(out) == count:
            break
        name = make()
        if name not in out:
            out.append(name)
    return out


# -- invalid texts -----------------------------------------------------------------------------
_TOKEN = re.compile(r"\s+|\(|\)|\"(?:[^\"\\]|\\.)*\"?|'(?:[^'\\]|\\.)*'?|;[^\n]*|[^\s()\"';]+")


def mutate(rng: random.Random, text: str) -> str:
    """``text`` with one to three random edits to its characters or tokens."""
    for _ in range(rng.randint(1, 3)):
        n = len(text)
        op = rng.randrange(10)
        i = rng.randint(0, n)
        if op == 0 and n:  # delete a character or a short slice
            text = text[:i] + text[i + rng.randint(1, 4) :]
        elif op == 1:  # insert a character
            text = text[:i] + rng.choice(INSERTS) + text[i:]
        elif op == 2 and n:  # duplicate a slice
            j = min(n, i + rng.randint(1, 20))
            text = text[:j] + text[i:j] + text[j:]
        elif op == 3 and n >= 2:  # swap two characters
            a, b = sorted(rng.sample(range(n), 2))
            text = text[:a] + text[b] + text[a + 1 : b] + text[a] + text[b + 1 :]
        elif op == 4:  # truncate
            text = text[:i]
        elif op == 5 and n:  # replace a character
            i = min(i, n - 1)
            text = text[:i] + rng.choice(INSERTS) + text[i + 1 :]
        else:  # token edits: delete, duplicate, swap, insert
            tokens = _TOKEN.findall(text)
            if not tokens:
                text = rng.choice(TOKENS)
                continue
            k = rng.randrange(len(tokens))
            edit = rng.randrange(4)
            if edit == 0:
                del tokens[k]
            elif edit == 1:
                tokens.insert(k, tokens[k])
            elif edit == 2:
                m = rng.randrange(len(tokens))
                tokens[k], tokens[m] = tokens[m], tokens[k]
            else:
                tokens.insert(k, rng.choice(TOKENS) + rng.choice((" ", "")))
            text = "".join(tokens)
    return text


def extreme(rng: random.Random, base: str) -> str:
    """A text at the edges: deep nesting, huge atoms, odd characters (``base`` is valid)."""
    kind = rng.randrange(14)
    depth = rng.choice((63, 64, 65, 100, 1000, rng.randint(65, 10_000), 10_000))
    if kind == 0:
        return "(" * depth + ")" * depth
    if kind == 1:
        return "(perform (an action (type lift) " + "(x " * depth + ")" * depth + "))"
    if kind == 2:  # deep parentheses inside a string and a comment do not count
        return '(perform (an action (type lift) (note "' + "(" * depth + '")))\n; ' + "(" * depth
    if kind == 3:  # unbalanced: unclosed, or closing too many
        return rng.choice(("(" * depth, ")" * depth, base + ")" * rng.randint(1, 5), "(" + base))
    size = rng.choice((1_000, 50_000, 250_000, MAX_BYTES + 1))
    if kind == 4:
        return "(perform (an action (type " + "a" * size + ")))"
    if kind == 5:
        return '(perform (an action (note "' + "s" * size + '")))'
    if kind == 6:  # very long numbers: integers and decimals
        digits = rng.choice((20, 308, 309, 400, 4300, 4301, 5000, 100_000))
        number = rng.choice(("", "-", "+")) + "9" * digits + rng.choice(("", ".5", "e3", "e-999"))
        return f"(perform (an action (type lift) (height {number})))"
    if kind == 7:
        return "(perform (an action (type lift) (at ?" + "v" * size + ")))"
    if kind == 8:  # NUL characters
        return _insert_everywhere(rng, base, "\x00")
    if kind == 9:  # lone surrogates
        return _insert_everywhere(rng, base, rng.choice(("\ud800", "\udfff", "\udc80")))
    if kind == 10:  # line ends and tabs
        return rng.choice(
            (base.replace("\n", "\r\n"), base.replace("\n", "\r"), base.replace(" ", "\t"))
        )
    if kind == 11:
        return "\ufeff" + base
    if kind == 12:  # random code points, surrogates and controls included
        return "".join(chr(rng.randrange(0x110000)) for _ in range(rng.randint(0, 60)))
    return rng.choice(TOKENS) * rng.randint(1, 3000)


def _insert_everywhere(rng: random.Random, text: str, char: str) -> str:
    out = list(text)
    for _ in range(rng.randint(1, 4)):
        out.insert(rng.randint(0, len(out)), char)
    return "".join(out)


def random_bytes(rng: random.Random, base: str) -> bytes:
    """Random bytes, or the UTF-8 of ``base`` with bytes flipped, inserted or truncated."""
    kind = rng.randrange(4)
    if kind == 0:
        return bytes(rng.randrange(256) for _ in range(rng.randint(0, 200)))
    data = bytearray(base.encode("utf-8", "surrogatepass"))
    if kind == 1:
        return b"\xef\xbb\xbf" + bytes(data)  # a BOM: parse_file reads it as UTF-8-sig
    for _ in range(rng.randint(1, 4)):
        i = rng.randint(0, len(data))
        if kind == 2 or not data:
            data[i:i] = bytes(
                [rng.choice((0x80, 0xC0, 0xED, 0xF8, 0xFF, 0x00, rng.randrange(256)))]
            )
        else:
            data = data[:i]
    return bytes(data)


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
            gen.variables.clear()
            if family == "valid":
                text, outcome = check_valid(rng, gen)
            else:
                base = gen.bare()[0] if rng.random() < 0.7 else gen.plan()[0]
                if family == "mutated":
                    text = mutate(rng, base)
                    outcome = read(text)
                elif family == "extreme":
                    text = extreme(rng, base)
                    outcome = read(text)
                else:
                    data = random_bytes(rng, base)
                    text = data.decode("latin-1")
                    outcome = read_bytes(data, path)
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
    log(f"{'time per input: p99 [ms]':36} {1000 * p99:8.3f}")
    log(f"{'time per input: max [ms]':36} {1000 * summary['max_s']:8.1f}  ({slowest[1]})")
    return summary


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
