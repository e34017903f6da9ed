"""The syntax tree of designator text: CRAM designators, triples and plans.

Produced by ``symbolink.grammar``; read by ``symbolink.kb``. Every node carries the
:class:`Span` it came from so that messages can point at a line and column.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .quick_init import quick_init


@quick_init
@dataclass(frozen=True, slots=True)
class Span:
    """Where a node came from: 1-based line and column of its first and last character."""

    line: int
    column: int
    end_line: int
    end_column: int


NO_SPAN = Span(0, 0, 0, 0)


@quick_init
@dataclass(frozen=True, slots=True)
class Symbol:
    """A bare word such as ``spatula`` or ``object-part`` (hyphens kept as written)."""

    name: str
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class Number:
    value: float
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class String:
    """A quoted string, quotes removed and escapes resolved."""

    value: str
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class Variable:
    """A logic variable such as ``?loc`` (``name`` without the question mark)."""

    name: str
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class Binding:
    """``?loc = (a location ...)``: a variable bound to a value where it is written."""

    variable: Variable
    value: Node
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class Property:
    """``(key value ...)`` inside a designator, e.g. ``(type push)`` or ``(under pancake)``.

    ``key`` is written as in the text: ``type``, CRAM's keyword ``:type``, or a variable key
    such as ``?target`` (its question mark kept), whose key is only known at run time.
    """

    key: str
    values: tuple[Node, ...]
    span: Span = field(default=NO_SPAN, compare=False)

    @property
    def value(self) -> Node | None:
        """The single value, or None when the property has none or several."""
        return self.values[0] if len(self.values) == 1 else None


@quick_init
@dataclass(frozen=True, slots=True)
class Designator:
    """``(an action ...)``, ``(a motion ...)``, ``(an object ...)``, ``(a location ...)``, ...

    ``quantifier`` is ``a``/``an``/``the`` and ``kind`` is ``action``, ``object``, ... in lower
    case, without the package qualifier CRAM may write (``(desig:an action ...)``).
    """

    quantifier: str
    kind: str
    properties: tuple[Property, ...]
    span: Span = field(default=NO_SPAN, compare=False)

    def get(self, key: str) -> Property | None:
        """The first property named ``key`` (hyphens and case as written), or None."""
        return next((p for p in self.properties if p.key == key), None)


@quick_init
@dataclass(frozen=True, slots=True)
class Form:
    """Any other list: ``(and ...)``, ``(pose spatula ?loc)``, ``(succeeds ...)``."""

    head: str
    args: tuple[Node, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class DataList:
    """A list that does not start with a symbol: ``(?x ?y 0)``, ``((0.5 -0.5 1.5) (0 0 0 1))``,
    ``()``, ``("a" "b")`` — a value, never an instruction."""

    items: tuple[Node, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class Perform:
    """``(perform (an action ...))``: the instruction a planner hands to the executive."""

    action: Designator
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class Triple:
    """The paper's compact constraint ``('move under', 'spatula', 'pancake')``.

    ``tool`` or ``object`` is None when the triple leaves it out.
    """

    action: str
    tool: str | None = None
    object: str | None = None
    span: Span = field(default=NO_SPAN, compare=False)


Node = (
    Symbol
    | Number
    | String
    | Variable
    | Binding
    | Property
    | Designator
    | Form
    | DataList
    | Perform
    | Triple
)

#: What one instruction of a plan may be.
Instruction = Perform | Designator | Triple


@quick_init
@dataclass(frozen=True, slots=True)
class NamedInstruction:
    """One instruction of a step.

    ``name`` is its name in the plan (None for an unnamed inline one); ``priority`` is its level
    in the step's hierarchy (0 = highest; a higher number runs in the null space of lower ones);
    ``hard``: its position ranges are hard inequalities in the controller's QP mode
    (``(hard member ...)``); ``text`` is the source text it was read from.
    """

    instruction: Instruction
    name: str | None = None
    priority: int = 0
    text: str = field(default="", compare=False)
    span: Span = field(default=NO_SPAN, compare=False)
    hard: bool = field(default=False, kw_only=True)


@quick_init
@dataclass(frozen=True, slots=True)
class Step:
    """A named set of instructions executed together; complete when all hold."""

    name: str
    instructions: tuple[NamedInstruction, ...]
    span: Span = field(default=NO_SPAN, compare=False)


@quick_init
@dataclass(frozen=True, slots=True)
class Plan:
    """An ordered sequence of steps, with an optional context such as the tool in hand.

    Text with bare instructions and no ``(plan ...)`` is read as a plan with one step, ``main``.
    """

    name: str
    steps: tuple[Step, ...]
    context: tuple[tuple[str, str], ...] = ()
    span: Span = field(default=NO_SPAN, compare=False)

    def context_value(self, key: str) -> str | None:
        return next((v for k, v in self.context if k == key), None)
