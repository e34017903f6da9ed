"""A cheaper ``__init__`` for frozen, slotted dataclasses built on hot paths.

A frozen dataclass's generated ``__init__`` sets each field by ``object.__setattr__(self,
name, value)``, a builtin looked up and called by name per field: a four-field ``Span``
costs about 0.7 µs to build, against 0.2 µs for the same class unfrozen (one parse of the
service's benchmark designator builds about 40 nodes and spans). :func:`quick_init`
replaces that ``__init__`` with one that sets the same fields, in the same order, with the
same parameters and defaults (keyword-only ones too), through the slots' own descriptors
(``member_descriptor.__set__``, C): about 0.4 µs for ``Span``. The class stays the frozen
dataclass it was (assignment after construction still raises ``FrozenInstanceError``;
``__eq__``, ``__hash__``, ``__repr__``, ``fields()`` and ``replace()`` are the dataclass's).
"""

from __future__ import annotations

import dataclasses
import inspect
from typing import TypeVar

C = TypeVar("C", bound=type)


def quick_init(cls: C) -> C:
    """Give the frozen, slotted dataclass ``cls`` the descriptor-setting ``__init__``; refuse
    a class it does not fit (not frozen, no slots, a ``__post_init__``, a default factory
    or an ``InitVar``), whose generated ``__init__`` does more than set its fields."""
    params = getattr(cls, "__dataclass_params__", None)
    fields = dataclasses.fields(cls) if params is not None else ()
    if (
        params is None
        or not params.frozen
        or "__slots__" not in cls.__dict__
        or hasattr(cls, "__post_init__")
        or any(f.default_factory is not dataclasses.MISSING or not f.init for f in fields)
        or list(inspect.signature(cls.__init__).parameters)[1:] != [f.name for f in fields]
    ):
        raise TypeError(f"quick_init takes a frozen, slotted plain dataclass, not {cls!r}")
    names = [f.name for f in fields]
    space = {f"_set_{n}": cls.__dict__[n].__set__ for n in names}
    space |= {f"_default_{f.name}": f.default for f in fields}

    def param(f: dataclasses.Field) -> str:
        return f.name if f.default is dataclasses.MISSING else f"{f.name}=_default_{f.name}"

    positional = [param(f) for f in fields if not f.kw_only]
    keywords = [param(f) for f in fields if f.kw_only]
    signature = ", ".join(["self", *positional, *(["*", *keywords] if keywords else [])])
    body = "".join(f"    _set_{n}(self, {n})\n" for n in names) or "    pass\n"
    exec(f"def __init__({signature}):\n{body}", space)  # as dataclasses builds its own
    init = space["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__module__ = cls.__module__
    cls.__init__ = init
    return cls
