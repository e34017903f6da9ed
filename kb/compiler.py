"""Compile a reasoned owlready2 world into an immutable :class:`KnowledgeBase` snapshot.

Reads only what the ontology states or the reasoner inferred: no rule table lives here. The
symbolink vocabulary (classes and properties) has fixed IRIs under :data:`SL`; individuals
(actions, rules, axes, objects) are found by their classes and may live in any namespace.
Knowledge that cannot be compiled raises :class:`OntologyLoadError` naming the individual and
what to fix.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import owlready2
from symbolink.core import LINEAR_AXES, Linkage, Mode, Relation, RuleKind

from .errors import OntologyLoadError
from .names import class_type_name, normalize_name, normalize_phrase
from .snapshot import (
    COMPILER_VERSION,
    ActionInfo,
    AxisInfo,
    KnowledgeBase,
    ObjectInfo,
    RuleTemplate,
)

#: Namespace of the symbolink vocabulary.
SL = "http://symbolink.dev/ontology/symbolink.owl#"
#: KnowRob's namespace (classes are aligned by owl:equivalentClass, KnowRob is not imported).
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"
#: SOMA's namespace (the ontology current KnowRob builds on; aligned, not imported).
SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"

_VOCABULARY = (
    "Action",
    "ForceAction",
    "UnaryAction",
    "AxisRule",
    "PositionRule",
    "ForceRule",
    "Axis",
    "Linkage",
    "SpatialThing",
    "ObjectPart",
    "hasRule",
    "onAxis",
    "defaultSecondObject",
    "hasPart",
    "partOf",
    "usesLinkage",
    "belongsToLinkage",
    "symbolName",
    "movePhrase",
    "keepPhrase",
    "relation",
    "offsetExpression",
    "tolerance",
    "completionChoice",
    "axisIndex",
    "unit",
    "usesExtent",
    "size",
)

_COMPLETION_CHOICES = ("first", "last")


def compile_world(
    world: owlready2.World, *, source_path: str, digest: str, ontology_iri: str = ""
) -> KnowledgeBase:
    """The snapshot of a world that :func:`symbolink.kb.reasoner.reason` has reasoned on."""
    return _Compiler(world, source_path).run(digest, ontology_iri)


class _Compiler:
    def __init__(self, world: owlready2.World, path: str) -> None:
        self.world = world
        self.path = path
        missing = [name for name in _VOCABULARY if world[SL + name] is None]
        if missing:
            raise OntologyLoadError(
                path,
                "not a symbolink ontology: the vocabulary "
                + ", ".join(missing)
                + f" is missing (expected under {SL})",
            )
        self.v = {name: world[SL + name] for name in _VOCABULARY}
        # optional vocabulary: an older ontology without it still loads (nothing is supported)
        self.supported_class = world[SL + "SupportedObject"]

    def fail(self, reason: str) -> OntologyLoadError:
        return OntologyLoadError(self.path, reason)

    # -- driver -------------------------------------------------------------------------------
    def run(self, digest: str, ontology_iri: str) -> KnowledgeBase:
        sizes = self.size_properties()
        axes = self.axes(sizes)
        objects = self.objects(sizes)
        actions = self.actions(axes, objects, sizes)
        phrases: dict[str, tuple[str, Mode]] = {}
        for action in actions.values():
            for phrase, mode in action.phrases:
                other = phrases.get(phrase)
                if other is not None:
                    raise self.fail(
                        f"the phrase {phrase!r} names both {other[0]!r} and {action.name!r}; "
                        "a phrase must name one action"
                    )
                phrases[phrase] = (action.name, mode)
        return KnowledgeBase(
            actions=dict(sorted(actions.items())),
            phrases=dict(sorted(phrases.items())),
            objects=dict(sorted(objects.items())),
            axes=dict(sorted(axes.items(), key=lambda kv: (kv[1].index, kv[0]))),
            size_properties=tuple(sorted(sizes)),
            source_path=self.path,
            digest=digest,
            compiler_version=COMPILER_VERSION,
            ontology_iri=ontology_iri,
        )

    # -- helpers ------------------------------------------------------------------------------
    def name_of(self, entity: Any) -> str:
        """The ``symbolName`` of an individual, else its IRI's fragment."""
        value = _single(getattr(entity, "symbolName", None))
        return str(value).strip() if value else entity.name

    def classes_of(self, entity: Any) -> tuple[str, ...]:
        names = set()
        for c in entity.INDIRECT_is_a:
            if isinstance(c, owlready2.ThingClass) and c is not owlready2.Thing:
                names.add(_short(c.iri))
        return tuple(sorted(names))

    def aligned(self, entity: Any, namespace: str) -> list[str]:
        """IRIs of the classes in ``namespace`` (SOMA's, KnowRob's) ``entity`` belongs to."""
        return sorted(
            c.iri
            for c in entity.INDIRECT_is_a
            if isinstance(c, owlready2.ThingClass) and c.iri.startswith(namespace)
        )

    def has_class(self, entity: Any, name: str) -> bool:
        return self.v[name] in entity.INDIRECT_is_a

    def instances(self, class_name: str) -> list[Any]:
        return sorted(self.v[class_name].instances(world=self.world), key=lambda e: e.iri)

    def number(self, entity: Any, prop: str, *, unit: str) -> float | None:
        value = _single(getattr(entity, prop, None))
        if value is None:
            return None
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise self.fail(
                f"{prop} of {self.name_of(entity)!r} is {value!r}, not a number [{unit}]"
            ) from None
        if not math.isfinite(number):
            raise self.fail(f"{prop} of {self.name_of(entity)!r} is {number}, not finite")
        return number

    # -- sizes and axes -----------------------------------------------------------------------
    def size_properties(self) -> dict[str, Any]:
        size = self.v["size"]
        return {p.name: p for p in size.descendants(include_self=False, world=self.world)}

    def axes(self, sizes: dict[str, Any]) -> dict[str, AxisInfo]:
        linkage_names = {}
        for linkage in self.instances("Linkage"):
            name = self.name_of(linkage)
            try:
                linkage_names[linkage] = Linkage(name)
            except ValueError:
                raise self.fail(
                    f"linkage {name!r} is not one the controller knows; known: "
                    + ", ".join(repr(k.value) for k in Linkage)
                ) from None
        axes: dict[str, AxisInfo] = {}
        for axis in self.instances("Axis"):
            name = self.name_of(axis)
            index = self.number(axis, "axisIndex", unit="0..5")
            unit = _single(getattr(axis, "unit", None))
            linkages = tuple(
                sorted(
                    (linkage_names[x] for x in axis.belongsToLinkage if x in linkage_names),
                    key=lambda k: k.value,
                )
            )
            extent_values = [e for e in axis.usesExtent if e is not None]
            extent = None
            if extent_values:
                prop = extent_values[0]
                extent = getattr(prop, "name", str(prop))
                if extent not in sizes:
                    raise self.fail(
                        f"axis {name!r} uses extent {extent!r}, which is not a sub-property "
                        f"of 'size'; known sizes: {', '.join(sorted(sizes))}"
                    )
            if index is None or not index.is_integer() or not 0 <= index <= 5:
                raise self.fail(f"axis {name!r} needs an axisIndex 0..5, has {index!r}")
            if unit not in ("m", "rad"):
                raise self.fail(f"axis {name!r} needs unit 'm' or 'rad', has {unit!r}")
            if (unit == "m") != (name in LINEAR_AXES):
                raise self.fail(
                    f"axis {name!r} has unit {unit!r}, but the controller measures it in "
                    + ("'m'" if name in LINEAR_AXES else "'rad'")
                )
            if name in axes:
                raise self.fail(f"two axes are named {name!r}")
            counterparts = tuple(
                sorted(self.name_of(x) for x in getattr(axis, "correspondsTo", []) if x != axis)
            )
            axes[name] = AxisInfo(
                name,
                int(index),
                unit,
                linkages,
                extent,
                self.classes_of(axis),
                axis.iri,
                counterparts,
            )
        for info in axes.values():
            unknown = [c for c in info.counterparts if c not in axes]
            if unknown:
                raise self.fail(f"axis {info.name!r} corresponds to unknown axes {unknown}")
        for linkage in Linkage:
            stated = sorted((a.index, a.name) for a in axes.values() if linkage in a.linkages)
            if tuple(n for _, n in stated) != linkage.axes or [i for i, _ in stated] != list(
                range(6)
            ):
                raise self.fail(
                    f"the ontology's axes of the {linkage.value} linkage are "
                    + (", ".join(f"{n} ({i})" for i, n in stated) or "none")
                    + "; the controller's are "
                    + ", ".join(f"{n} ({i})" for i, n in enumerate(linkage.axes))
                )
        return axes

    # -- objects ------------------------------------------------------------------------------
    def objects(self, sizes: dict[str, Any]) -> dict[str, ObjectInfo]:
        linkage_of = {x: Linkage(self.name_of(x)) for x in self.instances("Linkage")}
        objects: dict[str, ObjectInfo] = {}
        for thing in self.instances("SpatialThing"):
            name = self.name_of(thing)
            values = {p: self.number(thing, p, unit="m") for p in sizes}
            present = {p: v for p, v in values.items() if v is not None}
            for p, v in present.items():
                if v < 0:
                    raise self.fail(f"{p} of {name!r} is {v} m; sizes must be >= 0")
            linkage = _single(getattr(thing, "usesLinkage", None))
            if linkage not in linkage_of:
                raise self.fail(
                    f"object {name!r} has no linkage: the reasoner infers it from the "
                    "object's symmetry; give its class (or it) 'hasSymmetry value "
                    "rotationalSymmetry' or 'hasSymmetry value noSymmetry'"
                )
            classes = self.classes_of(thing)
            knowrob = self.aligned(thing, KNOWROB)
            soma = self.aligned(thing, SOMA)
            parts: dict[str, str] = {}
            for part in sorted(thing.hasPart, key=lambda e: e.iri):
                part_type = self.part_type(part)
                if part_type in parts:
                    raise self.fail(
                        f"object {name!r} has two parts of type {part_type!r}: "
                        f"{parts[part_type]!r} and {self.name_of(part)!r}"
                    )
                parts[part_type] = self.name_of(part)
            whole = _single(getattr(thing, "partOf", None))
            acting = _single(getattr(thing, "actsWith", None))
            support = _single(getattr(thing, "on", None))
            if any(normalize_name(name) == normalize_name(other) for other in objects):
                raise self.fail(f"two objects are named {name!r}")
            objects[name] = ObjectInfo(
                name=name,
                classes=classes,
                knowrob_class=knowrob[0] if knowrob else None,
                soma_class=soma[0] if soma else None,
                length=values.get("length"),
                width=values.get("width"),
                height=values.get("height"),
                radius=values.get("radius"),
                linkage=linkage_of[linkage],
                parts=parts,
                part_of=self.name_of(whole) if whole is not None else None,
                sizes=present,
                iri=thing.iri,
                acting_part=self.name_of(acting) if acting is not None else None,
                support=self.name_of(support) if support is not None else None,
                supported=self.supported_class is not None
                and self.supported_class in thing.INDIRECT_is_a,
            )
        for name, info in objects.items():
            if info.acting_part is not None and info.acting_part not in objects:
                raise self.fail(f"{name!r} acts with {info.acting_part!r}, which has no frame")
        return objects

    def part_type(self, part: Any) -> str:
        """The most specific ObjectPart class of a part, as a type word (``'blade'``)."""
        base = self.v["ObjectPart"]
        candidates = [
            c
            for c in part.is_a
            if isinstance(c, owlready2.ThingClass) and c is not base and base in c.ancestors()
        ]
        if candidates:
            return class_type_name(sorted(candidates, key=lambda c: c.iri)[0].name)
        return normalize_name(self.name_of(part).rpartition(".")[2])

    # -- actions and rules --------------------------------------------------------------------
    def actions(
        self, axes: dict[str, AxisInfo], objects: dict[str, ObjectInfo], sizes: dict[str, Any]
    ) -> dict[str, ActionInfo]:
        actions: dict[str, ActionInfo] = {}
        for action in self.instances("Action"):
            name = self.name_of(action)
            phrases: list[tuple[str, Mode]] = []
            for prop, mode in (("movePhrase", Mode.MOVE), ("keepPhrase", Mode.KEEP)):
                for text in getattr(action, prop):
                    phrase = normalize_phrase(str(text))
                    if not phrase:
                        raise self.fail(f"action {name!r} has an empty {prop}")
                    if any(p == phrase for p, _ in phrases):
                        raise self.fail(f"action {name!r} lists the phrase {phrase!r} twice")
                    phrases.append((phrase, mode))
            if not phrases:
                raise self.fail(
                    f"action {name!r} has no movePhrase or keepPhrase, so no plan can name it"
                )
            rules = [self.rule(r, name, axes, sizes) for r in action.hasRule]
            if not rules:
                raise self.fail(f"action {name!r} has no rule (hasRule)")
            rules.sort(key=lambda r: (axes[r.axis].index, r.kind.value, r.name))
            default = _single(getattr(action, "defaultSecondObject", None))
            default_name = self.name_of(default) if default is not None else None
            if default_name is not None and default_name not in objects:
                raise self.fail(
                    f"the default second object of {name!r}, {default_name!r}, is not a "
                    "SpatialThing"
                )
            if name in actions:
                raise self.fail(f"two actions are named {name!r}")
            actions[name] = ActionInfo(
                name=name,
                rules=tuple(rules),
                is_force=self.has_class(action, "ForceAction"),
                default_object=default_name,
                phrases=tuple(phrases),
                iri=action.iri,
                classes=self.classes_of(action),
            )
        if not actions:
            raise self.fail("the ontology has no individual of class Action")
        return actions

    def rule(
        self, rule: Any, action: str, axes: dict[str, AxisInfo], sizes: dict[str, Any]
    ) -> RuleTemplate:
        from symbolink.grammar.errors import ExpressionError
        from symbolink.grammar.expression import parse_expression

        where = f"rule {rule.name!r} of action {action!r}"
        if self.has_class(rule, "ForceRule"):
            kind = RuleKind.FORCE
        elif self.has_class(rule, "PositionRule"):
            kind = RuleKind.POSITION
        else:
            raise self.fail(f"{where} is neither a PositionRule nor a ForceRule")
        relation_text = _single(getattr(rule, "relation", None))
        try:
            relation = Relation(str(relation_text).strip())
        except ValueError:
            raise self.fail(
                f"{where} has relation {relation_text!r}; valid: '<', '>', '='"
            ) from None
        expression_text = _single(getattr(rule, "offsetExpression", None))
        if expression_text is None:
            raise self.fail(f"{where} has no offsetExpression")
        expression_text = str(expression_text).strip()
        try:
            expression = parse_expression(expression_text)
        except ExpressionError as error:
            raise self.fail(f"{where}: {error.message}") from None
        unknown = sorted({f for f, _ in expression.functions_used} - set(sizes))
        if unknown:
            raise self.fail(
                f"{where}: offset {expression_text!r} calls {', '.join(unknown)}, which "
                f"{'is' if len(unknown) == 1 else 'are'} not a size property; known: "
                + ", ".join(sorted(sizes))
            )
        tolerance = self.number(rule, "tolerance", unit="axis unit")
        if tolerance is None or tolerance < 0:
            raise self.fail(f"{where} needs a tolerance >= 0, has {tolerance!r}")
        axis_name, completed_from = self.rule_axis(rule, where, axes)
        condition = _single(getattr(rule, "referenceCondition", None))
        if condition is not None and str(condition).strip() not in ("supported", "free"):
            raise self.fail(
                f"{where} has referenceCondition {condition!r}; valid: 'supported', 'free'"
            )
        precision, gain = self.rule_control(rule, where, kind)
        offset_value = None
        if expression.is_constant:
            try:
                offset_value = expression.evaluate({})
            except ExpressionError as error:
                raise self.fail(f"{where}: {error.message}") from None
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

    def rule_control(
        self, rule: Any, where: str, kind: RuleKind
    ) -> tuple[float | None, float | None]:
        """The rule's optional ``completionPrecision`` (>= 0, axis unit) and ``controlGain``
        (> 0, [1/s]); both only on position rules."""
        precision = self.number(rule, "completionPrecision", unit="axis unit")
        gain = self.number(rule, "controlGain", unit="1/s")
        if kind is RuleKind.FORCE and (precision is not None or gain is not None):
            raise self.fail(
                f"{where} is a ForceRule; completionPrecision and controlGain apply to "
                "position rules only"
            )
        if precision is not None and precision < 0:
            raise self.fail(f"{where} has completionPrecision {precision}; it must be >= 0")
        if gain is not None and gain <= 0:
            raise self.fail(f"{where} has controlGain {gain} [1/s]; it must be > 0")
        return precision, gain

    def rule_axis(self, rule: Any, where: str, axes: dict[str, AxisInfo]) -> tuple[str, str | None]:
        """The rule's axis: stated by ``onAxis``, or completed from ``onAxis some C``."""
        stated = _single(getattr(rule, "onAxis", None))
        if stated is not None:
            return self.name_of(stated), None
        on_axis = self.v["onAxis"]
        classes = [
            r.value
            for r in _restrictions(rule.is_a)
            if r.property is on_axis and r.type == owlready2.SOME
        ]
        if not classes:
            raise self.fail(
                f"{where} has no axis: give it onAxis, or the type 'onAxis some C' and a "
                "completionChoice to complete it from the members of C"
            )
        target = classes[0]
        choice = str(_single(getattr(rule, "completionChoice", None)) or "").strip()
        if choice not in _COMPLETION_CHOICES:
            raise self.fail(
                f"{where} is completed from {target.name} and needs completionChoice "
                f"{' or '.join(repr(c) for c in _COMPLETION_CHOICES)}, has {choice!r}"
            )
        members = sorted(
            (axes[self.name_of(a)] for a in target.instances(world=self.world)),
            key=lambda a: (a.index, a.name),
        )
        if not members:
            raise self.fail(
                f"{where} is completed from {target.name}, but the reasoner found no axis in it"
            )
        chosen = members[0] if choice == "first" else members[-1]
        return chosen.name, target.name


def _single(value: Any) -> Any:
    """A functional property's value, or the first of a list; None when absent."""
    if isinstance(value, list):
        return value[0] if value else None
    return value


def _restrictions(items: Iterable[Any]) -> list[Any]:
    return [x for x in items if isinstance(x, owlready2.Restriction)]


def _short(iri: str) -> str:
    if iri.startswith(SL):
        return iri[len(SL) :]
    if iri.startswith(KNOWROB):
        return "knowrob:" + iri[len(KNOWROB) :]
    if iri.startswith(SOMA):
        return "SOMA:" + iri[len(SOMA) :]
    return iri
