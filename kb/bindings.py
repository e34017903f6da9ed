"""The variables a designator binds (``?name = value`` anywhere inside it), and following a
variable to its value; :class:`Skip`, the reason an instruction is ignored."""

from __future__ import annotations

from symbolink.core.designator import (
    Binding,
    DataList,
    Designator,
    Form,
    Node,
    Perform,
    Property,
    Variable,
)

#: Most variables followed, one inside another's designator, to name one object.
MAX_VARIABLE_DEPTH = 64


class Skip(Exception):
    """The instruction is ignored, for ``reason``."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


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


def resolve(node: Node, bindings: dict[str, Node]) -> Node:
    """Follow ``?var = value`` bindings to the value (a variable bound elsewhere in the same
    designator counts)."""
    return follow(node, bindings, frozenset())[0]


def follow(
    node: Node, bindings: dict[str, Node], through: frozenset[str]
) -> tuple[Node, frozenset[str]]:
    """:func:`resolve`, also given and returning the variables followed so far."""
    while True:
        if isinstance(node, Binding):
            node = node.value
        elif isinstance(node, Variable):
            if node.name in through:
                raise Skip(
                    f"the variable ?{node.name} is defined in terms of itself; bind it to a name "
                    "or a designator that does not refer back to it"
                )
            if node.name not in bindings:
                raise Skip(
                    f"the variable ?{node.name} is not bound to a value; name the object, or bind "
                    f"it where it is used (?{node.name} = ...)"
                )
            if len(through) >= MAX_VARIABLE_DEPTH:
                raise Skip(
                    f"the object is named through more than {MAX_VARIABLE_DEPTH} variables, one "
                    "inside another's designator; name it directly"
                )
            through = through | {node.name}
            node = bindings[node.name]
        else:
            return node, through
