"""The root error type. Every layer raises a subclass that carries its data."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class SymbolinkError(Exception):
    """Root of every error symbolink raises on purpose.

    ``message`` is the human sentence; ``details`` is a JSON-able dict for the service's
    problem documents and the CLI's ``--json``.
    """

    title = "symbolink error"

    def __init__(self, message: str, **details: object) -> None:
        super().__init__(message)
        self.message = message
        self.details = details


class UnknownNameError(SymbolinkError):
    """A lookup missed: says what was asked, of which kind, and lists the valid options."""

    title = "unknown name"

    def __init__(self, kind: str, name: str, known: Iterable[str]) -> None:
        known_sorted = sorted(set(known))
        close = difflib.get_close_matches(name, known_sorted, n=3, cutoff=0.6)
        hint = f"did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        listing = ", ".join(repr(k) for k in known_sorted[:40])
        more = f" (+{len(known_sorted) - 40} more)" if len(known_sorted) > 40 else ""
        message = (
            f"unknown {kind} {name!r}; " + (hint + " " if hint else "") + f"known: {listing}{more}"
        )
        super().__init__(message, kind=kind, name=name, known=known_sorted, suggestions=close)
        self.kind = kind
        self.name = name
        self.known = tuple(known_sorted)
        self.suggestions = tuple(close)


class ConstraintError(SymbolinkError):
    """A constraint was built with values that cannot describe a linkage constraint."""

    title = "invalid constraint"


def find_named(items: Iterable, name: str, kind: str):
    """The first of ``items`` whose ``.name`` is ``name``; else :class:`UnknownNameError`
    naming ``kind`` and listing the names there are."""
    items = tuple(items)
    for item in items:
        if item.name == name:
            return item
    raise UnknownNameError(kind, name, [item.name for item in items])
