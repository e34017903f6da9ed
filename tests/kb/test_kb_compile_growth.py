"""Compiling a snapshot's objects does work linear in their number (counted, not timed): the
check that no two objects share a name is one set lookup per object, not a scan of all names."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from symbolink.kb import compile_things


class _Reader:
    """An ontology reader of ``count`` objects named obj0, obj1, … (what compile_objects asks)."""

    def __init__(self, count: int) -> None:
        self.things = [SimpleNamespace(name=f"obj{i}") for i in range(count)]

    def instances(self, kind: str):
        return self.things if kind == "SpatialThing" else []

    def fail(self, message: str) -> Exception:
        return ValueError(message)


def _normalisations(count: int, monkeypatch) -> int:
    calls = [0]
    real = compile_things.normalize_name

    def counted(name: str) -> str:
        calls[0] += 1
        return real(name)

    monkeypatch.setattr(compile_things, "normalize_name", counted)
    monkeypatch.setattr(
        compile_things,
        "_object",
        lambda reader, thing, linkage_of, sizes: SimpleNamespace(name=thing.name, acting_part=None),
    )
    objects = compile_things.compile_objects(_Reader(count), {})
    assert len(objects) == count
    return calls[0]


def test_the_name_check_normalises_each_object_once(monkeypatch):
    small, large = _normalisations(200, monkeypatch), _normalisations(800, monkeypatch)
    assert small == 200 and large == 800  # 4x the objects, 4x the work (a scan was 16x)


def test_two_objects_of_one_normalised_name_are_still_refused(monkeypatch):
    monkeypatch.setattr(
        compile_things,
        "_object",
        lambda reader, thing, linkage_of, sizes: SimpleNamespace(name=thing.name, acting_part=None),
    )
    reader = _Reader(2)
    reader.things[1].name = " OBJ0 "
    with pytest.raises(ValueError, match="two objects are named ' OBJ0 '"):
        compile_things.compile_objects(reader, {})
