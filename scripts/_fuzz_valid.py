"""Valid designator and plan texts for the grammar fuzzer, each with the AST it must read as.

:class:`Generator` nests :class:`~_fuzz_atoms.AtomGenerator`'s atoms into values, bindings,
``(and ...)`` forms, designators, ``perform`` forms, triples and whole ``(plan ...)`` forms
(``scripts/fuzz_grammar.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

from _fuzz_atoms import QUANTIFIERS, RESERVED_HEADS, AtomGenerator
from symbolink.core.designator import (
    Binding,
    Designator,
    Form,
    NamedInstruction,
    Node,
    Perform,
    Plan,
    Property,
    Step,
    Triple,
)


@dataclass
class Generator(AtomGenerator):
    """Builds valid designator/plan text together with its expected AST.

    ``rng`` is any :class:`random.Random` (hypothesis's ``st.randoms()`` in the tests);
    ``depth`` bounds list nesting, ``width`` the number of values in a list, ``atom`` the
    length of generated names and strings [characters].
    """

    def value(self, depth: int, binding: bool = True) -> tuple[str, Node]:
        r = self.rng
        makers = [self.symbol, self.number, self.string, self.variable]
        if binding:
            makers.append(lambda: self.binding(depth))
        if depth > 0:
            makers += [
                lambda: self.form(depth - 1),
                lambda: self.form(depth - 1),
                lambda: self.designator(depth - 1),
                lambda: self.perform(depth - 1),
            ]
        makers.append(self.triple)
        return r.choice(makers)()

    def values(self, depth: int) -> tuple[str, tuple[Node, ...]]:
        texts, nodes = [], []
        for _ in range(self.rng.randint(0, self.width)):
            text, node = self.value(depth)
            texts.append(text)
            nodes.append(node)
        return "".join(self.sep() + t for t in texts), tuple(nodes)

    def binding(self, depth: int) -> tuple[str, Node]:
        var_text, var = self.variable()
        value_text, value = self.value(depth, binding=False)
        text = var_text + self.sep(False) + "=" + self.sep(False) + value_text
        return text, Binding(var, value)

    def form(self, depth: int) -> tuple[str, Node]:
        head = "and" if self.rng.random() < 0.2 else self.symbol_text(RESERVED_HEADS)
        inner, args = self.values(depth)
        return "(" + self.sep(False) + head + inner + self.sep(False) + ")", Form(head, args)

    def properties(self, depth: int) -> tuple[str, tuple[Property, ...]]:
        texts, props = [], []
        for _ in range(self.rng.randint(0, self.width)):
            key = self.symbol_text(RESERVED_HEADS)
            inner, values = self.values(depth)
            texts.append(self.sep(False) + "(" + self.sep(False) + key + inner + self.sep(False))
            texts[-1] += ")"
            props.append(Property(key, values))
        return "".join(texts), tuple(props)

    def designator(self, depth: int, kind: str | None = None) -> tuple[str, Node]:
        quantifier = self.rng.choice(QUANTIFIERS)
        kind = kind or self.kind_text()
        inner, props = self.properties(depth)
        head = "(" + self.sep(False) + quantifier + self.sep() + kind
        return head + inner + self.sep(False) + ")", Designator(quantifier, kind, props)

    def perform(self, depth: int) -> tuple[str, Node]:
        action_text, action = self.designator(depth, "action")
        text = "(" + self.sep(False) + "perform" + self.sep(False) + action_text
        return text + self.sep(False) + ")", Perform(action)

    def triple(self) -> tuple[str, Node]:
        r = self.rng
        count = r.randint(1, 3)
        texts, values = [], []
        for index in range(count):
            text, value = self.string_text(r.choice("'\""), first_letter=index == 0)
            texts.append(text)
            values.append(value)
        body = (self.sep(False) + "," + self.sep(False)).join(texts)
        if r.random() < (0.5 if count == 1 else 0.3):  # ('lift',) and ('a', 'b',)
            body += self.sep(False) + ","
        tool = values[1] if count > 1 and values[1] else None
        obj = values[2] if count > 2 and values[2] else None
        return "(" + self.sep(False) + body + self.sep(False) + ")", Triple(values[0], tool, obj)

    def instruction(self) -> tuple[str, Node]:
        r = self.rng
        kind = r.randrange(3)
        if kind == 0:
            return self.perform(self.depth)
        if kind == 1:
            return self.designator(self.depth, "action")
        return self.triple()

    # -- whole texts
    def bare(self) -> tuple[str, Plan, list[str]]:
        """Bare instructions: the text, its plan, and each instruction's exact source."""
        texts, items = [], []
        for _ in range(self.rng.randint(1, 3)):
            text, node = self.instruction()
            texts.append(text)
            items.append(NamedInstruction(node))
        source = self.sep(False) + "".join(t + self.sep(False) for t in texts)
        step = Step("main", tuple(items))
        return source, Plan("main", (step,)), texts

    def plan(self) -> tuple[str, Plan]:
        """A ``(plan ...)`` form with context, named constraints, steps and priorities."""
        r = self.rng
        names = _distinct(lambda: self.symbol_text(RESERVED_HEADS), r.randint(0, 4))
        constraints = {}
        clauses = []
        for name in names:
            text, node = self.instruction()
            constraints[name] = node
            text = f"({self.sep(False)}constraint{self.sep()}{name}{self.sep()}{text})"
            clauses.append((text, []))
        keys = _distinct(lambda: self.symbol_text(RESERVED_HEADS), r.randint(0, 3))
        start = 0
        while start < len(keys):
            stop = r.randint(start + 1, len(keys))
            entries, pairs = [], []
            for key in keys[start:stop]:
                kind = r.randrange(3)
                if kind == 0:
                    text, node = self.symbol()
                    value = node.name
                elif kind == 1:
                    text, node = self.string()
                    value = node.value
                else:
                    text, node = self.number()
                    value = str(node.value)
                entries.append(f"({key}{self.sep()}{text})")
                pairs.append((key, value))
            clauses.append(("(context" + "".join(self.sep() + e for e in entries) + ")", pairs))
            start = stop
        steps = []
        step_clauses = []
        for step_name in _distinct(lambda: self.symbol_text(RESERVED_HEADS), r.randint(1, 3)):
            member_texts, members = self._members(names, constraints)
            step_clauses.append((f"(step{self.sep()}{step_name}{member_texts})", []))
            steps.append(Step(step_name, tuple(members)))
        # clauses in any order, except that steps keep theirs (it is the execution order)
        r.shuffle(clauses)
        ordered = []
        while clauses or step_clauses:
            pool = clauses if clauses and (not step_clauses or r.random() < 0.5) else step_clauses
            ordered.append(pool.pop(0))
        plan_name = self.symbol_text()
        body = "".join(self.sep() + clause for clause, _ in ordered)
        context = tuple(pair for _, pairs in ordered for pair in pairs)
        head = f"({self.sep(False)}plan{self.sep()}{plan_name}"
        text = f"{self.sep(False)}{head}{body}){self.sep(False)}"
        return text, Plan(plan_name, tuple(steps), context)

    def _members(
        self, names: list[str], constraints: dict[str, Node]
    ) -> tuple[str, list[NamedInstruction]]:
        r = self.rng
        unused = list(names)
        r.shuffle(unused)
        texts: list[str] = []
        members: list[NamedInstruction] = []

        def one(priority: int) -> str:
            if unused and r.random() < 0.6:
                name = unused.pop()
                members.append(NamedInstruction(constraints[name], name, priority))
                return name
            text, node = self.instruction()
            members.append(NamedInstruction(node, None, priority))
            return text

        for _ in range(r.randint(1, 4)):
            if r.random() < 0.3:
                level = r.randint(0, 3)
                inner = "".join(self.sep() + one(level) for _ in range(r.randint(1, 3)))
                texts.append(f"(priority{self.sep()}{level}{inner})")
            else:
                texts.append(one(0))
        return "".join(self.sep() + t for t in texts), members


def _distinct(make, count: int) -> list[str]:
    out: list[str] = []
    for _ in range(count * 4):
        if len(out) == count:
            break
        name = make()
        if name not in out:
            out.append(name)
    return out
