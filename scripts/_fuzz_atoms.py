"""The grammar fuzzer's alphabets, and the generator of its atoms and layout.

:class:`AtomGenerator` builds valid symbols, numbers, strings (with escapes), variables and the
whitespace and comments between tokens, each with the AST node it must read as;
:class:`~_fuzz_valid.Generator` builds whole designators and plans from them
(``scripts/fuzz_grammar.py``).
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from symbolink.core.designator import (
    Node,
    Number,
    String,
    Symbol,
    Variable,
)
from symbolink.grammar import bare_name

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


@dataclass
class AtomGenerator:
    """Builds valid atoms and layout together with their expected AST nodes.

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
