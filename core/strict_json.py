"""JSON read strictly: what Python's ``json.loads`` accepts but JSON is not, or keeps silently.

:func:`strict_loads` refuses, with the line and column: the constants ``NaN``, ``Infinity``,
``-Infinity`` (not JSON), an integer of more than :data:`MAX_INTEGER_DIGITS` digits (Python will
not convert it), a member given twice in one object (``json.loads`` keeps the last: parsers
differ on which one counts), invalid JSON and nesting too deep for the parser. Each caller words
the refusal for its users from :class:`JsonRefusal`'s parts.
"""

from __future__ import annotations

import json
import re
from typing import Any

#: Most digits of a JSON integer: Python's default limit of integer-string conversion.
MAX_INTEGER_DIGITS = 4300

#: A JSON string literal (skipped) or one of the non-JSON constants Python's parser accepts.
_CONSTANT = re.compile(r'"(?:[^"\\]|\\.)*"|(-?Infinity|NaN)')
#: A JSON string literal (skipped) or a JSON number.
_NUMBER = re.compile(r'"(?:[^"\\]|\\.)*"|(-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)')

#: :attr:`JsonRefusal.kind` values
CONSTANT, INTEGER, MEMBER, SYNTAX, DEPTH = "constant", "integer", "member", "syntax", "depth"


class JsonRefusal(ValueError):
    """Why a text is not strict JSON: ``kind`` (the module's constants); ``what`` the constant,
    the integer's length phrase, the member's name or the parser's message; where (1-based
    ``line`` and ``column``, 0-based ``position``; None for DEPTH and MEMBER)."""

    def __init__(
        self,
        kind: str,
        what: str,
        line: int | None = None,
        column: int | None = None,
        position: int | None = None,
    ) -> None:
        super().__init__(kind, what)
        self.kind, self.what = kind, what
        self.line, self.column, self.position = line, column, position


class _Constant(ValueError):
    pass


class _LongInteger(ValueError):
    pass


class _Member(ValueError):
    pass


def _reject_constant(name: str) -> float:
    raise _Constant(name)


def _parse_int(literal: str) -> int:
    digits = len(literal) - literal.startswith("-")
    if digits > MAX_INTEGER_DIGITS:
        raise _LongInteger(
            literal, f"an integer of {digits} digits (at most {MAX_INTEGER_DIGITS} are accepted)"
        )
    try:
        return int(literal)
    except ValueError:  # a lower limit set by sys.set_int_max_str_digits
        raise _LongInteger(literal, f"an integer of {digits} digits (too many)") from None


def _unique_members(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    members = dict(pairs)
    if len(members) != len(pairs):
        seen: set[str] = set()
        for key, _ in pairs:
            if key in seen:
                raise _Member(key)
            seen.add(key)
    return members


def line_column(text: str, where: int) -> tuple[int, int]:
    """1-based line and column of the character at offset ``where``."""
    return text.count("\n", 0, where) + 1, where - (text.rfind("\n", 0, where) + 1) + 1


def strict_loads(text: str) -> Any:
    """``json.loads(text)``, or :class:`JsonRefusal` (module docstring)."""
    try:
        return json.loads(
            text,
            parse_constant=_reject_constant,
            parse_int=_parse_int,
            object_pairs_hook=_unique_members,
        )
    except _Member as error:
        raise JsonRefusal(MEMBER, error.args[0]) from None
    except _Constant as error:
        name = error.args[0]
        where = next((m.start(1) for m in _CONSTANT.finditer(text) if m.group(1)), text.find(name))
        raise JsonRefusal(CONSTANT, name, *line_column(text, where), where) from None
    except _LongInteger as error:
        literal, why = error.args
        # json.loads parses in order: the first number spelled so is the one it refused.
        where = next((m.start(1) for m in _NUMBER.finditer(text) if m.group(1) == literal), 0)
        raise JsonRefusal(INTEGER, why, *line_column(text, where), where) from None
    except json.JSONDecodeError as error:
        raise JsonRefusal(SYNTAX, error.msg, error.lineno, error.colno, error.pos) from None
    except RecursionError:
        raise JsonRefusal(DEPTH, "nests too deeply") from None
