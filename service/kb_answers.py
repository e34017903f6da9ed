"""The answers of ``/v1/kb``, ``/readyz`` and ``/v1/kb/reload``: the serving knowledge base's
listings and state, as pydantic models that serialise them (as :mod:`.answers` does for
constraint sets; validated from the snapshot's attributes, one mapping per type)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from .answers import Kind, MappedOut, ModeName, Out
from .models import LinkageName


class RuleOut(Out):
    """A relation→axis rule of an action as the ontology states it."""

    axis: str
    relation: Literal["<", ">", "="]
    offset: str = Field(
        validation_alias="offset_expression",
        description="The offset expression, e.g. `radius(obj2)` or `0.15`.",
    )
    tolerance: float
    kind: Kind
    offset_value: float | None = None
    completed_from: str | None = None


class PhraseOut(Out):
    phrase: str
    mode: ModeName


class ActionOut(MappedOut):
    """An action: its rules, position or force kind, default object, phrases, classes."""

    name: str
    kind: Kind
    default_object: str | None
    rules: list[RuleOut]
    phrases: list[PhraseOut]
    classes: list[str]

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        return {
            "name": value.name,
            "kind": "force" if value.is_force else "position",
            "default_object": value.default_object,
            "rules": value.rules,
            "phrases": [{"phrase": p, "mode": m} for p, m in value.phrases],
            "classes": value.classes,
        }


class ObjectOut(MappedOut):
    """An object or part: classes, alignments, linkage, sizes [m], parts."""

    name: str
    classes: list[str]
    soma_class: str | None = Field(description="The SOMA class it is aligned with (IRI).")
    knowrob_class: str | None = Field(description="The legacy KnowRob class, where one exists.")
    linkage: LinkageName
    sizes: dict[str, float] = Field(description="[m]: length, width, height, radius, ...")
    parts: dict[str, str]
    part_of: str | None

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        sizes = dict(value.sizes) or {
            k: getattr(value, k)
            for k in ("length", "width", "height", "radius")
            if getattr(value, k, None) is not None
        }
        return {
            "name": value.name,
            "classes": value.classes,
            "soma_class": value.soma_class,
            "knowrob_class": value.knowrob_class,
            "linkage": value.linkage,
            "sizes": sizes,
            "parts": dict(value.parts),
            "part_of": value.part_of,
        }


class SynonymOut(Out):
    phrase: str
    action: str
    mode: ModeName


def actions_wire(kb: Any) -> list[Any]:
    return [ActionOut.wire_of(a) for a in sorted(kb.actions.values(), key=lambda a: a.name)]


def objects_wire(kb: Any) -> list[Any]:
    return [ObjectOut.wire_of(o) for o in sorted(kb.objects.values(), key=lambda o: o.name)]


def synonyms_wire(kb: Any) -> list[Any]:
    return [
        SynonymOut.wire_of({"phrase": phrase, "action": action, "mode": mode})
        for phrase, (action, mode) in sorted(kb.phrases.items())
    ]


# -- the serving snapshot -----------------------------------------------------------------------
def _snapshot(value: Any) -> dict[str, Any]:
    kb = value.kb
    return {
        "digest": kb.digest,
        "source": str(kb.source_path) if kb.source_path is not None else None,
        "loaded_at": value.loaded_at,
        "trigger": value.trigger,
        "stats": dict(kb.stats()),
    }


class KnowledgeInfoOut(MappedOut):
    """The serving snapshot: digest, source file, when and why it was loaded, counts."""

    digest: str
    source: str | None
    loaded_at: float = Field(description="Unix time [s].")
    trigger: str
    stats: dict[str, int]

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        return _snapshot(value)


class ReloadOut(KnowledgeInfoOut):
    """A reload's outcome: the new snapshot, the previous digest, whether it changed."""

    previous_digest: str | None
    changed: bool

    @classmethod
    def of(cls, previous: Any, current: Any) -> ReloadOut:
        """The reload from snapshot ``previous`` (None: none served) to ``current``."""
        before = previous.kb.digest if previous is not None else None
        info = _snapshot(current)
        return cls(**info, previous_digest=before, changed=before != info["digest"])


class LoadAttemptOut(MappedOut):
    """A load attempt (startup, api or watch); a failed one with the error's title, message
    and details."""

    at: float = Field(description="Unix time [s].")
    trigger: str
    ok: bool
    digest: str | None = None
    error: str | None = Field(default=None, description="When not `ok`.")
    title: str | None = Field(default=None, description="When not `ok`.")
    details: dict[str, Any] | None = Field(default=None, description="When not `ok`.")

    @classmethod
    def mapped(cls, value: Any) -> dict[str, Any]:
        wire = {"at": value.at, "trigger": value.trigger, "ok": value.ok, "digest": value.digest}
        if not value.ok:
            wire.update(error=value.error, title=value.title, details=value.details)
        return wire


class HealthOut(Out):
    status: Literal["ok"]


class ReadyOut(Out):
    """Readiness: the serving snapshot, the latest load attempt and the latest failed one."""

    status: Literal["ready", "loading", "failed"]
    kb: KnowledgeInfoOut | None
    last_reload: LoadAttemptOut | None
    last_error: LoadAttemptOut | None
    watch: bool
