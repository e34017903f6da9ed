"""The shipped ontology: readable, loadable by the OWL API, and what the reasoner infers."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import rdflib
from rdflib.namespace import OWL, RDF, RDFS
from symbolink.core import Linkage, RuleKind
from symbolink.kb.reasoner import check_with_owlapi, owlapi_command

SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"
SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"
FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"


# -- the file ----------------------------------------------------------------------------------
def test_owl_api_and_hermit_command_line_load_the_shipped_file(owl_path):
    command = owlapi_command(owl_path)
    assert "org.semanticweb.HermiT.cli.CommandLine" in command
    assert command[-1] == owl_path.absolute().as_uri()  # the RDF/XML file itself
    output = check_with_owlapi(owl_path)
    assert "owl#Thing is satisfiable" in output


def test_every_class_and_property_has_a_label_and_a_comment(graph):
    kinds = (OWL.Class, OWL.ObjectProperty, OWL.DatatypeProperty, OWL.AnnotationProperty)
    entities = {s for kind in kinds for s in graph.subjects(RDF.type, kind)}
    named = {e for e in entities if isinstance(e, rdflib.URIRef)}
    assert len(named) > 40
    missing = [
        str(e)
        for e in named
        if graph.value(e, RDFS.label) is None or graph.value(e, RDFS.comment) is None
    ]
    assert missing == []


def test_every_individual_has_a_label(graph):
    individuals = set(graph.subjects(RDF.type, OWL.NamedIndividual))
    assert len(individuals) > 40
    assert [str(i) for i in individuals if graph.value(i, RDFS.label) is None] == []


def _published_class_iris(name: str) -> frozenset[str]:
    """Class IRIs extracted from SOMA's and KnowRob's published ontologies; each fixture's
    header names the repository, commit and file (SOMA: ease-crc/soma 5d27187e, owl/SOMA*.owl;
    KnowRob: knowrob/knowrob hydro 7de0fd80 knowrob_common/owl/knowrob.owl and kinetic 59c6f7fd
    knowrob_household/owl/kitchen.owl)."""
    text = (FIXTURES / "alignment" / name).read_text(encoding="utf-8")
    return frozenset(line for line in text.splitlines() if line and not line.startswith("#"))


def _alignments(graph) -> dict[str, set[str]]:
    """Each symbolink class → the external IRIs it is equivalent to or a subclass of."""
    found: dict[str, set[str]] = {}
    for predicate in (OWL.equivalentClass, RDFS.subClassOf):
        for s, o in graph.subject_objects(predicate):
            if str(s).startswith(str(SL)) and str(o).startswith((KNOWROB, SOMA)):
                found.setdefault(str(s)[len(str(SL)) :], set()).add(str(o))
    return found


def test_the_file_imports_nothing_and_declares_the_classes_it_aligns_with(graph):
    assert list(graph.objects(None, OWL.imports)) == []
    for iris in _alignments(graph).values():
        for iri in iris:
            assert (rdflib.URIRef(iri), RDF.type, OWL.Class) in graph


def test_every_aligned_iri_is_a_class_of_the_published_soma_or_knowrob(graph):
    soma, knowrob = (_published_class_iris(n) for n in ("soma_classes.txt", "knowrob_classes.txt"))
    assert SOMA + "Spatula" in soma and KNOWROB + "Spatula" in knowrob  # the lists are real
    assert KNOWROB + "FryingPan" not in knowrob  # no KnowRob release has it
    aligned = {iri for iris in _alignments(graph).values() for iri in iris}
    assert aligned, "no alignment at all"
    assert sorted(aligned - soma - knowrob) == []


def test_every_object_and_part_class_is_aligned_with_soma(graph):
    """Every subclass of PhysicalObject (parts included) names a SOMA class."""
    physical = {SL.PhysicalObject, SL.ObjectPart}
    object_classes = {
        str(s)[len(str(SL)) :]
        for s, o in graph.subject_objects(RDFS.subClassOf)
        if o in physical and s not in physical
    }
    assert {"Spatula", "Pancake", "PancakeMaker", "Blade", "CuttingBoard"} <= object_classes
    alignments = _alignments(graph)
    unaligned = [c for c in object_classes if not any(i.startswith(SOMA) for i in alignments[c])]
    assert unaligned == []
    equivalent = {
        str(s)[len(str(SL)) :]: str(o)
        for s, o in graph.subject_objects(OWL.equivalentClass)
        if str(o).startswith(SOMA)
    }
    assert equivalent["Spatula"] == SOMA + "Spatula"
    assert equivalent["Blade"] == SOMA + "Blade"
    assert equivalent["Knife"] == SOMA + "TableKnife"


@pytest.mark.parametrize(
    "predicate", [SL.usesLinkage, SL.defaultSecondObject, SL.partOf, SL.hasSymmetry]
)
def test_inferred_facts_are_not_asserted_on_individuals(graph, predicate):
    """Linkage, default object, part-of and symmetry of individuals come from the reasoner."""
    assert list(graph.subject_objects(predicate)) == []


def test_defined_classes_have_no_asserted_members(graph):
    for cls in (SL.ForceAction, SL.TiltAxis, SL.CylindricalObject, SL.CartesianObject):
        assert list(graph.subjects(RDF.type, cls)) == []


# -- what the reasoner inferred ------------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "linkage"),
    [
        ("oven", Linkage.CYLINDRICAL),
        ("pancake", Linkage.CYLINDRICAL),
        ("plate", Linkage.CYLINDRICAL),
        ("cup", Linkage.CYLINDRICAL),
        ("pan", Linkage.CYLINDRICAL),
        ("bowl", Linkage.CYLINDRICAL),
        ("world", Linkage.CYLINDRICAL),
        ("spatula", Linkage.CARTESIAN),
        ("spatula.blade", Linkage.CARTESIAN),
        ("knife", Linkage.CARTESIAN),
        ("board", Linkage.CARTESIAN),
    ],
)
def test_linkage_is_inferred_from_symmetry(kb, name, linkage):
    info = kb.object(name)
    assert info.linkage is linkage
    defined = "CylindricalObject" if linkage is Linkage.CYLINDRICAL else "CartesianObject"
    assert defined in info.classes


def test_force_action_is_inferred(kb):
    assert kb.actions["press down onto"].is_force
    assert "ForceAction" in kb.actions["press down onto"].classes
    assert [a.name for a in kb.actions.values() if a.is_force] == ["press down onto"]


def test_default_second_object_is_inferred_for_one_object_actions(kb):
    defaults = {a.name: a.default_object for a in kb.actions.values()}
    assert {n for n, d in defaults.items() if d == "world"} == {
        "lift",
        "flip",
        "flip over",
        "horizontal",
        "turn",
    }
    assert all(d in (None, "world") for d in defaults.values())


def test_part_of_is_inferred_from_has_part(kb):
    assert kb.object("spatula").parts == {"blade": "spatula.blade", "handle": "spatula.grip"}
    assert kb.object("spatula.grip").part_of == "spatula"
    assert kb.object("spatula.blade").part_of == "spatula"
    assert "Blade" in kb.object("spatula.blade").classes


def test_tilt_axes_are_classified_and_turn_is_completed_to_yaw(kb):
    tilt = sorted(a.name for a in kb.axes.values() if "TiltAxis" in a.classes)
    assert tilt == ["roll", "yaw"]
    (rule,) = kb.actions["turn"].rules
    assert (rule.axis, rule.completed_from) == ("yaw", "TiltAxis")
    assert rule.offset_value == pytest.approx(0.5 * math.pi)
    assert rule.tolerance == pytest.approx(0.1)


def test_axes_match_the_controllers_linkages(kb):
    for linkage in Linkage:
        on_it = sorted((a.index, a.name) for a in kb.axes.values() if linkage in a.linkages)
        assert tuple(n for _, n in on_it) == linkage.axes
    assert {a.name for a in kb.axes.values() if a.unit == "m"} == {
        "distance",
        "height",
        "x",
        "y",
        "z",
    }
    assert {a.name: a.extent for a in kb.axes.values() if a.extent} == {
        "height": "height",
        "z": "height",
        "x": "length",
        "y": "width",
    }


def test_height_corresponds_to_z_both_ways(kb, graph):
    assert kb.axes["height"].counterparts == ("z",)
    assert kb.axes["z"].counterparts == ("height",)  # inferred: correspondsTo is symmetric
    assert list(graph.subjects(SL.correspondsTo, None)) == [SL.heightAxis]


def test_knowrob_alignment_and_kitchen_objects(kb):
    assert kb.object("spatula").knowrob_class == KNOWROB + "Spatula"
    assert kb.object("oven").knowrob_class == KNOWROB + "PancakeMaker"
    assert kb.object("pancake").knowrob_class == KNOWROB + "Pancake"
    assert kb.object("spatula").soma_class == SOMA + "Spatula"
    assert kb.object("spatula.blade").soma_class == SOMA + "Blade"
    assert kb.object("pan").soma_class == SOMA + "Pan"  # a subclass: SOMA has no frying pan
    assert kb.object("pan").knowrob_class is None
    extra = set(kb.objects) - {"spatula", "spatula.blade", "pancake", "oven", "world"}
    assert len(extra) >= 5
    for name in extra:
        info = kb.object(name)
        assert info.soma_class is not None
        assert info.height is not None and 0.005 <= info.height <= 0.5
        round_ = info.linkage is Linkage.CYLINDRICAL
        assert (info.radius is not None) == round_


def test_rule_table_as_compiled(kb):
    table = {
        name: sorted(
            (r.axis, r.relation.value, r.offset_expression, r.tolerance, r.kind, r.condition)
            for r in action.rules
        )
        for name, action in kb.actions.items()
    }
    p = RuleKind.POSITION
    assert table["under"] == [
        ("distance", "=", "0", 0.0, p, None),
        ("height", "<", "-(height(obj1) + height(obj2)) / 2", 0.0, p, "supported"),
        ("height", "<", "0", 0.0, p, "free"),
        ("height", ">", "-height(obj2)", 0.0, p, "supported"),
    ]
    assert table["next to"] == [
        ("distance", "=", "radius(obj2) + length(obj1) / 2 + 0.03", 0.01, p, None),
        ("height", "=", "0", 0.0, p, None),
    ]
    assert table["over"] == [
        ("distance", "<", "radius(obj2)", 0.0, p, None),
        ("height", ">", "0.15", 0.0, p, None),
    ]
    assert table["press down onto"] == [
        ("height", "=", "-5.0", 1.0, RuleKind.FORCE, None),
        ("height", ">", "-0.01", 0.0, p, None),
    ]


def test_reasoner_derives_support_and_the_acting_part(kb):
    # 'pancake on oven' is asserted; SupportedObject membership is the reasoner's inference
    assert kb.object("pancake").support == "oven" and kb.object("pancake").supported
    assert not kb.object("oven").supported and kb.object("oven").support is None
    assert kb.object("spatula").acting_part == "spatula.blade"


def test_snapshot_is_immutable(kb):
    with pytest.raises(TypeError):
        kb.actions["new"] = kb.actions["lift"]
    with pytest.raises(TypeError):
        kb.object("spatula").parts["handle"] = "spatula.handle"
    with pytest.raises(AttributeError):
        kb.object("spatula").height = 1.0


def test_stats_count_the_knowledge(kb):
    stats = kb.stats()
    assert stats["actions"] == 30
    assert stats["phrases"] == len(kb.phrases) >= 30
    assert stats["rules"] == 63
    assert stats["objects"] == len(kb.objects) >= 10
    assert stats["force_actions"] == 1
