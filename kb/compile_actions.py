"""Compiling the ontology's actions (phrases, default second object) and their axis rules.

Each function reads what the ontology states or the reasoner inferred through an
:class:`~.ontology_reader.OntologyReader` and raises its :meth:`~.OntologyReader.fail` error
naming the individual and what to fix.
"""

from __future__ import annotations

from typing import Any

import owlready2
from symbolink.core import Mode, Relation, RuleKind

from .names import normalize_phrase
from .ontology_reader import OntologyReader, restrictions, single
from .snapshot import ActionInfo, AxisInfo, ObjectInfo, RuleTemplate

_COMPLETION_CHOICES = ("first", "last")


def compile_actions(
    reader: OntologyReader,
    axes: dict[str, AxisInfo],
    objects: dict[str, ObjectInfo],
    sizes: dict[str, Any],
) -> dict[str, ActionInfo]:
    """Every ``Action``: its phrases (move or keep), rules (sorted by axis), force or not, and
    default second object."""
    actions: dict[str, ActionInfo] = {}
    for action in reader.instances("Action"):
        name = reader.name_of(action)
        phrases = _phrases(reader, action, name)
        rules = [compile_rule(reader, r, name, axes, sizes) for r in action.hasRule]
        if not rules:
            raise reader.fail(f"action {name!r} has no rule (hasRule)")
        rules.sort(key=lambda r: (axes[r.axis].index, r.kind.value, r.name))
        default = single(getattr(action, "defaultSecondObject", None))
        default_name = reader.name_of(default) if default is not None else None
        if default_name is not None and default_name not in objects:
            raise reader.fail(
                f"the default second object of {name!r}, {default_name!r}, is not a SpatialThing"
            )
        if name in actions:
            raise reader.fail(f"two actions are named {name!r}")
        actions[name] = ActionInfo(
            name=name,
            rules=tuple(rules),
            is_force=reader.has_class(action, "ForceAction"),
            default_object=default_name,
            phrases=tuple(phrases),
            iri=action.iri,
            classes=reader.classes_of(action),
        )
    if not actions:
        raise reader.fail("the ontology has no individual of class Action")
    return actions


def _phrases(reader: OntologyReader, action: Any, name: str) -> list[tuple[str, Mode]]:
    """The action's move and keep phrases, normalised; at least one, none twice."""
    phrases: list[tuple[str, Mode]] = []
    seen: set[str] = set()
    for prop, mode in (("movePhrase", Mode.MOVE), ("keepPhrase", Mode.KEEP)):
        for text in getattr(action, prop):
            phrase = normalize_phrase(str(text))
            if not phrase:
                raise reader.fail(f"action {name!r} has an empty {prop}")
            if phrase in seen:
                raise reader.fail(f"action {name!r} lists the phrase {phrase!r} twice")
            seen.add(phrase)
            phrases.append((phrase, mode))
    if not phrases:
        raise reader.fail(
            f"action {name!r} has no movePhrase or keepPhrase, so no plan can name it"
        )
    return phrases


def compile_rule(
    reader: OntologyReader,
    rule: Any,
    action: str,
    axes: dict[str, AxisInfo],
    sizes: dict[str, Any],
) -> RuleTemplate:
    """One axis rule of ``action``: kind, relation, offset expression (its size functions
    known), tolerance (>= 0, axis unit), axis, reference condition and control options."""
    from symbolink.grammar.errors import ExpressionError

    where = f"rule {rule.name!r} of action {action!r}"
    kind = _rule_kind(reader, rule, where)
    relation_text = single(getattr(rule, "relation", None))
    try:
        relation = Relation(str(relation_text).strip())
    except ValueError:
        raise reader.fail(f"{where} has relation {relation_text!r}; valid: '<', '>', '='") from None
    expression_text, expression = _offset_expression(reader, rule, where, sizes)
    tolerance = reader.number(rule, "tolerance", unit="axis unit")
    if tolerance is None or tolerance < 0:
        raise reader.fail(f"{where} needs a tolerance >= 0, has {tolerance!r}")
    axis_name, completed_from = _rule_axis(reader, rule, where, axes)
    condition = single(getattr(rule, "referenceCondition", None))
    if condition is not None and str(condition).strip() not in ("supported", "free"):
        raise reader.fail(
            f"{where} has referenceCondition {condition!r}; valid: 'supported', 'free'"
        )
    precision, gain = _rule_control(reader, rule, where, kind)
    offset_value = None
    if expression.is_constant:
        try:
            offset_value = expression.evaluate({})
        except ExpressionError as error:
            raise reader.fail(f"{where}: {error.message}") from None
    return RuleTemplate(
        name=rule.name,
        axis=axis_name,
        relation=relation,
        offset_expression=expression_text,
        tolerance=tolerance,
        kind=kind,
        offset_value=offset_value,
        functions=tuple(sorted(expression.functions_used)),
        completed_from=completed_from,
        iri=rule.iri,
        condition=None if condition is None else str(condition).strip(),
        completion_precision=precision,
        control_gain=gain,
    )


def _offset_expression(
    reader: OntologyReader, rule: Any, where: str, sizes: dict[str, Any]
) -> tuple[str, Any]:
    """The rule's ``offsetExpression``, its text and parsed form; it may call only the
    ontology's size properties."""
    from symbolink.grammar.errors import ExpressionError
    from symbolink.grammar.expression import parse_expression

    expression_text = single(getattr(rule, "offsetExpression", None))
    if expression_text is None:
        raise reader.fail(f"{where} has no offsetExpression")
    expression_text = str(expression_text).strip()
    try:
        expression = parse_expression(expression_text)
    except ExpressionError as error:
        raise reader.fail(f"{where}: {error.message}") from None
    unknown = sorted({f for f, _ in expression.functions_used} - set(sizes))
    if unknown:
        raise reader.fail(
            f"{where}: offset {expression_text!r} calls {', '.join(unknown)}, which "
            f"{'is' if len(unknown) == 1 else 'are'} not a size property; known: "
            + ", ".join(sorted(sizes))
        )
    return expression_text, expression


def _rule_kind(reader: OntologyReader, rule: Any, where: str) -> RuleKind:
    """Force or position, by the rule's (asserted or inferred) class."""
    if reader.has_class(rule, "ForceRule"):
        return RuleKind.FORCE
    if reader.has_class(rule, "PositionRule"):
        return RuleKind.POSITION
    raise reader.fail(f"{where} is neither a PositionRule nor a ForceRule")


def _rule_control(
    reader: OntologyReader, rule: Any, where: str, kind: RuleKind
) -> tuple[float | None, float | None]:
    """The rule's optional ``completionPrecision`` (>= 0, axis unit) and ``controlGain``
    (> 0, [1/s]); both only on position rules."""
    precision = reader.number(rule, "completionPrecision", unit="axis unit")
    gain = reader.number(rule, "controlGain", unit="1/s")
    if kind is RuleKind.FORCE and (precision is not None or gain is not None):
        raise reader.fail(
            f"{where} is a ForceRule; completionPrecision and controlGain apply to "
            "position rules only"
        )
    if precision is not None and precision < 0:
        raise reader.fail(f"{where} has completionPrecision {precision}; it must be >= 0")
    if gain is not None and gain <= 0:
        raise reader.fail(f"{where} has controlGain {gain} [1/s]; it must be > 0")
    return precision, gain


def _rule_axis(
    reader: OntologyReader, rule: Any, where: str, axes: dict[str, AxisInfo]
) -> tuple[str, str | None]:
    """The rule's axis: stated by ``onAxis``, or completed from ``onAxis some C``."""
    stated = single(getattr(rule, "onAxis", None))
    if stated is not None:
        return reader.name_of(stated), None
    on_axis = reader.v["onAxis"]
    classes = [
        r.value
        for r in restrictions(rule.is_a)
        if r.property is on_axis and r.type == owlready2.SOME
    ]
    if not classes:
        raise reader.fail(
            f"{where} has no axis: give it onAxis, or the type 'onAxis some C' and a "
            "completionChoice to complete it from the members of C"
        )
    target = classes[0]
    choice = str(single(getattr(rule, "completionChoice", None)) or "").strip()
    if choice not in _COMPLETION_CHOICES:
        raise reader.fail(
            f"{where} is completed from {target.name} and needs completionChoice "
            f"{' or '.join(repr(c) for c in _COMPLETION_CHOICES)}, has {choice!r}"
        )
    members = sorted(
        (axes[reader.name_of(a)] for a in target.instances(world=reader.world)),
        key=lambda a: (a.index, a.name),
    )
    if not members:
        raise reader.fail(
            f"{where} is completed from {target.name}, but the reasoner found no axis in it"
        )
    chosen = members[0] if choice == "first" else members[-1]
    return chosen.name, target.name
