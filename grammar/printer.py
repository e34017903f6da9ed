"""Print AST nodes and plans back as text that parses to an equal AST.

``format_instruction`` writes one instruction (long designators are broken over lines, one
property per line); ``format_plan`` writes a whole plan, as bare instructions when it is the
``main`` plan with one ``main`` step and nothing named, else as a ``(plan ...)`` form.
"""

from __future__ import annotations

import re

from symbolink.core.designator import (
    Binding,
    DataList,
    Designator,
    Form,
    NamedInstruction,
    Node,
    Number,
    Perform,
    Plan,
    Property,
    Step,
    String,
    Symbol,
    Triple,
    Variable,
)

from .designator import QUANTIFIERS, bare_name
from .errors import GrammarError
from .plan import MAIN

_SYMBOL = re.compile(r"(?:[^\W\d]|[:*<>!/])[\w:*<>!/+.\-]*\Z")
_VARIABLE = re.compile(r"\w[\w:*<>!/+.\-]*\Z")
#: Lines longer than this are broken, one designator property per line.
WIDTH = 88
#: The printer recurses per nesting level; deeper trees are refused with a GrammarError.
MAX_PRINT_DEPTH = 200


def _children(node: Node) -> tuple[Node, ...]:
    if isinstance(node, Binding):
        return (node.value,)
    if isinstance(node, Property):
        return node.values
    if isinstance(node, Form):
        return node.args
    if isinstance(node, DataList):
        return node.items
    if isinstance(node, Designator):
        return node.properties
    if isinstance(node, Perform):
        return (node.action,)
    return ()


def _check_depth(roots: list[Node]) -> None:
    """Refuse trees nested deeper than :data:`MAX_PRINT_DEPTH` (measured without recursion)."""
    stack = [(root, 1) for root in roots]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_PRINT_DEPTH:
            raise GrammarError(
                f"cannot print: the instruction is nested more than {MAX_PRINT_DEPTH} levels "
                "deep (the parser reads deeper trees only when its max_depth is raised)",
                source="<printer>",
            )
        stack.extend((child, depth + 1) for child in _children(node))


def _symbol(name: str, what: str = "symbol") -> str:
    if not _SYMBOL.match(name):
        raise GrammarError(
            f"cannot print {what} {name!r}: it is not a valid name", source="<printer>"
        )
    return name


def _string(value: str, quote: str = '"') -> str:
    escaped = value.replace("\\", "\\\\").replace(quote, "\\" + quote)
    escaped = escaped.replace("\n", "\\n").replace("\t", "\\t").replace("\r", "\\r")
    return f"{quote}{escaped}{quote}"


def _number(value: float) -> str:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise GrammarError(f"cannot print number {value!r}", source="<printer>")
    if isinstance(value, int):
        return str(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise GrammarError(f"cannot print non-finite number {value!r}", source="<printer>")
    return repr(value)


def _triple(triple: Triple) -> str:
    parts = [triple.action]
    if triple.object is not None:
        parts += [triple.tool or "", triple.object]
    elif triple.tool is not None:
        parts.append(triple.tool)
    if not triple.action.strip():
        raise GrammarError("cannot print a triple with an empty action", source="<printer>")
    inner = ", ".join(_string(p, "'") for p in parts)
    return f"({inner},)" if len(parts) == 1 else f"({inner})"


def _list(head: str, values: tuple[Node, ...], indent: int) -> str:
    return "(" + " ".join([head, *(_node(v, indent + 2) for v in values)]) + ")"


def _node(node: Node, indent: int = 0) -> str:
    """``node`` as text; ``indent`` is the column its first character will be printed at."""
    if isinstance(node, Symbol):
        return _symbol(node.name)
    if isinstance(node, Number):
        return _number(node.value)
    if isinstance(node, String):
        return _string(node.value)
    if isinstance(node, Variable):
        if not _VARIABLE.match(node.name):
            raise GrammarError(f"cannot print variable ?{node.name}", source="<printer>")
        return f"?{node.name}"
    if isinstance(node, Binding):
        if isinstance(node.value, Binding):
            raise GrammarError("cannot print a binding of a binding", source="<printer>")
        head = f"?{node.variable.name} = "
        return _node(node.variable) + " = " + _node(node.value, indent + len(head))
    if isinstance(node, Triple):
        return _triple(node)
    if isinstance(node, Property) and node.key.startswith("?"):
        return _list(_node(Variable(node.key[1:])), node.values, indent)
    if isinstance(node, Property | Form):
        head = node.key if isinstance(node, Property) else node.head
        if bare_name(head) in (*QUANTIFIERS, "perform"):
            raise GrammarError(f"cannot print a plain list headed {head!r}", source="<printer>")
        values = node.values if isinstance(node, Property) else node.args
        return _list(_symbol(head), values, indent)
    if isinstance(node, DataList):
        return _data_list(node, indent)
    if isinstance(node, Designator):
        return _designator(node, indent)
    if isinstance(node, Perform):
        return "(perform " + _designator(node.action, indent + 9) + ")"
    raise GrammarError(f"cannot print {type(node).__name__}", source="<printer>")


def _data_list(node: DataList, indent: int) -> str:
    """``(?x ?y 0)``; refused where it would read back as something else."""
    items = node.items
    first = items[0] if items else None
    if isinstance(first, Symbol):
        raise GrammarError("cannot print a data list that starts with a symbol", source="<printer>")
    if isinstance(first, String) and len(items) == 1:
        raise GrammarError("cannot print a data list of one string", source="<printer>")
    return "(" + " ".join(_node(item, indent + 1) for item in items) + ")"


def _designator(node: Designator, indent: int) -> str:
    if node.quantifier not in QUANTIFIERS:
        raise GrammarError(f"cannot print quantifier {node.quantifier!r}", source="<printer>")
    if bare_name(node.kind) != node.kind:
        raise GrammarError(
            f"cannot print designator kind {node.kind!r}: kinds are lower-case words without "
            "a package",
            source="<printer>",
        )
    head = f"({node.quantifier} {_symbol(node.kind)}"
    inner = indent + 2
    parts = [_node(p, inner) for p in node.properties]
    flat = " ".join([head, *parts]) + ")"
    if indent + len(flat) <= WIDTH and "\n" not in flat:
        return flat
    pad = "\n" + " " * inner
    return head + "".join(pad + part for part in parts) + ")"


def format_instruction(instruction: Node) -> str:
    """One instruction (or any node) as text that parses back to an equal node."""
    _check_depth([instruction])
    return _node(instruction)


def _member(item: NamedInstruction, indent: int) -> str:
    return item.name if item.name is not None else _node(item.instruction, indent)


def _is_bare(plan: Plan) -> bool:
    return (
        plan.name == MAIN
        and not plan.context
        and len(plan.steps) == 1
        and plan.steps[0].name == MAIN
        and bool(plan.steps[0].instructions)
        and all(
            i.name is None and i.priority == 0 and not i.hard for i in plan.steps[0].instructions
        )
    )


def format_plan(plan: Plan) -> str:
    """The plan as text that parses back to an equal :class:`Plan`."""
    _check_depth([item.instruction for step in plan.steps for item in step.instructions])
    if _is_bare(plan):
        return "\n".join(_node(i.instruction) for i in plan.steps[0].instructions) + "\n"
    definitions: dict[str, NamedInstruction] = {}
    for step in plan.steps:
        if not step.instructions:
            raise GrammarError(f"cannot print step {step.name!r}: it is empty", source="<printer>")
        for item in step.instructions:
            if item.name is None:
                continue
            known = definitions.setdefault(item.name, item)
            if known.instruction != item.instruction:
                raise GrammarError(
                    f"cannot print: the name {item.name!r} stands for two different instructions",
                    source="<printer>",
                )
    lines = [f"(plan {_symbol(plan.name, 'plan name')}"]
    if plan.context:
        entries = " ".join(f"({_symbol(k)} {_context_value(v)})" for k, v in plan.context)
        lines.append(f"  (context {entries})")
    for name, item in definitions.items():
        head = f"  (constraint {_symbol(name, 'constraint name')} "
        lines.append(head + _node(item.instruction, len(head)) + ")")
    for step in plan.steps:
        lines.append(_step(step))
    return "\n".join(lines) + ")\n"


def _context_value(value: str) -> str:
    return value if _SYMBOL.match(value) else _string(value)


def _members(run: list[NamedInstruction]) -> list[str]:
    """The members of one priority level; consecutive hard ones as ``(hard ...)``."""
    texts: list[str] = []
    index = 0
    while index < len(run):
        if not run[index].hard:
            texts.append(_member(run[index], 4))
            index += 1
            continue
        hard = []
        while index < len(run) and run[index].hard:
            hard.append(_member(run[index], 4))
            index += 1
        texts.append(f"(hard {' '.join(hard)})")
    return texts


def _step(step: Step) -> str:
    head = f"  (step {_symbol(step.name, 'step name')}"
    parts: list[str] = []
    items = list(step.instructions)
    index = 0
    while index < len(items):
        level = items[index].priority
        run = [items[index]]
        index += 1
        while index < len(items) and items[index].priority == level:
            run.append(items[index])
            index += 1
        if level < 0:
            raise GrammarError(f"cannot print priority {level}", source="<printer>")
        texts = _members(run)
        parts.append(" ".join(texts) if level == 0 else f"(priority {level} {' '.join(texts)})")
    flat = " ".join([head, *parts]) + ")"
    if len(flat) <= WIDTH and "\n" not in flat:
        return flat
    return head + "".join("\n    " + part for part in parts) + ")"
