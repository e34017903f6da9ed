"""Request → core: parse or build the plan, translate it with a KB snapshot, encode answers.

Every plan is measured against the settings' caps before it is translated (triples up front,
text right after parsing, which is linear in its size): instructions over all steps, steps,
instructions per step. Answers are encoded with non-finite numbers as ``null`` and lone
surrogates as JSON escapes, so no input can make encoding fail; an answer larger than
``max_answer_bytes`` is refused.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

from .errors import over_limit
from .models import PlanIn
from .settings import Settings

if TYPE_CHECKING:
    from symbolink.core import Translation
    from symbolink.core.designator import Plan


def check_plan_size(steps: list[int], settings: Settings) -> None:
    """Refuse (422 ``limit-exceeded``) a plan whose steps hold ``steps`` instructions each
    beyond the settings' caps."""
    over_limit("steps of the plan", len(steps), settings.max_plan_steps, "max_plan_steps")
    over_limit(
        "instructions of the plan", sum(steps), settings.max_instructions, "max_instructions"
    )
    over_limit(
        "instructions of one step",
        max(steps, default=0),
        settings.max_step_members,
        "max_step_members",
    )


def build_plan(request: PlanIn, settings: Settings) -> Plan:
    """The request's plan, within the caps."""
    from symbolink.grammar import parse_text

    if request.triples is not None:
        sizes = (
            [len(request.triples)]
            if request.steps is None
            else [len(step.constraints) for step in request.steps]
        )
        check_plan_size(sizes, settings)
    plan = request.to_plan(parse_text, max_depth=settings.max_plan_depth)
    if request.text is not None:
        check_plan_size([len(step.instructions) for step in plan.steps], settings)
    return plan


def translate(request: PlanIn, kb: Any, settings: Settings) -> Translation:
    """The translation of ``request``'s text or triples with the snapshot ``kb``."""
    from symbolink.kb import Context, translate_plan

    plan = build_plan(request, settings)
    tool = request.tool_in_hand()
    return translate_plan(plan, kb, Context(tool_in_hand=tool) if tool is not None else None)


def _finite(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None (JSON has no NaN or Infinity)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: _finite(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(item) for item in value]
    return value


def encode(wire: Any) -> bytes:
    """Compact UTF-8 JSON; a non-finite number becomes null (the wire format's unbounded), a
    lone surrogate a ``\\udXXX`` escape (valid JSON; UTF-8 cannot carry it raw)."""
    try:
        text = json.dumps(wire, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    except ValueError:  # NaN or infinity somewhere
        text = json.dumps(_finite(wire), separators=(",", ":"), ensure_ascii=False)
    return text.encode("utf-8", "backslashreplace")


def encode_answer(wire: Any, settings: Settings) -> bytes:
    """:func:`encode`, refused (422) when larger than ``max_answer_bytes``."""
    return sized_answer(encode(wire), settings)


def sized_answer(answer: bytes, settings: Settings) -> bytes:
    """``answer``, refused (422) when larger than ``max_answer_bytes``."""
    over_limit("answer size", len(answer), settings.max_answer_bytes, "max_answer_bytes", " bytes")
    return answer
