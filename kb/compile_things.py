"""Compiling the ontology's axes (with their linkages) and objects (sizes, parts, support).

Each function reads what the ontology states or the reasoner inferred through an
:class:`~.ontology_reader.OntologyReader` and raises its :meth:`~.OntologyReader.fail` error
naming the individual and what to fix.
"""

from __future__ import annotations

from typing import Any

from symbolink.core import LINEAR_AXES, Linkage

from .names import normalize_name
from .ontology_reader import KNOWROB, SOMA, OntologyReader, single
from .snapshot import AxisInfo, ObjectInfo


def compile_axes(reader: OntologyReader, sizes: dict[str, Any]) -> dict[str, AxisInfo]:
    """Every ``Axis`` individual, checked against the controller's linkages (names, index
    0..5, unit ``m`` for the linear axes and ``rad`` for the angular ones)."""
    linkage_names = _linkages(reader)
    axes: dict[str, AxisInfo] = {}
    for axis in reader.instances("Axis"):
        info = _axis(reader, axis, linkage_names, sizes)
        if info.name in axes:
            raise reader.fail(f"two axes are named {info.name!r}")
        axes[info.name] = info
    for info in axes.values():
        unknown = [c for c in info.counterparts if c not in axes]
        if unknown:
            raise reader.fail(f"axis {info.name!r} corresponds to unknown axes {unknown}")
    _check_linkage_axes(reader, axes)
    return axes


def _linkages(reader: OntologyReader) -> dict[Any, Linkage]:
    """The ``Linkage`` individuals, each the controller's linkage of its name."""
    linkage_names = {}
    for linkage in reader.instances("Linkage"):
        name = reader.name_of(linkage)
        try:
            linkage_names[linkage] = Linkage(name)
        except ValueError:
            raise reader.fail(
                f"linkage {name!r} is not one the controller knows; known: "
                + ", ".join(repr(k.value) for k in Linkage)
            ) from None
    return linkage_names


def _axis(
    reader: OntologyReader, axis: Any, linkage_names: dict[Any, Linkage], sizes: dict[str, Any]
) -> AxisInfo:
    """One axis individual, its index, unit, linkages and extent checked."""
    name = reader.name_of(axis)
    index = reader.number(axis, "axisIndex", unit="0..5")
    unit = single(getattr(axis, "unit", None))
    linkages = tuple(
        sorted(
            (linkage_names[x] for x in axis.belongsToLinkage if x in linkage_names),
            key=lambda k: k.value,
        )
    )
    extent_values = [e for e in axis.usesExtent if e is not None]
    extent = None
    if extent_values:
        prop = extent_values[0]
        extent = getattr(prop, "name", str(prop))
        if extent not in sizes:
            raise reader.fail(
                f"axis {name!r} uses extent {extent!r}, which is not a sub-property "
                f"of 'size'; known sizes: {', '.join(sorted(sizes))}"
            )
    if index is None or not index.is_integer() or not 0 <= index <= 5:
        raise reader.fail(f"axis {name!r} needs an axisIndex 0..5, has {index!r}")
    if unit not in ("m", "rad"):
        raise reader.fail(f"axis {name!r} needs unit 'm' or 'rad', has {unit!r}")
    if (unit == "m") != (name in LINEAR_AXES):
        raise reader.fail(
            f"axis {name!r} has unit {unit!r}, but the controller measures it in "
            + ("'m'" if name in LINEAR_AXES else "'rad'")
        )
    counterparts = tuple(
        sorted(reader.name_of(x) for x in getattr(axis, "correspondsTo", []) if x != axis)
    )
    return AxisInfo(
        name, int(index), unit, linkages, extent, reader.classes_of(axis), axis.iri, counterparts
    )


def _check_linkage_axes(reader: OntologyReader, axes: dict[str, AxisInfo]) -> None:
    """Each linkage's axes are the controller's, in its order, with indices 0..5."""
    for linkage in Linkage:
        stated = sorted((a.index, a.name) for a in axes.values() if linkage in a.linkages)
        if tuple(n for _, n in stated) != linkage.axes or [i for i, _ in stated] != list(range(6)):
            raise reader.fail(
                f"the ontology's axes of the {linkage.value} linkage are "
                + (", ".join(f"{n} ({i})" for i, n in stated) or "none")
                + "; the controller's are "
                + ", ".join(f"{n} ({i})" for i, n in enumerate(linkage.axes))
            )


def compile_objects(reader: OntologyReader, sizes: dict[str, Any]) -> dict[str, ObjectInfo]:
    """Every ``SpatialThing``: sizes [m] (>= 0), its linkage, parts, whole, support."""
    linkage_of = {x: Linkage(reader.name_of(x)) for x in reader.instances("Linkage")}
    objects: dict[str, ObjectInfo] = {}
    normalized: set[str] = set()  # one lookup per object: the file's cost stays linear
    for thing in reader.instances("SpatialThing"):
        info = _object(reader, thing, linkage_of, sizes)
        key = normalize_name(info.name)
        if key in normalized:
            raise reader.fail(f"two objects are named {info.name!r}")
        normalized.add(key)
        objects[info.name] = info
    for name, info in objects.items():
        if info.acting_part is not None and info.acting_part not in objects:
            raise reader.fail(f"{name!r} acts with {info.acting_part!r}, which has no frame")
    return objects


def _object(
    reader: OntologyReader, thing: Any, linkage_of: dict[Any, Linkage], sizes: dict[str, Any]
) -> ObjectInfo:
    """One object individual, its sizes and linkage checked."""
    name = reader.name_of(thing)
    values = {p: reader.number(thing, p, unit="m") for p in sizes}
    present = {p: v for p, v in values.items() if v is not None}
    for p, v in present.items():
        if v < 0:
            raise reader.fail(f"{p} of {name!r} is {v} m; sizes must be >= 0")
    linkage = single(getattr(thing, "usesLinkage", None))
    if linkage not in linkage_of:
        raise reader.fail(
            f"object {name!r} has no linkage: the reasoner infers it from the "
            "object's symmetry; give its class (or it) 'hasSymmetry value "
            "rotationalSymmetry' or 'hasSymmetry value noSymmetry'"
        )
    knowrob = reader.aligned(thing, KNOWROB)
    soma = reader.aligned(thing, SOMA)
    whole = single(getattr(thing, "partOf", None))
    acting = single(getattr(thing, "actsWith", None))
    support = single(getattr(thing, "on", None))
    return ObjectInfo(
        name=name,
        classes=reader.classes_of(thing),
        knowrob_class=knowrob[0] if knowrob else None,
        soma_class=soma[0] if soma else None,
        length=values.get("length"),
        width=values.get("width"),
        height=values.get("height"),
        radius=values.get("radius"),
        linkage=linkage_of[linkage],
        parts=_parts(reader, thing, name),
        part_of=reader.name_of(whole) if whole is not None else None,
        sizes=present,
        iri=thing.iri,
        acting_part=reader.name_of(acting) if acting is not None else None,
        support=reader.name_of(support) if support is not None else None,
        supported=reader.supported_class is not None
        and reader.supported_class in thing.INDIRECT_is_a,
    )


def _parts(reader: OntologyReader, thing: Any, name: str) -> dict[str, str]:
    """The object's parts by type word (``{'blade': 'spatula.blade'}``), one per type."""
    parts: dict[str, str] = {}
    for part in sorted(thing.hasPart, key=lambda e: e.iri):
        part_type = reader.part_type(part)
        if part_type in parts:
            raise reader.fail(
                f"object {name!r} has two parts of type {part_type!r}: "
                f"{parts[part_type]!r} and {reader.name_of(part)!r}"
            )
        parts[part_type] = reader.name_of(part)
    return parts
