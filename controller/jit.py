"""The compiler of the control cycle's kernels: numba's ``njit``, cached on disk.

Every per-cycle kernel of the controller is a plain Python function decorated with
:func:`kernel`: numba compiles it to machine code on its first call (a few seconds per kernel;
``cache=True`` keeps the machine code in the module's ``__pycache__``, or in
``NUMBA_CACHE_DIR`` where that is set, so that later processes load it in milliseconds).
The reference path and the fast path call the same compiled kernels (one copy of every
equation). :func:`~.warm.warm_up` compiles (or loads) them all once, e.g. when a service
starts, so that no control cycle pays for the compiler.
"""

from __future__ import annotations

from collections.abc import Callable

import numba

#: Every kernel made by :func:`kernel`.
_KERNELS: list[Callable] = []


def kernel(function: Callable) -> Callable:
    """``function`` compiled by ``numba.njit`` (no Python objects inside; cached on disk;
    IEEE semantics kept: no fast-math, so results equal numpy's up to the LAPACK routine)."""
    compiled = numba.njit(cache=True, nogil=True)(function)
    _KERNELS.append(compiled)
    return compiled


def signature_count() -> int:
    """How many (kernel, argument types) pairs have been compiled or loaded so far."""
    return sum(len(k.signatures) for k in _KERNELS)
