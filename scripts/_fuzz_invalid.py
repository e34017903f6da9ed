"""Invalid inputs for the grammar fuzzer: mutated valid texts, extreme texts, random bytes.

Each function takes the run's :class:`random.Random` and a valid text to start from
(``scripts/fuzz_grammar.py``).
"""

from __future__ import annotations

import random
import re

from _fuzz_atoms import INSERTS, TOKENS
from symbolink.grammar import MAX_BYTES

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
