"""The designator parser's LALR runtime: lark-cython's compiled loop fed by the one-pass lexer.

``Lark(..., _plugins=PLUGINS)`` reads the same grammar file and builds the same LALR table as
pure-Python Lark; lark-cython runs the parse loop in C, and :mod:`.one_pass_lexer` reads the text
(the grammar's terminals, one alternation in Lark's order) in one pass before it. Tokens are
``lark_cython.Token`` (not a ``str`` subclass: the text is ``token.value``). The transformer's
callbacks still run in Python while the parser reduces. :func:`compile_tables` rekeys the table
and callbacks so that the loop's lookups stay in C (Lark's ``Rule`` and ``Token`` keys compare
and hash in Python).

What differs from Lark is confined to errors: a lark-cython error carries its parser state, but
its interactive parser cannot be stepped, and the basic lexer reports every terminal as allowed;
``_lark_errors`` works both out from that state with Lark's own code, so messages, positions
and expected sets are those of pure-Python Lark with its contextual lexer.
"""

from __future__ import annotations

import copy
from typing import Any

from lark import Lark
from lark.parsers.lalr_analysis import Shift
from lark_cython import Token, plugins
from lark_cython.lark_cython import _Parser

from .one_pass_lexer import OnePassLexer, TokenThread

__all__ = ["PLUGINS", "Token", "compile_tables", "parse"]


class _Origin:
    """A rule's left-hand side as the parse loop reads it: ``name``, a plain ``str``."""

    __slots__ = ("name",)

    def __init__(self, name: str) -> None:
        self.name = name


class _Reduction:
    """A grammar rule as the parse loop reads it (``origin.name``, ``expansion``, ``rule``:
    Lark's own). Hashed and compared by identity, in C: Lark's ``Rule`` hashes and compares
    in Python (``Rule.__eq__`` → ``Symbol.__eq__``), and its ``origin.name`` is a Lark
    ``Token``, whose ``__eq__`` is Python too, so each reduction of lark-cython's loop called
    back into Python three times (about 60 calls per 30-token designator)."""

    __slots__ = ("expansion", "origin", "rule")

    def __init__(self, rule: Any) -> None:
        self.rule = rule
        self.origin = _Origin(str.__str__(rule.origin.name))
        self.expansion = tuple(rule.expansion)


def compile_tables(lark: Lark) -> None:
    """Give ``lark``'s lark-cython parser the same LALR table and callbacks keyed by plain
    strings and :class:`_Reduction` objects (identity hashing) instead of Lark's ``Rule`` and
    ``Token`` objects; states, actions and callbacks are unchanged, so it parses the same
    texts to the same results and raises the same errors in the same states."""
    frontend = lark.parser
    table = frontend.parser._parse_table
    reductions: dict[Any, _Reduction] = {}
    states = {
        state: {
            str.__str__(symbol): (
                action,
                arg if action is Shift else reductions.setdefault(arg, _Reduction(arg)),
            )
            for symbol, (action, arg) in actions.items()
        }
        for state, actions in table.states.items()
    }
    fast = copy.copy(table)
    fast.states = states
    callbacks = {
        reductions.get(key, key) if not isinstance(key, str) else key: callback
        for key, callback in frontend.parser_conf.callbacks.items()
    }
    frontend.parser._parse_table = fast
    frontend.parser.parser = _Parser(fast, callbacks)


def parse(lark: Lark, text: str) -> Any:
    """``lark.parse(text)`` of a parser built with :data:`PLUGINS` (one start rule), without
    Lark's frontend around it (its start-rule check, plugin look-ups and wrapper calls): the
    one-pass lexer's tokens into lark-cython's loop, with the same table, callbacks and
    errors."""
    frontend = lark.parser
    (start,) = lark.options.start
    return frontend.parser.parser.parse(TokenThread.from_text(frontend.lexer, text), start)


#: The plugins that make ``Lark`` run on lark-cython's LALR loop, fed by the one-pass lexer.
PLUGINS = {**plugins, "BasicLexer": OnePassLexer, "LexerThread": TokenThread}
