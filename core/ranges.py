"""Closed intervals on one virtual-linkage axis, with unbounded ends."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ConstraintError

INF = math.inf


def wire_number(value: float) -> float:
    """``value`` rounded to 1e-12 of its unit for the wire, so interval arithmetic's float noise
    (``-0.006500000000000001``) does not reach an answer."""
    return round(value, 12)


@dataclass(frozen=True, slots=True)
class Range:
    """A closed interval ``[lo, hi]`` in the axis' unit ([m], [rad] or [N]).

    ``lo = -inf`` or ``hi = +inf`` means unbounded; on the wire an unbounded end is ``null``.
    An empty range (``lo > hi``) can only come out of :meth:`intersect`.
    """

    lo: float = -INF
    hi: float = INF

    def __post_init__(self) -> None:
        if math.isnan(self.lo) or math.isnan(self.hi):
            raise ConstraintError(f"range [{self.lo}, {self.hi}] has a NaN bound")

    @classmethod
    def around(cls, centre: float, tolerance: float) -> Range:
        """``[centre - tolerance, centre + tolerance]``; ``tolerance`` >= 0 in the axis' unit."""
        if tolerance < 0:
            raise ConstraintError(f"tolerance must be >= 0, got {tolerance}")
        return cls(centre - tolerance, centre + tolerance)

    @property
    def is_empty(self) -> bool:
        return self.lo > self.hi

    @property
    def is_unbounded(self) -> bool:
        """True when neither end is bounded (the axis is free)."""
        return self.lo == -INF and self.hi == INF

    def intersect(self, other: Range) -> Range:
        """The common part; may be empty (check :attr:`is_empty`)."""
        return Range(max(self.lo, other.lo), min(self.hi, other.hi))

    def contains(self, value: float, slack: float = 0.0) -> bool:
        """Whether ``value`` lies in ``[lo - slack, hi + slack]``."""
        return self.lo - slack <= value <= self.hi + slack

    def distance_to(self, value: float) -> float:
        """How far ``value`` lies outside the range (0 inside)."""
        if value < self.lo:
            return self.lo - value
        if value > self.hi:
            return value - self.hi
        return 0.0

    @classmethod
    def from_wire(cls, pair: list[float | None] | tuple[float | None, float | None]) -> Range:
        lo, hi = pair
        return cls(-INF if lo is None else float(lo), INF if hi is None else float(hi))

    def __str__(self) -> str:
        lo = "-inf" if self.lo == -INF else f"{self.lo:.4g}"
        hi = "+inf" if self.hi == INF else f"{self.hi:.4g}"
        return f"[{lo}, {hi}]"


FREE = Range()
