"""The knowledge-base layer's errors: what is wrong with the ontology, where, and what to do."""

from __future__ import annotations

from symbolink.core import SymbolinkError


class KnowledgeBaseError(SymbolinkError):
    """Root of the knowledge-base errors."""

    title = "knowledge base error"


class OntologyLoadError(KnowledgeBaseError):
    """The ontology file cannot be read or is not a usable symbolink ontology.

    ``path`` is the file; ``reason`` the parser's (or compiler's) message. Raised for a missing
    or unreadable file, text that is not RDF/XML, a truncated file, a file without the
    symbolink vocabulary, and knowledge that cannot be compiled (a rule without an axis, an
    unknown relation, a phrase used by two actions, ...). Never an empty knowledge base.
    """

    title = "cannot load ontology"

    def __init__(self, path: str, reason: str, **details: object) -> None:
        super().__init__(f"cannot load ontology {path}: {reason}", path=path, **details)
        self.path = path
        self.reason = reason


class InconsistentOntologyError(KnowledgeBaseError):
    """The reasoner found the ontology inconsistent (or some of its classes unsatisfiable).

    ``explanation`` is the reasoner's account of why, as far as it can tell: the axioms that
    together cause the contradiction (one per line), or the unsatisfiable classes.
    """

    title = "inconsistent ontology"

    def __init__(self, path: str, explanation: str, **details: object) -> None:
        explanation = explanation.strip() or "the reasoner gave no explanation"
        super().__init__(
            f"ontology {path} is inconsistent:\n{explanation}",
            path=path,
            explanation=explanation,
            **details,
        )
        self.path = path
        self.explanation = explanation


class ReasonerError(KnowledgeBaseError):
    """The reasoner (HermiT, on Java) could not be run or failed for a reason other than
    inconsistency."""

    title = "reasoner failed"


class TranslationError(KnowledgeBaseError):
    """A symbolic constraint cannot be turned into linkage ranges with this knowledge.

    For example a rule's axis is not on the reference object's linkage, or an offset
    expression needs a size the object does not have. ``translate_plan`` reports these as
    ignored instructions with the message as reason.
    """

    title = "cannot translate constraint"
