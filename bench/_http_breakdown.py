"""The in-process breakdown of one uncached translate request, for ``bench/http_service.py``.

The leading underscore keeps ``bench/collect.py`` from running it as a benchmark of its own.
"""

from __future__ import annotations

from http_service import BREAKDOWN_N, DESIGNATOR, TRANSLATE_BODY


def breakdown(cache_dir: str) -> dict[str, float]:
    """Median µs of each part of one uncached translate request, in this process."""
    import numpy as np
    from _timing import sample_us
    from symbolink.grammar import parse_text
    from symbolink.kb import load_knowledge, translate_plan
    from symbolink.service.answers import TranslationOut, write_json
    from symbolink.service.models import TranslateRequest
    from symbolink.service.pipeline import sized_answer, translate
    from symbolink.service.settings import Settings

    kb, settings = load_knowledge(cache_dir=cache_dir), Settings()
    raw = TRANSLATE_BODY.encode()
    request = TranslateRequest.model_validate_json(raw)
    plan = parse_text(DESIGNATOR)
    translation = translate_plan(plan, kb)
    model = TranslationOut.model_validate(translation)
    parts = {
        "validate": lambda: TranslateRequest.model_validate_json(raw),
        "parse": lambda: parse_text(DESIGNATOR),
        "translate": lambda: translate_plan(plan, kb),
        "answer_model": lambda: TranslationOut.model_validate(translation),
        "encode": lambda: write_json(model),
        "whole": lambda: sized_answer(
            TranslationOut.wire_bytes(translate(request, kb, settings)), settings
        ),
    }
    return {
        name: round(float(np.median(sample_us(part, BREAKDOWN_N))), 1)
        for name, part in parts.items()
    }
