"""The variables a designator binds: ``?name = value`` anywhere inside it."""

from __future__ import annotations

from symbolink.core.designator import (
    Binding,
    DataList,
    Designator,
    Form,
    Node,
    Perform,
    Property,
)


def variable_bindings(node: Node) -> dict[str, Node]:
    """Every ``?name = value`` inside ``node``, in text order (a later one of a name wins);
    walked with a stack of the nodes still to visit (no generator per node)."""
    found: dict[str, Node] = {}
    pending = [node]
    while pending:
        node = pending.pop()
        if isinstance(node, Binding):
            found[node.variable.name] = node.value
            pending.append(node.value)
        elif isinstance(node, Designator):
            pending.extend(reversed(node.properties))
        elif isinstance(node, Property):
            pending.extend(reversed(node.values))
        elif isinstance(node, Form):
            pending.extend(reversed(node.args))
        elif isinstance(node, DataList):
            pending.extend(reversed(node.items))
        elif isinstance(node, Perform):
            pending.append(node.action)
    return found
