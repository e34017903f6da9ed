"""Compile a reasoned owlready2 world into an immutable :class:`KnowledgeBase` snapshot.

Reads only what the ontology states or the reasoner inferred: no rule table lives here. The
symbolink vocabulary (classes and properties) has fixed IRIs under :data:`SL`; individuals
(actions, rules, axes, objects) are found by their classes and may live in any namespace.
Knowledge that cannot be compiled raises :class:`OntologyLoadError` naming the individual and
what to fix. The parts: :mod:`.ontology_reader` (the vocabulary, names, numbers),
:mod:`.compile_things` (axes and objects), :mod:`.compile_actions` (actions and rules).
"""

from __future__ import annotations

import owlready2
from symbolink.core import Mode

from .compile_actions import compile_actions
from .compile_things import compile_axes, compile_objects
from .ontology_reader import KNOWROB, SL, SOMA, OntologyReader
from .snapshot import COMPILER_VERSION, ActionInfo, KnowledgeBase

__all__ = ["KNOWROB", "SL", "SOMA", "compile_world"]


def compile_world(
    world: owlready2.World, *, source_path: str, digest: str, ontology_iri: str = ""
) -> KnowledgeBase:
    """The snapshot of a world that :func:`symbolink.kb.reasoner.reason` has reasoned on."""
    reader = OntologyReader(world, source_path)
    sizes = reader.size_properties()
    axes = compile_axes(reader, sizes)
    objects = compile_objects(reader, sizes)
    actions = compile_actions(reader, axes, objects, sizes)
    return KnowledgeBase(
        actions=dict(sorted(actions.items())),
        phrases=dict(sorted(_phrase_index(reader, actions).items())),
        objects=dict(sorted(objects.items())),
        axes=dict(sorted(axes.items(), key=lambda kv: (kv[1].index, kv[0]))),
        size_properties=tuple(sorted(sizes)),
        source_path=source_path,
        digest=digest,
        compiler_version=COMPILER_VERSION,
        ontology_iri=ontology_iri,
    )


def _phrase_index(
    reader: OntologyReader, actions: dict[str, ActionInfo]
) -> dict[str, tuple[str, Mode]]:
    """Each phrase's action and mode; a phrase that names two actions is an error."""
    phrases: dict[str, tuple[str, Mode]] = {}
    for action in actions.values():
        for phrase, mode in action.phrases:
            other = phrases.get(phrase)
            if other is not None:
                raise reader.fail(
                    f"the phrase {phrase!r} names both {other[0]!r} and {action.name!r}; "
                    "a phrase must name one action"
                )
            phrases[phrase] = (action.name, mode)
    return phrases
