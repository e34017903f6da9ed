"""Reading text: CRAM designators, the paper's triples, plans, and offset expressions.

``parse_text`` / ``parse_file`` turn designator or plan text into :class:`symbolink.core`
AST nodes; ``format_plan`` / ``format_instruction`` print them back. ``parse_expression``
reads the arithmetic offsets of relation→axis rules. Parsers are built on first use.
"""

from __future__ import annotations

from .designator import bare_name, describe
from .errors import ExpressionError, GrammarError
from .expression import Expression, parse_expression
from .printer import format_instruction, format_plan
from .reader import MAX_BYTES, MAX_DEPTH, parse_file, parse_text

__all__ = [
    "MAX_BYTES",
    "MAX_DEPTH",
    "Expression",
    "ExpressionError",
    "GrammarError",
    "bare_name",
    "describe",
    "format_instruction",
    "format_plan",
    "parse_expression",
    "parse_file",
    "parse_text",
]
