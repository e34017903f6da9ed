"""A step's constraints, merged into one constraint per chain, and the result of a translation."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from .conflict_sweep import axis_conflicts, merge_all
from .constraints import AxisConflict, LinkageConstraint
from .designator import NO_SPAN, Span
from .errors import find_named
from .linkage import Linkage

#: Most conflicts a step lists (all are counted in ``conflict_count``).
MAX_LISTED_CONFLICTS = 100


@dataclass(frozen=True)
class ConstraintSet:
    """One step: constraints executed together; the step is complete when all hold.

    * ``constraints``: one :class:`LinkageConstraint` per symbolic constraint, unmerged (the
      controller monitors move/keep on these).
    * ``chains``: the merged constraints, one per (tool, object, linkage, priority) — what is
      executed.
    * ``conflicts``: Eq. 6 failures between constraints of the same chain and priority. A step
      with conflicts is incompatible; its conflicting chain is left unmerged (never silently
      merged) and must not be executed. At most ``MAX_LISTED_CONFLICTS`` are listed;
      ``conflict_count`` counts them all.
    """

    name: str
    constraints: tuple[LinkageConstraint, ...]
    chains: tuple[LinkageConstraint, ...]
    conflicts: tuple[AxisConflict, ...] = ()
    conflict_count: int = -1  # all conflicts, listed or not; -1: len(conflicts)

    def __post_init__(self) -> None:
        if self.conflict_count < len(self.conflicts):
            object.__setattr__(self, "conflict_count", len(self.conflicts))

    @property
    def compatible(self) -> bool:
        return not self.conflict_count

    @classmethod
    def build(
        cls,
        name: str,
        constraints: Iterable[LinkageConstraint],
        max_conflicts: int = MAX_LISTED_CONFLICTS,
    ) -> ConstraintSet:
        """Group by chain (tool, object, linkage) and priority, check Eq. 6 by an interval sweep
        per axis (O(n log n), :mod:`.conflict_sweep`), merge what is compatible. All conflicts
        are counted; at most ``max_conflicts`` are listed."""
        constraints = tuple(constraints)
        groups: dict[tuple[str, str, Linkage, int], list[LinkageConstraint]] = {}
        for c in constraints:
            groups.setdefault((c.tool, c.object, c.linkage, c.priority), []).append(c)
        chains: list[LinkageConstraint] = []
        conflicts: list[AxisConflict] = []
        count = 0
        for members in groups.values():
            group_count, group_conflicts = axis_conflicts(members, max_conflicts - len(conflicts))
            if group_count:
                count += group_count
                conflicts.extend(group_conflicts)
                chains.extend(members)
                continue
            chains.append(merge_all(members))
        chains.sort(key=lambda c: c.priority)
        return cls(name, constraints, tuple(chains), tuple(conflicts), count)


@dataclass(frozen=True, slots=True)
class Ignored:
    """An instruction that could not be completed into a constraint, and why."""

    text: str
    reason: str
    step: str | None = None
    span: Span = field(default=NO_SPAN, compare=False)


@dataclass(frozen=True)
class Translation:
    """What a plan becomes: a sequence of constraint sets and the instructions left out."""

    steps: tuple[ConstraintSet, ...]
    ignored: tuple[Ignored, ...] = ()

    @property
    def compatible(self) -> bool:
        return all(s.compatible for s in self.steps)

    def step(self, name: str) -> ConstraintSet:
        return find_named(self.steps, name, "step")
