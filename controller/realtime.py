"""What a real-time control loop does to the interpreter: no cyclic garbage collection inside.

CPython's cyclic collector runs when allocations pass a threshold, at a moment the loop does not
choose, and a full collection takes milliseconds — longer than a control cycle (5 ms at 200 Hz)
would allow. The control loop's own objects are not cyclic (numpy arrays, floats, tuples), so
reference counting frees them at once and pausing the collector for a step costs no memory that
the step makes; the collector runs again, as configured before, once the loop is left.
"""

from __future__ import annotations

import functools
import gc
from collections.abc import Callable
from typing import ParamSpec, TypeVar

_P = ParamSpec("_P")
_R = TypeVar("_R")


def without_cyclic_gc(function: Callable[_P, _R]) -> Callable[_P, _R]:
    """``function`` run with the cyclic garbage collector disabled, and the collector's state
    (enabled or not) restored afterwards, also when ``function`` raises."""

    @functools.wraps(function)
    def paused(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        enabled = gc.isenabled()
        gc.disable()
        try:
            return function(*args, **kwargs)
        finally:
            if enabled:
                gc.enable()

    return paused
