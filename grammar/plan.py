"""Read the parsed top-level items as a :class:`Plan`.

Either one ``(plan NAME clause...)`` form, with clauses ``(context (key value) ...)``,
``(constraint NAME instruction)`` and ``(step NAME member ...)`` where a member is a constraint
name, an inline instruction, ``(hard member ...)`` (the members' position ranges are hard in the
controller's QP mode) or ``(priority N member ...)`` (whose members may be ``(hard ...)`` forms);
or bare instructions, read as the plan ``main`` with the single step ``main``.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

from symbolink.core import MAX_PRIORITY, UnknownNameError
from symbolink.core.designator import (
    Designator,
    Form,
    Instruction,
    NamedInstruction,
    Node,
    Number,
    Perform,
    Plan,
    Span,
    Step,
    String,
    Symbol,
    Triple,
)

from .designator import describe
from .errors import Located

#: What an instruction may look like, for messages.
INSTRUCTION_HINT = (
    "(perform (an action ...)), (an action ...) or a triple such as ('lift', 'spatula')"
)
CLAUSES = ("(context ...)", "(constraint NAME instruction)", "(step NAME member ...)")
#: Name of the plan and of its single step when the text holds bare instructions.
MAIN = "main"


@dataclass(frozen=True)
class SourceText:
    """The text being read, able to cut out the exact slice a :class:`Span` covers."""

    text: str
    _line_starts: list[int] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        starts = [0]
        find = self.text.find
        index = find("\n")
        while index >= 0:
            starts.append(index + 1)
            index = find("\n", index + 1)
        self._line_starts.extend(starts)

    def offset(self, line: int, column: int) -> int:
        return self._line_starts[line - 1] + column - 1

    def slice(self, span: Span) -> str:
        start = self.offset(span.line, span.column)
        return self.text[start : self.offset(span.end_line, span.end_column) + 1]

    def position(self, offset: int) -> tuple[int, int]:
        line = bisect.bisect_right(self._line_starts, offset)
        return line, offset - self._line_starts[line - 1] + 1


def _at(node: Node, message: str, expected: tuple[str, ...] = ()) -> Located:
    return Located(message, node.span.line, node.span.column, expected)


def _instruction(node: Node) -> Instruction:
    """A designator of any kind is read as an instruction: the knowledge base translates an
    action or motion and reports any other kind (a location, an object) as ignored."""
    if isinstance(node, Perform | Triple | Designator):
        return node
    raise _at(node, f"{describe(node)} is not an instruction; expected {INSTRUCTION_HINT}")


def _joined(first: Span, last: Span) -> Span:
    return Span(first.line, first.column, last.end_line, last.end_column)


def read_plan(items: list[Node], source: SourceText) -> Plan:
    """The plan the top-level ``items`` describe (see the module's docstring)."""
    plans = [item for item in items if isinstance(item, Form) and item.head == "plan"]
    if plans:
        first = plans[0]
        for item in items:
            if item is first:
                continue
            if item in plans:
                raise _at(
                    item,
                    f"a text holds at most one (plan ...); the first is at line {first.span.line}",
                )
            raise _at(
                item,
                "bare instructions cannot be mixed with a (plan ...); "
                "define this one with (constraint NAME instruction) or write it inside a step",
            )
        return _PlanReader(first, source).read()
    if not items:
        raise Located(
            f"the text holds no instructions; expected {INSTRUCTION_HINT} or (plan ...)", 0, 0
        )
    instructions = tuple(
        NamedInstruction(_instruction(item), None, 0, source.slice(item.span), item.span)
        for item in items
    )
    span = _joined(items[0].span, items[-1].span)
    return Plan(MAIN, (Step(MAIN, instructions, span),), (), span)


def _name(node: Node | None, owner: Form, example: str) -> str:
    if isinstance(node, Symbol):
        return node.name
    where = owner if node is None else node
    found = "nothing" if node is None else describe(node)
    message = f"({owner.head} ...) needs a name after '{owner.head}', e.g. {example}; found {found}"
    raise _at(where, message, ("SYMBOL",))


class _PlanReader:
    """Reads one ``(plan ...)`` form; names are resolved after all clauses are seen."""

    def __init__(self, form: Form, source: SourceText) -> None:
        self.form = form
        self.source = source
        self.context: list[tuple[str, str]] = []
        self.context_spans: dict[str, Span] = {}
        self.constraints: dict[str, NamedInstruction] = {}
        self.steps: list[Form] = []
        self.step_names: dict[str, Span] = {}

    def read(self) -> Plan:
        form = self.form
        name = _name(form.args[0] if form.args else None, form, "(plan pancake-flipping ...)")
        for clause in form.args[1:]:
            head = clause.head if type(clause) is Form else None
            if head == "context":
                self._context(clause)
            elif head == "constraint":
                self._constraint(clause)
            elif head == "step":
                self._declare_step(clause)
            else:
                raise _at(
                    clause,
                    f"inside (plan {name} ...) expected one of: {', '.join(CLAUSES)}; "
                    f"found {describe(clause)}",
                    CLAUSES,
                )
        if not self.steps:
            raise _at(form, f"plan {name!r} has no steps; add (step NAME member ...)", CLAUSES[2:])
        steps = tuple(self._step(step) for step in self.steps)
        return Plan(name, steps, tuple(self.context), form.span)

    def _context(self, clause: Form) -> None:
        for entry in clause.args:
            if type(entry) is not Form or len(entry.args) != 1:
                raise _at(
                    entry,
                    f"a context entry is (key value), e.g. (tool spatula); found {describe(entry)}",
                )
            value = entry.args[0]
            if isinstance(value, Symbol):
                text = value.name
            elif isinstance(value, String):
                text = value.value
            elif isinstance(value, Number):
                text = str(value.value)
            else:
                raise _at(
                    value, f"a context value is a name, string or number; found {describe(value)}"
                )
            if entry.head in self.context_spans:
                first = self.context_spans[entry.head]
                raise _at(
                    entry, f"context key {entry.head!r} is given twice; first at line {first.line}"
                )
            self.context_spans[entry.head] = entry.span
            self.context.append((entry.head, text))

    def _constraint(self, clause: Form) -> None:
        name = _name(clause.args[0] if clause.args else None, clause, "(constraint cp ('lift',))")
        if len(clause.args) != 2:
            where = clause.args[2] if len(clause.args) > 2 else clause
            raise _at(
                where,
                f"(constraint {name} ...) takes one instruction after the name; "
                f"found {len(clause.args) - 1}",
            )
        if name in self.constraints:
            first = self.constraints[name].span
            raise _at(
                clause.args[0],
                f"constraint {name!r} is defined twice; "
                f"first at line {first.line}, column {first.column}",
            )
        node = clause.args[1]
        self.constraints[name] = NamedInstruction(
            _instruction(node), name, 0, self.source.slice(node.span), node.span
        )

    def _declare_step(self, clause: Form) -> None:
        name = _name(clause.args[0] if clause.args else None, clause, "(step approach cp ch)")
        if name in self.step_names:
            first = self.step_names[name]
            raise _at(clause.args[0], f"step {name!r} is defined twice; first at line {first.line}")
        if len(clause.args) == 1:
            raise _at(
                clause,
                f"step {name!r} is empty; list constraint names or instructions after its name",
            )
        self.step_names[name] = clause.span
        self.steps.append(clause)

    def _step(self, clause: Form) -> Step:
        name = clause.args[0].name  # checked by _declare_step
        members: list[NamedInstruction] = []
        seen: dict[str, Span] = {}
        for member in clause.args[1:]:
            if type(member) is Form and member.head == "priority":
                self._priority(member, members, seen)
            elif type(member) is Form and member.head == "hard":
                self._hard(member, 0, members, seen)
            else:
                members.append(self._member(member, 0, seen))
        return Step(name, tuple(members), clause.span)

    def _hard(
        self, form: Form, priority: int, members: list[NamedInstruction], seen: dict[str, Span]
    ) -> None:
        if not form.args:
            raise _at(form, "(hard) lists no members; write (hard member ...)")
        for member in form.args:
            if type(member) is Form and member.head in ("hard", "priority"):
                raise _at(
                    member,
                    f"({member.head} ...) cannot stand inside (hard ...); write "
                    "(priority N (hard member ...)) for hard members on level N",
                )
            members.append(self._member(member, priority, seen, hard=True))

    def _priority(self, form: Form, members: list[NamedInstruction], seen: dict[str, Span]) -> None:
        level = form.args[0] if form.args else None
        if (
            not isinstance(level, Number)
            or not isinstance(level.value, int)
            or not 0 <= level.value <= MAX_PRIORITY
        ):
            where = form if level is None else level
            raise _at(
                where,
                f"(priority N member ...) needs a whole number 0 <= N <= {MAX_PRIORITY} first "
                "(0 = highest); "
                f"found {'nothing' if level is None else describe(level)}",
                ("NUMBER",),
            )
        if len(form.args) == 1:
            raise _at(form, f"(priority {level.value}) lists no members")
        for member in form.args[1:]:
            if type(member) is Form and member.head == "priority":
                raise _at(member, "(priority ...) forms do not nest; list them side by side")
            if type(member) is Form and member.head == "hard":
                self._hard(member, level.value, members, seen)
                continue
            members.append(self._member(member, level.value, seen))

    def _member(
        self, member: Node, priority: int, seen: dict[str, Span], hard: bool = False
    ) -> NamedInstruction:
        if isinstance(member, Symbol):
            name = member.name
            named = self.constraints.get(name)
            if named is None:
                if self.constraints:
                    message = UnknownNameError("constraint", name, self.constraints).message
                else:
                    message = (
                        f"unknown constraint {name!r}; the plan defines none: add "
                        f"(constraint {name} instruction) or write the instruction inline"
                    )
                raise _at(member, message, tuple(sorted(self.constraints)))
            if name in seen:
                raise _at(member, f"constraint {name!r} is listed twice in this step")
            seen[name] = member.span
            return NamedInstruction(
                named.instruction, name, priority, named.text, named.span, hard=hard
            )
        instruction = _instruction(member)
        return NamedInstruction(
            instruction, None, priority, self.source.slice(member.span), member.span, hard=hard
        )
