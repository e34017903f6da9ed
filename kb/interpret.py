"""Instruction (triple or CRAM designator) → :class:`SymbolicConstraint`, or why not.

Completes what the instruction leaves out from the knowledge base and the context (SPEC §2):
the tool in hand when no tool is named, the action's inferred default second object
(``world``) for one-object actions. What cannot be completed is :class:`Ignored` with a
reason; :func:`interpret` never raises for a bad instruction.
"""

from __future__ import annotations

from dataclasses import dataclass

from symbolink.core import Ignored, Mode, SymbolicConstraint, UnknownNameError
from symbolink.core.designator import NO_SPAN, NamedInstruction, Plan

from .bindings import Skip
from .reading import known_object, read_instruction
from .snapshot import ActionInfo, KnowledgeBase, ObjectInfo


@dataclass(frozen=True, slots=True)
class Context:
    """What the situation supplies: the tool in hand (frame name) when none is named."""

    tool_in_hand: str | None = None

    @classmethod
    def of_plan(cls, plan: Plan) -> Context:
        """The plan's ``(context (tool X))``."""
        return cls(tool_in_hand=plan.context_value("tool"))


def interpret(
    item: NamedInstruction, kb: KnowledgeBase, context: Context | None = None
) -> SymbolicConstraint | Ignored:
    """The symbolic constraint an instruction describes, or :class:`Ignored` saying why not.

    * Triple ``('move under', 'spatula', 'pancake')``: the phrase gives action and mode.
    * ``(perform (an action ...))``, ``(an action ...)`` or ``(a motion ...)``, keys and words
      compared as Lisp compares symbols (``(:type :push)`` = ``(type push)``): the phrase is
      the ``(type ...)`` (hyphens read as spaces) followed by the relation of its
      ``(destination ...)`` / ``(location ...)`` / ``(target ...)`` location, e.g. ``push`` +
      ``(under pancake)`` → ``push under`` with object ``pancake``. The tool is ``(tool ...)``
      when named, else ``(object ...)``; with a ``(tool ...)``, the ``(object ...)`` is the
      second object of a two-object action that has no location (a one-object action relates
      the tool to its default object, ``world``, as in the paper's ``('flip', 'spatula')``).
    * Any other designator (a location, an object) and a type no phrase starts with are
      ignored, saying which.
    """
    context = context or Context()
    instruction = item.instruction
    span = item.span if item.span.line else getattr(instruction, "span", NO_SPAN)
    try:
        reading = read_instruction(instruction, kb)
        action, mode = _lookup(kb, reading.phrase, reading.kind)
        obj = reading.related
        if obj is None and reading.acted_on is not None and action.needs_second_object:
            obj = reading.acted_on()
        tool_info = _tool(kb, reading.tool, context, action)
        obj_info = _reference(kb, obj, action, tool_info, reading.located_by)
        if tool_info.name == obj_info.name:
            raise Skip(f"{action.name!r} relates {tool_info.name!r} to itself; name two objects")
    except Skip as skip:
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
        hard=item.hard,
    )


# -- completion ------------------------------------------------------------------------------
def _lookup(kb: KnowledgeBase, phrase: str, kind: str = "action") -> tuple[ActionInfo, Mode]:
    try:
        return kb.lookup_phrase(phrase)
    except UnknownNameError:
        raise Skip(UnknownNameError(kind, phrase, kb.phrases).message) from None


def _tool(kb: KnowledgeBase, tool: str | None, context: Context, action: ActionInfo) -> ObjectInfo:
    if tool is None:
        tool = context.tool_in_hand
        if tool is None:
            raise Skip(
                f"{action.name!r} names no tool and there is no tool in hand; name one, or "
                "give the plan (context (tool NAME))"
            )
    return known_object(kb, tool)


def _reference(
    kb: KnowledgeBase, obj: str | None, action: ActionInfo, tool: ObjectInfo, located_by: str
) -> ObjectInfo:
    if obj is None:
        if action.default_object is None:
            raise Skip(
                f"{action.name!r} relates two objects, but {located_by} names only the tool "
                f"{tool.name!r}; name the second object"
            )
        obj = action.default_object
    return known_object(kb, obj)


def _text(item: NamedInstruction) -> str:
    if item.text:
        return item.text
    try:
        from symbolink.grammar import format_instruction
    except ImportError:  # pragma: no cover - the grammar layer is part of symbolink
        return repr(item.instruction)
    return format_instruction(item.instruction)
