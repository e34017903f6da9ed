"""The knowledge layer: the OWL ontology, reasoned once and compiled into a snapshot.

``load_knowledge(path)`` → :class:`KnowledgeBase`; ``interpret`` turns an instruction into a
:class:`~symbolink.core.SymbolicConstraint` (or :class:`~symbolink.core.Ignored`);
``translate`` / ``translate_plan`` turn those into linkage ranges. Importing this package does
not import owlready2 (only a cold load does).
"""

from __future__ import annotations

from .errors import (
    InconsistentOntologyError,
    KnowledgeBaseError,
    OntologyLoadError,
    ReasonerError,
    TranslationError,
)
from .interpret import Context, interpret
from .loader import bundled_ontology_path, load_knowledge
from .snapshot import ActionInfo, AxisInfo, KnowledgeBase, ObjectInfo, RuleTemplate
from .translate import translate, translate_instruction, translate_plan

__all__ = [
    "ActionInfo",
    "AxisInfo",
    "Context",
    "InconsistentOntologyError",
    "KnowledgeBase",
    "KnowledgeBaseError",
    "ObjectInfo",
    "OntologyLoadError",
    "ReasonerError",
    "RuleTemplate",
    "TranslationError",
    "bundled_ontology_path",
    "interpret",
    "load_knowledge",
    "translate",
    "translate_instruction",
    "translate_plan",
]
