"""Readable text tables of translations, for people at a terminal.

Plain, fixed-width text rather than ``rich`` tables: the output is the same on a terminal, in a
pipe, in CI logs and in the docs (rich wraps to the terminal width and adds box drawing and
colour codes), tests match it line by line, and a dependency fewer.
"""

from __future__ import annotations

import math

from symbolink.core import LINEAR_AXES, ConstraintSet, LinkageConstraint, Translation


def _axis_sources(chain: LinkageConstraint, axis: str) -> str:
    names = []
    for source in chain.sources:
        if any(rule.axis == axis for rule in source.rules):
            names.append(f"{source.label} ({source.constraint.mode.value})")
    return ", ".join(names)


def _axis_control(chain: LinkageConstraint, i: int) -> str:
    """The rules' completion precision and Eq. 2a gain on axis ``i``, where they state one."""
    unit = "m" if chain.axes[i] in LINEAR_AXES else "rad"
    parts = []
    precision, gain = chain.completion_precisions[i], chain.control_gains[i]
    if not math.isnan(precision):
        parts.append(f"completes within {precision:g} {unit}")
    if not math.isnan(gain):
        parts.append(f"gain {gain:g} /s")
    return f"  [{'; '.join(parts)}]" if parts else ""


def format_chain(chain: LinkageConstraint, indent: str = "    ") -> list[str]:
    """The weighted axes of one chain as rows; the free axes named on one line."""
    header = f"{indent}chain {chain.tool} -> {chain.object}  [{chain.linkage.value}]"
    if chain.priority:
        header += f"  priority {chain.priority}"
    lines = [header, f"{indent}  {'axis':<9} {'position':<22} {'force':<18} sources"]
    free = []
    for i, axis in enumerate(chain.axes):
        if not chain.weights[i]:
            free.append(axis)
            continue
        position = chain.position_range(i)
        force = chain.force_range(i)
        force_text = "-" if force.is_unbounded else str(force)
        position_text = "any" if position.is_unbounded else str(position)
        lines.append(
            f"{indent}  {axis:<9} {position_text:<22} {force_text:<18} {_axis_sources(chain, axis)}"
            + _axis_control(chain, i)
        )
    if free:
        lines.append(f"{indent}  free (null space): {', '.join(free)}")
    return lines


def format_step(step: ConstraintSet) -> list[str]:
    status = "compatible" if step.compatible else "INCOMPATIBLE"
    lines = [f"step {step.name}  ({len(step.constraints)} constraints, {status})"]
    for chain in step.chains:
        lines.extend(format_chain(chain))
    for conflict in step.conflicts:
        lines.append(f"    conflict: {conflict}")
    return lines


def format_translation(translation: Translation) -> str:
    lines: list[str] = []
    for step in translation.steps:
        lines.extend(format_step(step))
        lines.append("")
    if translation.ignored:
        lines.append("ignored instructions:")
        for item in translation.ignored:
            where = f"line {item.span.line}: " if item.span.line else ""
            text = " ".join(item.text.split())
            if len(text) > 70:
                text = text[:67] + "..."
            lines.append(f"  {where}{text}")
            lines.append(f"      {item.reason}")
    return "\n".join(lines).rstrip() + "\n"
