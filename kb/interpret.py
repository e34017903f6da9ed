"""Instruction (triple or CRAM designator) → :class:`SymbolicConstraint`, or why not.

Completes what the instruction leaves out from the knowledge base and the context (SPEC §2):
the tool in hand when no tool is named, the action's inferred default second object
(``world``) for one-object actions. What cannot be completed is :class:`Ignored` with a
reason; :func:`interpret` never raises for a bad instruction.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from symbolink.core import Ignored, Mode, SymbolicConstraint, UnknownNameError
from symbolink.core.designator import (
    NO_SPAN,
    Binding,
    Designator,
    Form,
    NamedInstruction,
    Node,
    Perform,
    Plan,
    Property,
    String,
    Symbol,
    Triple,
    Variable,
)

from .names import normalize_name, normalize_phrase
from .snapshot import ActionInfo, KnowledgeBase, ObjectInfo

#: Properties of an action designator whose value is the place or thing the tool is related
#: to: a location designator ``(a location (under pancake))`` or an object.
LOCATION_KEYS = ("destination", "location", "target")


@dataclass(frozen=True, slots=True)
class Context:
    """What the situation supplies: the tool in hand (frame name) when none is named."""

    tool_in_hand: str | None = None

    @classmethod
    def of_plan(cls, plan: Plan) -> Context:
        """The plan's ``(context (tool X))``."""
        return cls(tool_in_hand=plan.context_value("tool"))


class _Skip(Exception):
    """Internal: the instruction is ignored, for ``reason``."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def interpret(
    item: NamedInstruction, kb: KnowledgeBase, context: Context | None = None
) -> SymbolicConstraint | Ignored:
    """The symbolic constraint an instruction describes, or :class:`Ignored` saying why not.

    * Triple ``('move under', 'spatula', 'pancake')``: the phrase gives action and mode.
    * ``(perform (an action ...))`` or ``(an action ...)``: the phrase is the ``(type ...)``
      (hyphens read as spaces) followed by the relation of its ``(destination ...)`` /
      ``(location ...)`` / ``(target ...)`` location, e.g. ``push`` + ``(under pancake)`` →
      ``push under`` with object ``pancake``; the tool is ``(object ...)``.
    """
    context = context or Context()
    instruction = item.instruction
    span = item.span if item.span.line else getattr(instruction, "span", NO_SPAN)
    try:
        if isinstance(instruction, Triple):
            phrase, tool, obj = instruction.action, instruction.tool, instruction.object
            located_by = "the triple"
        else:
            phrase, tool, obj = _read_designator(instruction, kb)
            located_by = "the designator"
        action, mode = _lookup(kb, phrase)
        tool_info = _tool(kb, tool, context, action)
        obj_info = _reference(kb, obj, action, tool_info, located_by)
        if tool_info.name == obj_info.name:
            raise _Skip(f"{action.name!r} relates {tool_info.name!r} to itself; name two objects")
    except _Skip as skip:
        return Ignored(_text(item), skip.reason, span=span)
    return SymbolicConstraint(
        action=action.name,
        tool=tool_info.name,
        object=obj_info.name,
        mode=mode,
        name=item.name,
        priority=item.priority,
        text=_text(item),
        span=span,
    )


# -- completion ------------------------------------------------------------------------------
def _lookup(kb: KnowledgeBase, phrase: str) -> tuple[ActionInfo, Mode]:
    try:
        return kb.lookup_phrase(phrase)
    except UnknownNameError as error:
        raise _Skip(error.message) from None


def _known_object(kb: KnowledgeBase, name: str) -> ObjectInfo:
    try:
        return kb.object(name)
    except UnknownNameError as error:
        raise _Skip(error.message) from None


def _tool(kb: KnowledgeBase, tool: str | None, context: Context, action: ActionInfo) -> ObjectInfo:
    if tool is None:
        tool = context.tool_in_hand
        if tool is None:
            raise _Skip(
                f"{action.name!r} names no tool and there is no tool in hand; name one, or "
                "give the plan (context (tool NAME))"
            )
    return _known_object(kb, tool)


def _reference(
    kb: KnowledgeBase, obj: str | None, action: ActionInfo, tool: ObjectInfo, located_by: str
) -> ObjectInfo:
    if obj is None:
        if action.default_object is None:
            raise _Skip(
                f"{action.name!r} relates two objects, but {located_by} names only the tool "
                f"{tool.name!r}; name the second object"
            )
        obj = action.default_object
    return _known_object(kb, obj)


# -- designators -----------------------------------------------------------------------------
def _read_designator(
    instruction: Perform | Designator, kb: KnowledgeBase
) -> tuple[str, str | None, str | None]:
    """``(phrase, tool, object)`` of an action designator; tool/object None when absent."""
    designator = instruction.action if isinstance(instruction, Perform) else instruction
    if not isinstance(designator, Designator) or designator.kind != "action":
        raise _Skip(
            f"{_describe(designator)} is not an action designator; only (an action ...) or "
            "(perform (an action ...)) describes a constraint"
        )
    type_words = _type_words(designator)
    bindings = dict(_bindings(designator))
    tool = None
    tool_property = designator.get("object")
    if tool_property is not None:
        tool = _frame_of(_single_value(tool_property, "object"), kb, bindings, "tool")
    for prop in designator.properties:
        if prop.key not in LOCATION_KEYS:
            continue
        place = _resolve(_single_value(prop, prop.key), bindings)
        if isinstance(place, Designator) and place.kind == "location":
            phrase, obj = _located(type_words, place, kb, bindings)
            return phrase, tool, obj
        return type_words, tool, _frame_of(place, kb, bindings, prop.key)
    return type_words, tool, None


def _type_words(designator: Designator) -> str:
    prop = designator.get("type")
    if prop is None:
        raise _Skip("the action designator has no (type ...), so it names no action")
    value = _single_value(prop, "type")
    if isinstance(value, Symbol | String):
        return normalize_phrase(value.name if isinstance(value, Symbol) else value.value)
    raise _Skip(f"the action's (type ...) must be a word, not {_describe(value)}")


def _located(
    type_words: str, place: Designator, kb: KnowledgeBase, bindings: dict[str, Node]
) -> tuple[str, str]:
    """The phrase ``type + relation`` and the related object of a location designator; the
    first relation that makes a known phrase wins."""
    relations = [p for p in place.properties if p.values]
    if not relations:
        raise _Skip("the location designator has no relation such as (under pancake)")
    # the first relation that makes a known phrase; else the first, reported as unknown
    chosen = next(
        (p for p in relations if f"{type_words} {normalize_phrase(p.key)}" in kb.phrases),
        relations[0],
    )
    phrase = f"{type_words} {normalize_phrase(chosen.key)}"
    return phrase, _frame_of(_single_value(chosen, chosen.key), kb, bindings, chosen.key)


def _frame_of(node: Node, kb: KnowledgeBase, bindings: dict[str, Node], role: str) -> str:
    """The frame name an object reference denotes: a symbol, ``(an object (name X))``,
    ``(an object (type T))`` or ``(an object-part (part-of X) (type T))``."""
    node = _resolve(node, bindings)
    if isinstance(node, Symbol):
        return node.name
    if isinstance(node, String):
        return node.value
    if isinstance(node, Designator) and node.kind == "object":
        return _object_designator(node, kb, bindings)
    if isinstance(node, Designator) and node.kind == "object-part":
        return _part_designator(node, kb, bindings)
    raise _Skip(f"the {role} must be an object, not {_describe(node)}")


def _object_designator(node: Designator, kb: KnowledgeBase, bindings: dict[str, Node]) -> str:
    name = node.get("name")
    if name is not None:
        return _frame_of(_single_value(name, "name"), kb, bindings, "object name")
    kind = node.get("type")
    if kind is None:
        raise _Skip("(an object ...) needs (name ...) or (type ...) to say which object")
    type_name = _frame_of(_single_value(kind, "type"), kb, bindings, "object type")
    matches = kb.objects_of_type(type_name)
    exact = [m for m in matches if normalize_name(m.name) == normalize_name(type_name)]
    if exact:
        return exact[0].name
    if len(matches) == 1:
        return matches[0].name
    if not matches:
        known = sorted({t for o in kb.objects.values() for t in o.type_names})
        raise _Skip(UnknownNameError("object type", type_name, known).message)
    names = ", ".join(repr(m.name) for m in matches)
    raise _Skip(f"(an object (type {type_name})) is ambiguous: it matches {names}; say (name ...)")


def _part_designator(node: Designator, kb: KnowledgeBase, bindings: dict[str, Node]) -> str:
    whole_property = node.get("part-of")
    kind = node.get("type")
    if whole_property is None or kind is None:
        raise _Skip("(an object-part ...) needs (part-of OBJECT) and (type PART)")
    whole = _known_object(
        kb, _frame_of(_single_value(whole_property, "part-of"), kb, bindings, "whole")
    )
    part_type = _frame_of(_single_value(kind, "type"), kb, bindings, "part type")
    frame = whole.parts.get(normalize_name(part_type))
    if frame is None:
        has = ", ".join(f"{t!r} ({f})" for t, f in whole.parts.items()) or "none"
        raise _Skip(f"{whole.name!r} has no part of type {part_type!r}; its parts: {has}")
    return frame


# -- small helpers ---------------------------------------------------------------------------
def _single_value(prop: Property, key: str) -> Node:
    if len(prop.values) != 1:
        raise _Skip(f"({key} ...) must hold exactly one value, it holds {len(prop.values)}")
    return prop.values[0]


def _resolve(node: Node, bindings: dict[str, Node]) -> Node:
    """Follow ``?var = value`` bindings to the value (a variable bound elsewhere in the same
    designator counts)."""
    seen = set()
    while True:
        if isinstance(node, Binding):
            node = node.value
        elif isinstance(node, Variable):
            if node.name in seen or node.name not in bindings:
                raise _Skip(f"the variable ?{node.name} is not bound to a value")
            seen.add(node.name)
            node = bindings[node.name]
        else:
            return node


def _bindings(node: Node) -> Iterator[tuple[str, Node]]:
    if isinstance(node, Binding):
        yield node.variable.name, node.value
        yield from _bindings(node.value)
    elif isinstance(node, Designator):
        for prop in node.properties:
            yield from _bindings(prop)
    elif isinstance(node, Property):
        for value in node.values:
            yield from _bindings(value)
    elif isinstance(node, Form):
        for value in node.args:
            yield from _bindings(value)
    elif isinstance(node, Perform):
        yield from _bindings(node.action)


def _describe(node: object) -> str:
    if isinstance(node, Designator):
        return f"({node.quantifier} {node.kind} ...)"
    if isinstance(node, Form):
        return f"({node.head} ...)"
    if isinstance(node, Perform):
        return "(perform ...)"
    return type(node).__name__.lower()


def _text(item: NamedInstruction) -> str:
    if item.text:
        return item.text
    try:
        from symbolink.grammar import format_instruction
    except ImportError:  # pragma: no cover - the grammar layer is part of symbolink
        return repr(item.instruction)
    return format_instruction(item.instruction)
