"""Request → core: parse or build the plan, translate it with a KB snapshot, encode answers."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

from .models import PlanIn
from .settings import Settings

if TYPE_CHECKING:
    from symbolink.core import Translation
    from symbolink.kb import KnowledgeBase


def translate(request: PlanIn, kb: KnowledgeBase, settings: Settings) -> Translation:
    """The translation of ``request``'s text or triples with the snapshot ``kb``."""
    from symbolink.grammar import parse_text
    from symbolink.kb import Context, translate_plan

    plan = request.to_plan(parse_text, max_depth=settings.max_plan_depth)
    tool = request.tool_in_hand()
    return translate_plan(plan, kb, Context(tool_in_hand=tool) if tool is not None else None)


def encode(wire: Any) -> bytes:
    """Compact UTF-8 JSON; refuses NaN/Infinity (the wire format uses null for unbounded)."""
    return json.dumps(wire, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode()
