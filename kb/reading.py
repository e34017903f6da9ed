"""Read an action or motion designator: its action phrase, its tool and its related object.

CRAM's spellings count as the same words (keys and words compared as Common Lisp compares
symbols: ``(:type :push)`` is ``(type push)``); a designator of any other kind, a type no phrase
starts with, an unbound variable and the like raise :class:`Skip` with the reason, which
:func:`symbolink.kb.interpret.interpret` reports as ignored.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from symbolink.core import UnknownNameError
from symbolink.core.designator import (
    Designator,
    Instruction,
    Node,
    Perform,
    Property,
    String,
    Symbol,
    Triple,
    Variable,
)
from symbolink.grammar import bare_name, describe

from .bindings import Skip, follow, resolve, variable_bindings
from .names import normalize_name, normalize_phrase
from .snapshot import KnowledgeBase, ObjectInfo

#: Properties of an action designator whose value is the place or thing the tool is related
#: to: a location designator ``(a location (under pancake))`` or an object.
LOCATION_KEYS = ("destination", "location", "target")
#: Designator kinds that describe a movement; any other kind is reported as no instruction.
ACTING_KINDS = ("action", "motion")


def known_object(kb: KnowledgeBase, name: str) -> ObjectInfo:
    """The object or part ``name``; :class:`Skip` listing the known ones when there is none."""
    try:
        return kb.object(name)
    except UnknownNameError as error:
        raise Skip(error.message) from None


@dataclass(frozen=True, slots=True)
class Reading:
    """What an action or motion designator names: the action phrase, the tool (None when
    absent), the related object from its location (None when absent) and, when a ``(tool ...)``
    is named, the ``(object ...)`` acted on, resolved only if the action needs it."""

    phrase: str
    tool: str | None
    related: str | None
    acted_on: Callable[[], str] | None = None
    kind: str = "action"
    located_by: str = "the designator"


def read_instruction(instruction: Instruction, kb: KnowledgeBase) -> Reading:
    """What a triple or an action/motion designator names (see :func:`interpret
    <symbolink.kb.interpret.interpret>`); raises :class:`Skip` saying why it names nothing."""
    if isinstance(instruction, Triple):
        return Reading(
            instruction.action, instruction.tool, instruction.object, located_by="the triple"
        )
    return _read_designator(instruction, kb)


def _read_designator(instruction: Perform | Designator, kb: KnowledgeBase) -> Reading:
    """The reading of an action or motion designator (see :func:`interpret`)."""
    designator = instruction.action if isinstance(instruction, Perform) else instruction
    if not isinstance(designator, Designator) or designator.kind not in ACTING_KINDS:
        what = (
            f"{_article(designator.kind)} {designator.kind} designator"
            if isinstance(designator, Designator)
            else describe(designator)
        )
        raise Skip(
            f"{what} is not an instruction; only (an action ...), (a motion ...) or "
            "(perform ...) describes a constraint"
        )
    type_words = _type_words(designator)
    _check_verb(kb, type_words, designator.kind)
    bindings = variable_bindings(designator)
    tool_property = _get(designator, "tool")
    object_property = _get(designator, "object")
    acted_on = None
    if tool_property is not None:
        tool = _frame_of(_single_value(tool_property, "tool"), kb, bindings, "tool")
        if object_property is not None:
            value = _single_value(object_property, "object")
            acted_on = functools.partial(_frame_of, value, kb, bindings, "object")
    elif object_property is not None:
        tool = _frame_of(_single_value(object_property, "object"), kb, bindings, "tool")
    else:
        tool = None
    for prop in designator.properties:
        key = bare_name(prop.key)
        if key not in LOCATION_KEYS:
            continue
        place = resolve(_single_value(prop, key), bindings)
        if isinstance(place, Designator) and place.kind == "location":
            phrase, obj = _located(type_words, place, kb, bindings, designator.kind)
            return Reading(phrase, tool, obj, kind=designator.kind)
        return Reading(type_words, tool, _frame_of(place, kb, bindings, key), kind=designator.kind)
    return Reading(type_words, tool, None, acted_on, kind=designator.kind)


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


def _get(designator: Designator, key: str) -> Property | None:
    """The first property whose key is ``key`` as Lisp compares it (``:type``, ``TYPE``)."""
    return next((p for p in designator.properties if bare_name(p.key) == key), None)


def _word(node: Node) -> str | None:
    """The text of a symbol (package and keyword marker dropped) or a string; else None."""
    if isinstance(node, Symbol):
        return node.name.rpartition(":")[2]
    if isinstance(node, String):
        return node.value
    return None


def _type_words(designator: Designator) -> str:
    prop = _get(designator, "type")
    if prop is None:
        raise Skip(f"the {designator.kind} designator has no (type ...), so it names no action")
    value = _single_value(prop, "type")
    word = _word(value)
    if isinstance(value, Variable):
        raise Skip(
            f"the {designator.kind}'s (type ?{value.name}) is a variable, bound only when the "
            "planner runs; name the action"
        )
    if word is None:
        raise Skip(f"the {designator.kind}'s (type ...) must be a word, not {describe(value)}")
    return normalize_phrase(word)


def _check_verb(kb: KnowledgeBase, type_words: str, kind: str) -> None:
    """Ignore, naming the word, a type that is neither a phrase nor the start of one."""
    if type_words in kb.phrases or type_words in _phrase_starts(kb.phrases):
        return
    raise Skip(UnknownNameError(kind, type_words, kb.phrases).message)


#: The last phrase tables seen and the word sequences that start their phrases (one snapshot
#: serves many requests; a reload brings a new table).
_STARTS: dict[int, tuple[Mapping[str, object], frozenset[str]]] = {}


def _phrase_starts(phrases: Mapping[str, object]) -> frozenset[str]:
    """Every proper start of a phrase, in whole words: ``'move'`` for ``'move under'``
    (computed once per phrase table, not per request)."""
    entry = _STARTS.get(id(phrases))
    if entry is not None and entry[0] is phrases:
        return entry[1]
    starts = frozenset(
        " ".join(words[:n])
        for words in (p.split(" ") for p in phrases)
        for n in range(1, len(words))
    )
    if len(_STARTS) >= 8:
        _STARTS.clear()
    _STARTS[id(phrases)] = (phrases, starts)
    return starts


def _located(
    type_words: str, place: Designator, kb: KnowledgeBase, bindings: dict[str, Node], kind: str
) -> tuple[str, str]:
    """The phrase ``type + relation`` and the related object of a location designator; the
    first relation that makes a known phrase wins."""
    relations = [p for p in place.properties if p.values and not p.key.startswith("?")]
    if not relations:
        raise Skip("the location designator has no relation such as (under pancake)")

    def phrase_of(relation: Property) -> str:
        return f"{type_words} {normalize_phrase(bare_name(relation.key))}"

    # the first relation that makes a known phrase; else the first, reported as unknown
    # before its value is looked at (a CRAM (pose ?p) is a run-time variable)
    chosen = next((p for p in relations if phrase_of(p) in kb.phrases), relations[0])
    phrase = phrase_of(chosen)
    if phrase not in kb.phrases:
        raise Skip(UnknownNameError(kind, phrase, kb.phrases).message)
    return phrase, _frame_of(_single_value(chosen, chosen.key), kb, bindings, chosen.key)


def _frame_of(
    node: Node,
    kb: KnowledgeBase,
    bindings: dict[str, Node],
    role: str,
    through: frozenset[str] = frozenset(),
) -> str:
    """The frame name an object reference denotes: a symbol, ``(an object (name X))``,
    ``(an object (type T))`` or ``(an object-part (part-of X) (type T))``. ``through``: the
    variables whose values are being read (a designator that names one of them again is a
    cycle, which is a Skip, not an endless recursion)."""
    node, through = follow(node, bindings, through)
    word = _word(node)
    if word is not None:
        return word
    if isinstance(node, Designator) and node.kind == "object":
        return _object_designator(node, kb, bindings, through)
    if isinstance(node, Designator) and node.kind == "object-part":
        return _part_designator(node, kb, bindings, through)
    raise Skip(f"the {role} must be an object, not {describe(node)}")


def _object_designator(
    node: Designator, kb: KnowledgeBase, bindings: dict[str, Node], through: frozenset[str]
) -> str:
    name = _get(node, "name")
    if name is not None:
        return _frame_of(_single_value(name, "name"), kb, bindings, "object name", through)
    kind = _get(node, "type")
    if kind is None:
        raise Skip("(an object ...) needs (name ...) or (type ...) to say which object")
    type_name = _frame_of(_single_value(kind, "type"), kb, bindings, "object type", through)
    matches = kb.objects_of_type(type_name)
    exact = [m for m in matches if normalize_name(m.name) == normalize_name(type_name)]
    if exact:
        return exact[0].name
    if len(matches) == 1:
        return matches[0].name
    if not matches:
        known = sorted({t for o in kb.objects.values() for t in o.type_names})
        raise Skip(UnknownNameError("object type", type_name, known).message)
    names = ", ".join(repr(m.name) for m in matches)
    raise Skip(f"(an object (type {type_name})) is ambiguous: it matches {names}; say (name ...)")


def _part_designator(
    node: Designator, kb: KnowledgeBase, bindings: dict[str, Node], through: frozenset[str]
) -> str:
    whole_property = _get(node, "part-of")
    kind = _get(node, "type")
    if whole_property is None or kind is None:
        raise Skip("(an object-part ...) needs (part-of OBJECT) and (type PART)")
    whole = known_object(
        kb, _frame_of(_single_value(whole_property, "part-of"), kb, bindings, "whole", through)
    )
    part_type = _frame_of(_single_value(kind, "type"), kb, bindings, "part type", through)
    frame = whole.parts.get(normalize_name(part_type))
    if frame is None:
        has = ", ".join(f"{t!r} ({f})" for t, f in whole.parts.items()) or "none"
        raise Skip(f"{whole.name!r} has no part of type {part_type!r}; its parts: {has}")
    return frame


# -- small helpers ---------------------------------------------------------------------------
def _single_value(prop: Property, key: str) -> Node:
    if len(prop.values) != 1:
        raise Skip(f"({key} ...) must hold exactly one value, it holds {len(prop.values)}")
    return prop.values[0]
