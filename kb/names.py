"""How names written in plans are compared with the names in the ontology."""

from __future__ import annotations

import re

_SEPARATORS = re.compile(r"[\s_\-]+")
_CAMEL = re.compile(r"(?<=[a-z0-9])(?=[A-Z])")


def normalize_phrase(text: str) -> str:
    """``'Keep-Horizontal'`` → ``'keep horizontal'``: lower case, hyphens, underscores and
    runs of whitespace read as one space."""
    return _SEPARATORS.sub(" ", text).strip().lower()


def normalize_name(text: str) -> str:
    """An object or part name for comparison: lower case, spaces/underscores as hyphens
    (``'Cutting_Board'`` → ``'cutting-board'``); dots (``spatula.blade``) are kept."""
    return _SEPARATORS.sub("-", text.strip()).strip("-").lower()


def class_type_name(class_name: str) -> str:
    """An ontology class name as a designator ``(type ...)`` word: ``'CuttingBoard'`` →
    ``'cutting-board'``, ``'Bowl-Eating'`` → ``'bowl-eating'``."""
    return normalize_name(_CAMEL.sub("-", class_name))
