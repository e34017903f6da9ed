"""A recursive-descent reader of ``designator.lark`` for text that parses: Lark's LALR parser
spends about 5 µs of Python per token (a table lookup, a state stack and a tree-builder call per
shift and reduce; 60 % of reading the paper's designator after the lexer was made fast).

:func:`read_items` walks the same tokens (the grammar's own lexer, :mod:`.fast_lexer`) through
the same rules and hands each list to the same transformer callbacks (``designator._Build``)
with the same children, so it builds the very nodes the LALR parser builds. It only knows the
way text *succeeds*: on anything else — a token a rule does not take, an unclosed list, a
character no terminal matches, a problem a callback raises (:class:`Located`) — it returns
None and the caller parses with Lark, whose errors (position, expected terminals, the order
problems are found in) stay the only ones. The rules, as the grammar writes them:

* ``start: (sexp | triple)*`` — at the top only lists headed by a symbol and triples;
* ``sexp: "(" SYMBOL value* ")"``;
* ``triple: "(" STRING ("," STRING)* ","? ")"``;
* ``data_list: "(" ")" | "(" head value* ")" | "(" STRING value+ ")"`` where ``head`` is any
  value but a symbol or a string;
* ``binding: VARIABLE "=" bound``, ``bound`` any value but a binding;
* a value: SYMBOL, NUMBER, STRING, VARIABLE, a list (sexp, data_list, triple) or a binding.

Anonymous terminals (``=``, ``,``) are left out of the children, as Lark filters them.
"""

from __future__ import annotations

from typing import Any

from lark import Token
from lark.exceptions import UnexpectedCharacters

from .errors import Located

#: Terminals that are values by themselves.
_ATOMS = frozenset({"SYMBOL", "NUMBER", "STRING", "VARIABLE"})


class _NotMine(Exception):
    """The text does not parse by the happy path; Lark reads it (and says why)."""


class _Reader:
    """One text's tokens and the transformer; ``at`` is the next token's index."""

    __slots__ = ("at", "build", "tokens")

    def __init__(self, tokens: list[Token], build: Any) -> None:
        self.build = build
        self.tokens = tokens
        self.at = 0

    def top(self) -> list[Any]:
        """``start``: lists headed by a symbol (sexp) and triples, to the end."""
        tokens, items = self.tokens, []
        while self.at < len(tokens):
            if tokens[self.at].type != "LPAR":
                raise _NotMine
            second = self._peek(1)
            if second.type == "STRING":
                if self._peek(2).type not in ("COMMA", "RPAR"):
                    raise _NotMine  # a data_list: not allowed at the top
            elif second.type != "SYMBOL":
                raise _NotMine
            items.append(self.list())
        return self.build.start(items)

    def _peek(self, ahead: int) -> Token:
        index = self.at + ahead
        if index >= len(self.tokens):
            raise _NotMine  # the text ends inside a list
        return self.tokens[index]

    def value(self) -> Any:
        """A value: an atom, a list or a binding."""
        token = self._peek(0)
        kind = token.type
        if kind == "LPAR":
            return self.list()
        if kind not in _ATOMS:
            raise _NotMine
        self.at += 1
        if kind == "VARIABLE" and self.at < len(self.tokens) and self._peek(0).type == "EQUAL":
            self.at += 1
            return self.build.binding([token, self.bound()])
        return token

    def bound(self) -> Any:
        """A binding's value: any value but another binding."""
        token = self._peek(0)
        if token.type == "LPAR":
            return self.list()
        if token.type not in _ATOMS:
            raise _NotMine
        self.at += 1
        if self.at < len(self.tokens) and self._peek(0).type == "EQUAL":
            raise _NotMine  # ?a = ?b = x
        return token

    def list(self) -> Any:
        """A sexp, data_list or triple; ``tokens[at]`` is its ``(``."""
        opening, second = self._peek(0), self._peek(1)
        if second.type == "STRING" and self._peek(2).type in ("COMMA", "RPAR"):
            return self.triple()
        self.at += 1
        children = [opening]
        if second.type == "SYMBOL":
            children.append(second)
            self.at += 1
        while self._peek(0).type != "RPAR":
            children.append(self.value())
        children.append(self._peek(0))
        self.at += 1
        if second.type == "SYMBOL":
            return self.build.sexp(children)
        return self.build.data_list(children)

    def triple(self) -> Any:
        """``( STRING ("," STRING)* ","? )``; ``tokens[at]`` is its ``(``."""
        children = [self._peek(0), self._peek(1)]
        self.at += 2
        while True:
            token = self._peek(0)
            self.at += 1
            if token.type == "RPAR":
                break
            if token.type != "COMMA":
                raise _NotMine
            following = self._peek(0)
            if following.type == "STRING":
                children.append(following)
                self.at += 1
            elif following.type != "RPAR":
                raise _NotMine
        children.append(token)
        return self.build.triple(children)


def read_items(text: str, lexer: Any, build: Any) -> list[Any] | None:
    """The top items of ``text`` as the LALR parser with transformer ``build`` makes them, or
    None when the text does not parse cleanly (then only Lark says why)."""
    try:
        return _Reader(list(lexer.tokens(text)), build).top()
    except (_NotMine, Located, RecursionError, UnexpectedCharacters):
        return None
