"""The designator parser: Lark LALR with a transformer that builds ``symbolink.core`` nodes.

The transformer runs while the parser reduces (``transformer=`` passed to Lark), so the text is
read in one pass with no intermediate tree. It decides what each list is:

* ``(a|an|the KIND (key value ...) ...)`` → :class:`Designator` whose child lists are
  :class:`Property` nodes (a list headed by a variable, ``(?target ...)``, is a property
  with a variable key);
* ``(perform (an action ...))`` or ``(perform (a motion ...))`` → :class:`Perform`;
* any other list headed by a symbol → :class:`Form` (``(and ...)``, ``(pose spatula ?loc)``);
  a list headed by anything else → :class:`DataList` (``(?x ?y 0)``, ``()``).

The words that make a designator or a perform form are read as Common Lisp reads symbols:
case-insensitively and with any package qualifier dropped, so CRAM's ``(desig:an action ...)``
and ``(exe:perform ...)`` are designators and perform forms (see :func:`bare_name`).

Problems found here are raised as :class:`Located`; the reader adds the source and line text.
"""

from __future__ import annotations

import functools
import math
import re
import sys
from importlib import resources

from lark import Lark, Transformer
from symbolink.core.designator import (
    Binding,
    DataList,
    Designator,
    Form,
    Node,
    Number,
    Perform,
    Property,
    Span,
    String,
    Symbol,
    Triple,
    Variable,
)

from ._lark_errors import TerminalNames
from .errors import Located
from .lalr_runtime import PLUGINS, Token, compile_tables

#: Words that open a designator: ``(an action ...)``, ``(the object ...)``.
QUANTIFIERS = frozenset({"a", "an", "the"})
#: Designator kinds ``(perform ...)`` takes.
PERFORMABLE = ("action", "motion")


def bare_name(name: str) -> str:
    """A symbol as Common Lisp compares it, without package or keyword marker, lower case:
    ``desig:an`` → ``an``, ``cram-designators::the`` → ``the``, ``:type`` → ``type``,
    ``TYPE`` → ``type``. Variables (``?x``) keep their question mark."""
    return name.rpartition(":")[2].lower()


#: Escapes a quoted string may contain, and what they stand for.
ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'"}
_ESCAPE = re.compile(r"\\(.)", re.S)
#: Common Lisp's exponent markers (``1.0d0`` double, ``0.5f0`` single ...) read as ``e``.
_LISP_EXPONENTS = str.maketrans("EdDfFsSlL", "eeeeeeeee")

#: Human names of the pattern terminals, for "expected one of: ..." messages.
TERMINAL_NAMES = {
    "SYMBOL": ("SYMBOL",),
    "STRING": ("STRING",),
    "NUMBER": ("NUMBER",),
    "VARIABLE": ("VARIABLE",),
}
TERMINAL_ORDER = ("SYMBOL", "STRING", "NUMBER", "VARIABLE", "'('", "')'", "','", "'='")


def _span(first: Token, last: Token) -> Span:
    """From the first character of ``first`` to the last character of ``last``."""
    return Span(first.line, first.column, last.end_line, last.end_column - 1)


def _token_span(token: Token) -> Span:
    return Span(token.line, token.column, token.end_line, token.end_column - 1)


def describe(node: object) -> str:
    """A short human description of a node or token for messages."""
    if isinstance(node, Token):
        return f"{node.type.lower()} {str(node)!r}"
    if isinstance(node, Designator):
        return f"designator ({node.quantifier} {node.kind} ...)"
    if isinstance(node, Perform):
        return "(perform ...)"
    if isinstance(node, Form):
        return f"list ({node.head} ...)"
    if isinstance(node, DataList):
        return "the empty list ()" if not node.items else f"list ({describe(node.items[0])} ...)"
    if isinstance(node, Triple):
        return f"triple ({node.action!r}, ...)"
    if isinstance(node, Binding):
        return f"binding ?{node.variable.name} = ..."
    if isinstance(node, Symbol):
        return f"symbol {node.name!r}"
    if isinstance(node, Variable):
        return f"variable ?{node.name}"
    if isinstance(node, String):
        return f"string {node.value!r}"
    if isinstance(node, Number):
        return f"number {node.value}"
    return type(node).__name__.lower()


def _unescape(token: Token) -> str:
    body = token.value[1:-1]
    if "\\" not in body:
        return body

    def replace(match: re.Match[str]) -> str:
        char = match.group(1)
        if char in ESCAPES:
            return ESCAPES[char]
        line = token.line + body.count("\n", 0, match.start())
        if line == token.line:
            column = token.column + 1 + match.start()
        else:
            column = match.start() - body.rfind("\n", 0, match.start())
        raise Located(
            f"unknown escape '\\{char}' in a string; valid escapes: \\n \\t \\r \\\\ \\\" \\'",
            line,
            column,
        )

    return _ESCAPE.sub(replace, body)


def _number(token: Token) -> Number:
    """A NUMBER token as an exact int or a float; beyond the float range a located error.

    An integer literal is checked by its digit count before ``int()`` runs, so a
    100,000-digit literal neither hits Python's int-string limit nor converts slowly.
    """
    text = token.value.translate(_LISP_EXPONENTS)
    if any(c in text for c in ".e"):
        value: float = float(text)  # no length limit; overflows to inf instead of raising
        too_large = not math.isfinite(value)
    else:
        too_large = len(text.lstrip("+-")) > 309
        value = 0 if too_large else int(text)
        too_large = too_large or abs(value) > sys.float_info.max
    if too_large:
        shown = text if len(text) <= 24 else f"{text[:20]}... ({len(text)} characters)"
        raise Located(
            f"number {shown} is too large (the largest is about 1.8e308)", token.line, token.column
        )
    return Number(value, _token_span(token))


def atom(item: Token | Node) -> Node:
    """Turn a SYMBOL/NUMBER/STRING/VARIABLE token into its node; nodes pass through."""
    if type(item) is not Token:
        return item
    kind = item.type
    if kind == "SYMBOL":
        return Symbol(item.value, Span(item.line, item.column, item.end_line, item.end_column - 1))
    if kind == "STRING":
        return String(_unescape(item), _token_span(item))
    if kind == "NUMBER":
        return _number(item)
    return Variable(item.value[1:], _token_span(item))


class _Build(Transformer):
    """Callbacks for the LALR parser: each returns a core node (or the list of top items)."""

    def start(self, items: list[Node]) -> list[Node]:
        return items

    def items(self, children: list) -> list:
        """The values of one list so far: ``[value]``, then ``[values, value]`` per value."""
        if len(children) == 1:
            return children  # a new list of the parser's, this callback's to keep
        values = children[0]
        values.append(children[1])
        return values

    def sexp(self, children: list) -> Node:
        head: Token = children[1]
        first, last = children[0], children[-1]
        span = Span(first.line, first.column, last.end_line, last.end_column - 1)
        items = children[2] if len(children) == 4 else []
        name = head.value
        word = bare_name(name)
        if word in QUANTIFIERS:
            return _designator(word, head, items, span)
        if word == "perform":
            return _perform(head, items, span)
        return Form(name, tuple([atom(i) if type(i) is Token else i for i in items]), span)

    def data_list(self, children: list) -> DataList:
        first, last = children[0], children[-1]
        span = Span(first.line, first.column, last.end_line, last.end_column - 1)
        values = children[1:-1]  # [], [head] or [head, items]
        if len(values) == 2:
            values = [values[0], *values[1]]
        return DataList(tuple([atom(i) if type(i) is Token else i for i in values]), span)

    def binding(self, children: list) -> Binding:
        token: Token = children[0]
        value = atom(children[1])
        end = value.span
        span = Span(token.line, token.column, end.end_line, end.end_column)
        return Binding(Variable(token.value[1:], _token_span(token)), value, span)

    def triple(self, children: list[Token]) -> Triple:
        strings = children[1:-1]
        if len(strings) > 3:
            extra = strings[3]
            raise Located(
                f"a triple has at most three strings (action, tool, object); found {len(strings)}",
                extra.line,
                extra.column,
            )
        values = [_unescape(token) for token in strings]
        if not values[0].strip():
            raise Located(
                "the action of a triple is empty; expected e.g. ('move under', 'spatula')",
                strings[0].line,
                strings[0].column,
            )
        tool = values[1] if len(values) > 1 and values[1] else None
        obj = values[2] if len(values) > 2 and values[2] else None
        return Triple(values[0], tool, obj, _span(children[0], children[-1]))


def _designator(quantifier: str, head: Token, items: list, span: Span) -> Designator:
    if not items or not isinstance(items[0], Token) or items[0].type != "SYMBOL":
        raise Located(
            f"({quantifier} ...) is a designator and needs its kind next, "
            "e.g. (an action ...), (an object ...), (a location ...)",
            head.line,
            head.column,
            ("SYMBOL",),
        )
    properties = []
    for item in items[1:]:
        if type(item) is Form:
            properties.append(Property(item.head, item.args, item.span))
            continue
        if type(item) is DataList and item.items and type(item.items[0]) is Variable:
            key = item.items[0]
            properties.append(Property(f"?{key.name}", item.items[1:], item.span))
            continue
        line, column = (
            (item.line, item.column)
            if isinstance(item, Token)
            else (item.span.line, item.span.column)
        )
        raise Located(
            f"inside ({quantifier} {items[0]} ...) every entry is a property such as "
            f"(type push); found {describe(item)}",
            line,
            column,
            ("'('",),
        )
    return Designator(quantifier, bare_name(items[0].value), tuple(properties), span)


def _perform(head: Token, items: list, span: Span) -> Perform:
    if len(items) == 1 and isinstance(items[0], Designator) and items[0].kind in PERFORMABLE:
        return Perform(items[0], span)
    found = "nothing" if not items else ", ".join(describe(item) for item in items[:3])
    raise Located(
        "(perform ...) takes exactly one action designator or motion designator, "
        f"(perform (an action ...)); found {found}",
        head.line,
        head.column,
    )


@functools.cache
def parser() -> tuple[Lark, TerminalNames]:
    """The LALR parser with the transformer built in, and its terminals' human names.

    Built on first use and kept for the process (it is stateless, so threads may share it).
    """
    grammar = resources.files(__package__).joinpath("designator.lark").read_text("utf-8")
    lark = Lark(
        grammar,
        parser="lalr",
        lexer="basic",  # the grammar's terminals, one alternation (lalr_runtime.py)
        _plugins=PLUGINS,  # lark-cython: the LALR loop and the lexer compiled
        propagate_positions=False,
        transformer=_Build(),
        maybe_placeholders=False,
    )
    compile_tables(lark)
    return lark, TerminalNames(lark, TERMINAL_NAMES, TERMINAL_ORDER)
