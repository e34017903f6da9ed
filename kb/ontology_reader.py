"""Reading a reasoned owlready2 world: the symbolink vocabulary, names, classes and numbers.

:class:`OntologyReader` is what the compiler's parts (:mod:`.compile_things`,
:mod:`.compile_actions`) read the ontology with; it fails with :class:`OntologyLoadError`
naming the individual and what to fix.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import owlready2

from .errors import OntologyLoadError
from .names import class_type_name, normalize_name

#: Namespace of the symbolink vocabulary.
SL = "http://symbolink.dev/ontology/symbolink.owl#"
#: KnowRob's namespace (classes are aligned by owl:equivalentClass, KnowRob is not imported).
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"
#: SOMA's namespace (the ontology current KnowRob builds on; aligned, not imported).
SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"

VOCABULARY = (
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


class OntologyReader:
    """The world, its source path and the vocabulary's entities (``v``, by name)."""

    def __init__(self, world: owlready2.World, path: str) -> None:
        self.world = world
        self.path = path
        missing = [name for name in VOCABULARY if world[SL + name] is None]
        if missing:
            raise OntologyLoadError(
                path,
                "not a symbolink ontology: the vocabulary "
                + ", ".join(missing)
                + f" is missing (expected under {SL})",
            )
        self.v = {name: world[SL + name] for name in VOCABULARY}
        # optional vocabulary: an older ontology without it still loads (nothing is supported)
        self.supported_class = world[SL + "SupportedObject"]

    def fail(self, reason: str) -> OntologyLoadError:
        """The error to raise for ``reason``, naming the ontology's file."""
        return OntologyLoadError(self.path, reason)

    def name_of(self, entity: Any) -> str:
        """The ``symbolName`` of an individual, else its IRI's fragment."""
        value = single(getattr(entity, "symbolName", None))
        if value is None:
            return entity.name
        name = str(value).strip()
        if not name:
            raise self.fail(
                f"the symbolName of {entity.iri} is {str(value)!r}, blank: no plan could name "
                f"it; give the name plans use, or remove it to use {entity.name!r}"
            )
        return name

    def classes_of(self, entity: Any) -> tuple[str, ...]:
        """The named classes ``entity`` belongs to, asserted or inferred (short names)."""
        names = set()
        for c in entity.INDIRECT_is_a:
            if isinstance(c, owlready2.ThingClass) and c is not owlready2.Thing:
                names.add(short_iri(c.iri))
        return tuple(sorted(names))

    def aligned(self, entity: Any, namespace: str) -> list[str]:
        """IRIs of the classes in ``namespace`` (SOMA's, KnowRob's) ``entity`` belongs to."""
        return sorted(
            c.iri
            for c in entity.INDIRECT_is_a
            if isinstance(c, owlready2.ThingClass) and c.iri.startswith(namespace)
        )

    def has_class(self, entity: Any, name: str) -> bool:
        """Whether ``entity`` is (asserted or inferred) of the vocabulary's class ``name``."""
        return self.v[name] in entity.INDIRECT_is_a

    def instances(self, class_name: str) -> list[Any]:
        """The individuals of the vocabulary's class ``class_name``, by IRI."""
        return sorted(self.v[class_name].instances(world=self.world), key=lambda e: e.iri)

    def number(self, entity: Any, prop: str, *, unit: str) -> float | None:
        """``prop`` of ``entity`` as a finite float (in ``unit``, named in the error), or
        None when it is not given."""
        value = single(getattr(entity, prop, None))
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

    def size_properties(self) -> dict[str, Any]:
        """The sub-properties of ``size`` (``length``, ``radius``, ...), by name."""
        size = self.v["size"]
        return {p.name: p for p in size.descendants(include_self=False, world=self.world)}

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


def single(value: Any) -> Any:
    """A functional property's value, or the first of a list; None when absent."""
    if isinstance(value, list):
        return value[0] if value else None
    return value


def restrictions(items: Iterable[Any]) -> list[Any]:
    """The OWL restrictions among ``items`` (a class's ``is_a``)."""
    return [x for x in items if isinstance(x, owlready2.Restriction)]


def short_iri(iri: str) -> str:
    """``iri`` without the symbolink namespace, or with ``knowrob:`` / ``SOMA:`` for theirs."""
    if iri.startswith(SL):
        return iri[len(SL) :]
    if iri.startswith(KNOWROB):
        return "knowrob:" + iri[len(KNOWROB) :]
    if iri.startswith(SOMA):
        return "SOMA:" + iri[len(SOMA) :]
    return iri
