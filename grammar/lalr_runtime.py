"""The designator parser's LALR runtime: lark-cython, Lark's parser and lexer compiled.

``Lark(..., _plugins=PLUGINS)`` reads the same grammar file and builds the same LALR table as
pure-Python Lark; lark-cython runs the parse loop and the basic lexer (one alternation of the
grammar's terminals, in Lark's order) in C. Its tokens are ``lark_cython.Token`` (not a ``str``
subclass: the text is ``token.value``). The transformer's callbacks still run in Python while the
parser reduces.

What differs from Lark is confined to errors: a lark-cython error carries its parser state, but
its interactive parser cannot be stepped, and its basic lexer reports every terminal as allowed;
``_lark_errors`` works both out from that state with Lark's own code, so messages, positions
and expected sets are those of pure-Python Lark with its contextual lexer.
"""

from __future__ import annotations

from lark_cython import Token, plugins

__all__ = ["PLUGINS", "Token"]

_BasicLexer = plugins["BasicLexer"]


class CountingLexer(_BasicLexer):
    """lark-cython's basic lexer, counting the texts it is given (``texts``), for tests that
    count passes (each text is read once); not atomic across threads, so exact only for
    requests one at a time."""

    def __init__(self, conf) -> None:
        super().__init__(conf)
        self.texts = 0

    def make_lexer_state(self, text: str):
        """A new lexing state for ``text`` (once per parse)."""
        self.texts += 1
        return super().make_lexer_state(text)


#: The plugins that make ``Lark`` run on lark-cython, with the counting lexer.
PLUGINS = {**plugins, "BasicLexer": CountingLexer}
