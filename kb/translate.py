"""Symbolic constraint → :class:`LinkageConstraint` ranges, by the KB's rules and sizes.

Interval arithmetic with sizes (SPEC §3). On a linear axis with an extent (``height``/``z``:
the objects' heights, ``x``: lengths, ``y``: widths), obj1 spans ``[-e1/2, e1/2]`` and obj2
``[-e2/2, e2/2]`` around their frames, so

* ``>`` by ``o``: bottom(obj1) ≥ top(obj2) + o  →  value ≥ o + e1/2 + e2/2 − tolerance;
* ``<`` by ``o``: top(obj1) ≤ bottom(obj2) − o  →  value ≤ −(o + e1/2 + e2/2) + tolerance;
* ``=`` relates the frames' centres: ``[o − tolerance, o + tolerance]``.

Axes without an extent (``distance``, the angles): ``>`` → ``[o − tol, +inf)``, ``<`` →
``(−inf, o + tol]``, ``=`` → ``[o − tol, o + tol]``. A missing size counts as 0 (``world`` has
none). Force rules bound ``forces`` (same relations, no sizes); position stays free unless a
position rule bounds it. Every axis a rule names gets weight 1; the rest are free, weight 0.

A tool with an acting part (``actsWith``: spatula → spatula.blade) is sized by that part. A rule
with a ``referenceCondition`` applies only when the second object is (``supported``) or is not
(``free``) resting on a support, as the reasoner classified it from ``on``. A rule's
``completion_precision`` and ``control_gain`` go to its axis (the smallest precision and the
largest gain where several rules state one on the same axis).
"""

from __future__ import annotations

import dataclasses
import math

from symbolink.core import (
    INF,
    AxisRule,
    ConstraintSet,
    ConstraintSource,
    Ignored,
    Linkage,
    LinkageConstraint,
    Range,
    Relation,
    RuleKind,
    SymbolicConstraint,
    SymbolinkError,
    Translation,
)
from symbolink.core.designator import NamedInstruction, Plan

from .errors import TranslationError
from .interpret import Context, interpret
from .memo import memoised
from .snapshot import KnowledgeBase, ObjectInfo, RuleTemplate


class _AxisRanges:
    """The six axes' ranges, weights and per-axis options while an action's rules are applied.

    Plain lists (numpy's per-element access costs more than the arithmetic); arrays at the end.
    """

    def __init__(self) -> None:
        self.positions = [[-INF, INF] for _ in range(6)]  # [m] or [rad]
        self.forces = [[-INF, INF] for _ in range(6)]  # [N] or [N m]
        self.weights = [0.0] * 6
        self.hard = [0.0] * 6  # the position ranges of a (hard ...) instruction
        self.precisions = [math.nan] * 6  # completion precision [m] or [rad]; NaN = default
        self.gains = [math.nan] * 6  # K_p [1/s]; NaN = default

    def narrow(self, i: int, rule: RuleTemplate, bounds: Range, hard: bool) -> Range | None:
        """Intersect axis ``i``'s range with ``bounds``; the old range when they do not meet."""
        target = self.forces if rule.kind is RuleKind.FORCE else self.positions
        current = Range(target[i][0], target[i][1])
        merged = current.intersect(bounds)
        if merged.is_empty:
            return current
        target[i] = [merged.lo, merged.hi]
        self.weights[i] = 1.0
        if rule.kind is not RuleKind.FORCE:
            self.hard[i] = float(hard)
        if rule.completion_precision is not None:  # the strictest stated precision
            self.precisions[i] = _stated(min, self.precisions[i], rule.completion_precision)
        if rule.control_gain is not None:  # the fastest stated gain
            self.gains[i] = _stated(max, self.gains[i], rule.control_gain)
        return None

    def constraint(
        self, linkage: Linkage, tool: str, reference: str, source: ConstraintSource, priority: int
    ) -> LinkageConstraint:
        # None where nothing is stated: the defaults, without the arrays' work
        return LinkageConstraint(  # lists: LinkageConstraint makes its read-only arrays once
            linkage,
            tool,
            reference,
            self.positions,
            self.forces,
            self.weights,
            (source,),
            priority,
            self.hard if any(self.hard) else None,
            completion_precisions=None if _unstated(self.precisions) else self.precisions,
            control_gains=None if _unstated(self.gains) else self.gains,
        )


def _stated(pick, current: float, value: float) -> float:
    """``pick(current, value)`` where an option is already stated, else ``value`` (NaN =
    unstated; as numpy's ``fmin``/``fmax``)."""
    return float(value) if math.isnan(current) else float(pick(current, value))


def _unstated(values: list[float]) -> bool:
    return all(math.isnan(v) for v in values)


def translate(constraint: SymbolicConstraint, kb: KnowledgeBase) -> LinkageConstraint:
    """The ranges of one symbolic constraint on the reference (second) object's linkage.

    Raises :class:`TranslationError` when a rule's axis is not on that linkage, an offset
    needs a size an object does not have, or the action's own rules contradict each other;
    :class:`UnknownNameError` for an action or frame the KB does not know. Worked out once per
    snapshot and (action, tool, object, hard) (:mod:`.memo`); the answer carries this
    constraint as its source and its priority.
    """
    key = (constraint.action, constraint.tool, constraint.object, constraint.hard)
    known = memoised(kb, key, lambda: _translate(constraint, kb))
    source = ConstraintSource(constraint, known.sources[0].rules)
    return known.with_source(source, constraint.priority)


def _translate(constraint: SymbolicConstraint, kb: KnowledgeBase) -> LinkageConstraint:
    """:func:`translate`, worked out."""
    action = kb.action(constraint.action)
    named_tool = kb.object(constraint.tool)
    # the sizes of the part that acts (the blade of a spatula) count, under the tool's name
    tool = (
        dataclasses.replace(kb.object(named_tool.acting_part), name=named_tool.name)
        if named_tool.acting_part
        else named_tool
    )
    reference = kb.object(constraint.object)
    linkage = reference.linkage
    ranges = _AxisRanges()
    compiled: list[AxisRule] = []
    for rule in action.rules:
        if not rule.applies_to(reference):
            continue
        axis = _rule_axis(kb, rule, action.name, linkage, tool.name, reference.name)
        offset = _offset(rule, action.name, tool, reference)
        bounds = _rule_bounds(kb, rule, axis, offset, tool, reference)
        clash = ranges.narrow(linkage.axes.index(axis), rule, bounds, constraint.hard)
        if clash is not None:
            raise TranslationError(
                f"the rules of {action.name!r} contradict each other on axis {axis!r}: "
                f"{clash} and {bounds} do not meet for {tool.name!r} and {reference.name!r}"
            )
        compiled.append(
            AxisRule(
                axis,
                rule.relation,
                offset,
                rule.tolerance,
                rule.kind,
                rule.completion_precision,
                rule.control_gain,
            )
        )
    source = ConstraintSource(constraint, tuple(compiled))
    return ranges.constraint(linkage, tool.name, reference.name, source, constraint.priority)


def _rule_axis(
    kb: KnowledgeBase, rule: RuleTemplate, action: str, linkage: Linkage, tool: str, reference: str
) -> str:
    """The linkage axis a rule's axis names; a :class:`TranslationError` when it has none."""
    axis = _axis_on(kb, rule.axis, linkage.axes)
    if axis is None:
        raise TranslationError(
            f"{action!r} has a rule on axis {rule.axis!r}, which the "
            f"{linkage.value} linkage of {reference!r} does not have (its axes: "
            f"{', '.join(linkage.axes)}); relate {tool!r} to an object whose "
            "linkage has that axis",
            action=action,
            axis=rule.axis,
            linkage=linkage.value,
        )
    return axis


def _rule_bounds(
    kb: KnowledgeBase,
    rule: RuleTemplate,
    axis: str,
    offset: float,
    tool: ObjectInfo,
    reference: ObjectInfo,
) -> Range:
    """A rule's range on its axis; position ranges of a sized axis count both half sizes."""
    if rule.kind is RuleKind.FORCE:
        return _range(rule.relation, offset, rule.tolerance, 0.0)
    extent = kb.axes[axis].extent if axis in kb.axes else None
    half_sizes = None if extent is None else (_size(tool, extent) + _size(reference, extent)) / 2
    return _range(rule.relation, offset, rule.tolerance, half_sizes)


def translate_instruction(
    item: NamedInstruction, kb: KnowledgeBase, context: Context | None = None
) -> LinkageConstraint | Ignored:
    """Interpret and translate one instruction; what cannot be done is :class:`Ignored`."""
    interpreted = interpret(item, kb, context)
    if isinstance(interpreted, Ignored):
        return interpreted
    try:
        return translate(interpreted, kb)
    except SymbolinkError as error:
        return Ignored(interpreted.text, error.message, span=interpreted.span)


def translate_plan(plan: Plan, kb: KnowledgeBase, context: Context | None = None) -> Translation:
    """Every step of ``plan`` as a :class:`ConstraintSet` (grouped per chain, checked with
    Eq. 6, merged); instructions that cannot be completed or translated go to
    ``Translation.ignored`` with their step's name. ``context`` defaults to the plan's
    ``(context (tool X))``."""
    context = context if context is not None else Context.of_plan(plan)
    steps: list[ConstraintSet] = []
    ignored: list[Ignored] = []
    for step in plan.steps:
        constraints = []
        for item in step.instructions:
            result = translate_instruction(item, kb, context)
            if isinstance(result, Ignored):
                ignored.append(dataclasses.replace(result, step=step.name))
            else:
                constraints.append(result)
        steps.append(ConstraintSet.build(step.name, constraints))
    return Translation(tuple(steps), tuple(ignored))


# -- arithmetic ------------------------------------------------------------------------------
def _axis_on(kb: KnowledgeBase, axis: str, axes: tuple[str, ...]) -> str | None:
    """``axis`` if the linkage has it, else its counterpart there (``height`` → ``z``)."""
    if axis in axes:
        return axis
    info = kb.axes.get(axis)
    return next((c for c in info.counterparts if c in axes), None) if info else None


def _range(relation: Relation, offset: float, tolerance: float, half_sizes: float | None) -> Range:
    """The allowed interval of one rule; ``half_sizes`` = (e1 + e2) / 2 [m] on an axis with an
    extent, None on one without."""
    if relation is Relation.EQUAL:
        return Range.around(offset, tolerance)
    if half_sizes is None:
        if relation is Relation.GREATER:
            return Range(offset - tolerance, INF)
        return Range(-INF, offset + tolerance)
    if relation is Relation.GREATER:
        return Range(offset + half_sizes - tolerance, INF)
    return Range(-INF, -(offset + half_sizes) + tolerance)


def _size(obj: ObjectInfo, prop: str) -> float:
    value = obj.size(prop)
    return 0.0 if value is None else value


def _offset(rule: RuleTemplate, action: str, tool: ObjectInfo, reference: ObjectInfo) -> float:
    """The rule's offset for these two objects, in the axis' unit."""
    if rule.offset_value is not None:
        return rule.offset_value
    from symbolink.grammar import ExpressionError, parse_expression

    objects = {"obj1": tool, "obj2": reference}

    def size_of(prop: str):
        def value(arg: str) -> float:
            obj = objects.get(arg)
            if obj is None:
                raise TranslationError(f"{prop}({arg}): the argument must be obj1 or obj2")
            size = obj.size(prop)
            if size is None:
                role = "first object (tool)" if arg == "obj1" else "second object"
                raise TranslationError(
                    f"the offset {rule.offset_expression!r} of {action!r} needs {prop}({arg}), "
                    f"but the {role} {obj.name!r} has no {prop}; it has "
                    + (", ".join(f"{k} = {v:g} m" for k, v in obj.sizes.items()) or "no sizes"),
                    action=action,
                    object=obj.name,
                    property=prop,
                )
            return size

        return value

    functions = {prop: size_of(prop) for prop, _ in rule.functions}
    try:
        return parse_expression(rule.offset_expression).evaluate(functions)
    except ExpressionError as error:
        raise TranslationError(
            f"cannot evaluate the offset of {action!r}: {error.message}"
        ) from None
