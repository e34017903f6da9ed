"""The compiled, immutable knowledge a request reads: actions, phrases, objects, axes.

Built once from the reasoned ontology by :mod:`symbolink.kb.compiler`; requests never touch
the ontology or the reasoner. Everything here is a frozen dataclass, a tuple or a read-only
mapping (:class:`types.MappingProxyType`); snapshots pickle (the compiled-snapshot cache).
"""

from __future__ import annotations

import dataclasses
import types
from collections.abc import Mapping
from dataclasses import dataclass, field

from symbolink.core import Linkage, Mode, Relation, RuleKind, UnknownNameError

from .names import class_type_name, normalize_name, normalize_phrase

#: Bumped whenever the compiled snapshot's content or types change (invalidates the cache).
COMPILER_VERSION = "symbolink-kb-7"


def _readonly(mapping: Mapping) -> types.MappingProxyType:
    return types.MappingProxyType(dict(mapping))


class _FrozenMappings:
    """Mixin: mapping fields become read-only views; pickling stores plain dicts."""

    __slots__ = ()

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if isinstance(value, Mapping):
                object.__setattr__(self, f.name, _readonly(value))

    def __reduce__(self) -> tuple[object, tuple[object, ...]]:
        values = []
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            values.append(dict(value) if isinstance(value, types.MappingProxyType) else value)
        return (type(self), tuple(values))


@dataclass(frozen=True, slots=True)
class AxisInfo:
    """One virtual-linkage axis as the ontology describes it.

    ``index`` is its place in the chain (0..5); ``unit`` is ``'m'`` or ``'rad'``; ``extent``
    names the size property ([m]) of each object that counts in ``<``/``>`` rules on this axis
    (``'height'`` for height and z, ``'length'`` for x, ``'width'`` for y; None for distance and
    the angles); ``classes`` are its (inferred) ontology classes, e.g. ``'TiltAxis'``;
    ``counterparts`` are the axes of other linkages that measure the same (``height`` ↔ ``z``),
    where a rule on this axis applies.
    """

    name: str
    index: int
    unit: str
    linkages: tuple[Linkage, ...]
    extent: str | None
    classes: tuple[str, ...]
    iri: str = ""
    counterparts: tuple[str, ...] = ()

    @property
    def is_linear(self) -> bool:
        return self.unit == "m"


@dataclass(frozen=True, slots=True)
class RuleTemplate:
    """A relation→axis rule as stored: ``(axis, relation, offset expression, tolerance)``.

    ``offset_expression`` is evaluated per constraint (it may call sizes of ``obj1``/``obj2``,
    listed in ``functions``); ``offset_value`` is its value when it is constant. ``tolerance``
    and offsets are in the axis' unit ([m], [rad]; [N] for force rules). ``completed_from``
    names the class the axis was completed from (``'TiltAxis'`` for ``turn``), None when the
    ontology states the axis.
    """

    name: str
    axis: str
    relation: Relation
    offset_expression: str
    tolerance: float
    kind: RuleKind = RuleKind.POSITION
    offset_value: float | None = None
    functions: tuple[tuple[str, str], ...] = ()
    completed_from: str | None = None
    iri: str = ""
    #: ``'supported'``: only when the second object rests on a support; ``'free'``: only when
    #: it does not; None: always (the ontology's ``referenceCondition``).
    condition: str | None = None
    #: [m]/[rad] how far outside its range the axis may be and still count as reached (the
    #: ontology's ``completionPrecision``, not the range ``tolerance``); None = the
    #: controller's default completion tolerance.
    completion_precision: float | None = None
    #: K_p [1/s] of Eq. 2a on the rule's axis (the ontology's ``controlGain``); None = the
    #: controller's default gain.
    control_gain: float | None = None

    def applies_to(self, reference: ObjectInfo) -> bool:
        """Whether this rule holds for ``reference`` as the second object."""
        if self.condition is None:
            return True
        return reference.supported == (self.condition == "supported")

    def __str__(self) -> str:
        force = " (force)" if self.kind is RuleKind.FORCE else ""
        return (
            f"({self.axis}, {self.relation.value}, {self.offset_expression}, "
            f"{self.tolerance:g}){force}"
        )


@dataclass(frozen=True, slots=True)
class ActionInfo:
    """An action with its rules and phrases.

    ``is_force``: the reasoner classified it as a ForceAction (it has a force rule).
    ``default_object``: the second object the reasoner inferred for a one-object action
    (``'world'``), None for actions that need two objects. ``phrases``: ``(phrase, mode)``
    pairs, phrases normalised (lower case, single spaces).
    """

    name: str
    rules: tuple[RuleTemplate, ...]
    is_force: bool
    default_object: str | None
    phrases: tuple[tuple[str, Mode], ...]
    iri: str = ""
    classes: tuple[str, ...] = ()

    @property
    def needs_second_object(self) -> bool:
        return self.default_object is None


@dataclass(frozen=True, slots=True)
class ObjectInfo(_FrozenMappings):
    """An object (or part) with a frame: sizes [m] (None when the ontology has none), the
    linkage the reasoner inferred from its symmetry, its parts and its whole.

    ``parts`` maps a part type (``'blade'``) to the part's frame name (``'spatula.blade'``);
    ``sizes`` holds every size property the object has (``length``, ``width``, ``height``,
    ``radius`` and any the ontology adds); ``soma_class`` is the IRI of the SOMA class it is
    aligned with (equivalent, or the closest broader one), ``knowrob_class`` that of the legacy
    KnowRob class (None where KnowRob never had one); ``acting_part``, ``support`` and
    ``supported`` come from ``actsWith``, ``on`` and the reasoner's SupportedObject.
    """

    name: str
    classes: tuple[str, ...]
    knowrob_class: str | None
    length: float | None
    width: float | None
    height: float | None
    radius: float | None
    linkage: Linkage
    parts: Mapping[str, str] = field(default_factory=dict)
    part_of: str | None = None
    sizes: Mapping[str, float] = field(default_factory=dict)
    iri: str = ""
    soma_class: str | None = None
    #: The part whose sizes count when a rule names this object as the tool (``actsWith``).
    acting_part: str | None = None
    #: What it rests on (``on``), and whether the reasoner classified it as SupportedObject.
    support: str | None = None
    supported: bool = False

    def __hash__(self) -> int:
        return hash((self.name, self.iri))

    def size(self, prop: str) -> float | None:
        """The size property ``prop`` [m], or None when the object has none."""
        return self.sizes.get(prop)

    @property
    def type_names(self) -> frozenset[str]:
        """Its classes as designator ``(type ...)`` words: ``'cutting-board'``, ..."""
        return frozenset(class_type_name(c.rpartition(":")[2]) for c in self.classes)


@dataclass(frozen=True)
class KnowledgeBase(_FrozenMappings):
    """The compiled snapshot of one ontology file.

    * ``actions``: canonical name → :class:`ActionInfo`.
    * ``phrases``: normalised phrase → ``(action name, Mode)``.
    * ``objects``: frame name (``'spatula'``, ``'spatula.blade'``) → :class:`ObjectInfo`.
    * ``axes``: axis name → :class:`AxisInfo`.
    * ``size_properties``: the size functions offset expressions may call.
    * ``source_path``, ``digest`` (sha256 of the file's bytes), ``compiler_version``.
    """

    actions: Mapping[str, ActionInfo]
    phrases: Mapping[str, tuple[str, Mode]]
    objects: Mapping[str, ObjectInfo]
    axes: Mapping[str, AxisInfo]
    size_properties: tuple[str, ...]
    source_path: str
    digest: str
    compiler_version: str
    ontology_iri: str = ""

    def __hash__(self) -> int:
        return hash((self.digest, self.compiler_version, self.source_path))

    # -- lookups ------------------------------------------------------------------------------
    def lookup_phrase(self, text: str) -> tuple[ActionInfo, Mode]:
        """The action and monitoring mode a phrase names (``'Keep-Above'`` → over, keep).

        Raises :class:`UnknownNameError` listing the known phrases (and close matches).
        """
        entry = self.phrases.get(normalize_phrase(text))
        if entry is None:
            raise UnknownNameError("action", text, self.phrases)
        name, mode = entry
        return self.actions[name], mode

    def action(self, name: str) -> ActionInfo:
        """An action by canonical name; raises :class:`UnknownNameError`."""
        info = self.actions.get(name) or self.actions.get(normalize_phrase(name))
        if info is None:
            raise UnknownNameError("action", name, self.actions)
        return info

    def object(self, name: str) -> ObjectInfo:
        """An object or part by frame name (case, ``_`` and ``-`` are not significant).

        Raises :class:`UnknownNameError` listing the known frames.
        """
        info = self.objects.get(name)
        if info is not None:
            return info
        wanted = normalize_name(name)
        for info in self.objects.values():
            if normalize_name(info.name) == wanted:
                return info
        raise UnknownNameError("object", name, self.objects)

    def objects_of_type(self, type_name: str) -> tuple[ObjectInfo, ...]:
        """Objects whose name or one of whose classes is ``type_name`` (``'cutting-board'``,
        ``'CuttingBoard'``, ``'Spatula'`` all match their class)."""
        wanted_name = normalize_name(type_name)
        wanted_type = class_type_name(type_name)
        return tuple(
            info
            for info in self.objects.values()
            if normalize_name(info.name) == wanted_name or wanted_type in info.type_names
        )

    def axis(self, name: str) -> AxisInfo:
        info = self.axes.get(name)
        if info is None:
            raise UnknownNameError("axis", name, self.axes)
        return info

    # -- summaries ----------------------------------------------------------------------------
    def stats(self) -> dict[str, int]:
        """Counts: actions, phrases (synonyms), objects (frames, parts included), parts, rules,
        force actions, axes."""
        return {
            "actions": len(self.actions),
            "phrases": len(self.phrases),
            "objects": len(self.objects),
            "parts": sum(1 for o in self.objects.values() if o.part_of is not None),
            "rules": sum(len(a.rules) for a in self.actions.values()),
            "force_actions": sum(1 for a in self.actions.values() if a.is_force),
            "axes": len(self.axes),
        }

    def with_source(self, source_path: str) -> KnowledgeBase:
        """The same snapshot, reporting ``source_path`` as where it was loaded from."""
        return dataclasses.replace(self, source_path=source_path)
