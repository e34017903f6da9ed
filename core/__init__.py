"""Types every layer shares. Imports nothing else of symbolink."""

from .constraint_set import ConstraintSet, Ignored, Translation
from .constraints import (
    MAX_PRIORITY,
    AxisConflict,
    AxisRule,
    ConstraintSource,
    LinkageConstraint,
    Mode,
    Relation,
    RuleKind,
    SymbolicConstraint,
)
from .errors import ConstraintError, SymbolinkError, UnknownNameError
from .linkage import LINEAR_AXES, Linkage
from .ranges import FREE, INF, Range

__all__ = [
    "FREE",
    "INF",
    "LINEAR_AXES",
    "MAX_PRIORITY",
    "AxisConflict",
    "AxisRule",
    "ConstraintError",
    "ConstraintSet",
    "ConstraintSource",
    "Ignored",
    "Linkage",
    "LinkageConstraint",
    "Mode",
    "Range",
    "Relation",
    "RuleKind",
    "SymbolicConstraint",
    "SymbolinkError",
    "Translation",
    "UnknownNameError",
]
