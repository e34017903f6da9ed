"""Per-rule completion precision and control gain: stated in the ontology (``completionPrecision``,
``controlGain`` on a position rule), compiled, carried by the linkage constraint, on the wire."""

from __future__ import annotations

import math

import numpy as np
import pytest
import rdflib
from rdflib import Literal
from rdflib.namespace import XSD
from symbolink.core import SymbolicConstraint
from symbolink.core.constraints import Mode
from symbolink.kb import load_knowledge, translate
from symbolink.kb.errors import KnowledgeBaseError
from symbolink.service.answers import ChainOut

SL = rdflib.Namespace("http://symbolink.dev/ontology/symbolink.owl#")


def _constraint(action: str, obj: str = "pancake") -> SymbolicConstraint:
    return SymbolicConstraint(action, "spatula", obj, Mode.MOVE)


def _rules(kb, action):
    return {r.name: r for r in kb.action(action).rules}


def test_the_new_actions_state_their_precision_and_gain(kb):
    scoop = _rules(kb, "scoop under")
    assert scoop["scoopUnder_height"].completion_precision == 0.0005
    assert scoop["scoopUnder_height"].control_gain is None
    assert scoop["scoopUnder_distance"].completion_precision == 0.005
    assert scoop["scoopUnder_distance"].control_gain == 12.0
    flip = _rules(kb, "flip over")
    assert {r.control_gain for r in flip.values()} == {12.0}
    assert _rules(kb, "set down next to")["setDownNextTo_height"].completion_precision == 0.0005


def test_the_papers_actions_keep_the_controllers_defaults(kb):
    for action in ("point towards", "horizontal", "next to", "under", "lift", "over", "flip"):
        for rule in kb.action(action).rules:
            assert rule.completion_precision is None and rule.control_gain is None, rule.name


def test_translation_carries_them_to_the_rules_axes(kb):
    chain = translate(_constraint("scoop under"), kb)
    axes = chain.axes
    precisions = dict(zip(axes, chain.completion_precisions.tolist(), strict=True))
    gains = dict(zip(axes, chain.control_gains.tolist(), strict=True))
    assert precisions["height"] == 0.0005 and precisions["distance"] == 0.005
    assert gains["distance"] == 12.0 and math.isnan(gains["height"])
    free = [a for a in axes if a not in ("height", "distance")]
    assert all(math.isnan(precisions[a]) and math.isnan(gains[a]) for a in free)
    # 'lying on the support': the blade's centre 1.5 mm + 1 mm above the oven's top, i.e.
    # (0.003 - 0.010) / 2 + 0.001 = -0.0025 m from the pancake's centre plane, ± 0.5 mm
    height = chain.position_range("height")
    assert (height.lo, height.hi) == pytest.approx((-0.003, -0.002))


def test_on_the_wire_only_where_stated(kb):
    scoop = ChainOut.wire_of(translate(_constraint("scoop under"), kb))
    assert scoop["completion_precisions"] == [None, 0.005, 0.0005, None, None, None]
    assert scoop["control_gains"] == [None, 12.0, None, None, None, None]
    rules = {r["axis"]: r for r in scoop["sources"][0]["rules"]}
    assert rules["distance"]["control_gain"] == 12.0
    assert rules["height"]["completion_precision"] == 0.0005
    under = ChainOut.wire_of(translate(_constraint("under"), kb))
    assert "completion_precisions" not in under and "control_gains" not in under
    assert all("control_gain" not in r for r in under["sources"][0]["rules"])


def test_merging_keeps_the_stricter_precision_and_the_faster_gain(kb):
    scoop = translate(_constraint("scoop under"), kb)
    under = translate(_constraint("under"), kb)
    # both on spatula -> pancake; their height ranges do not meet, so merge the distance only
    merged = under.merged_with(
        type(scoop)(
            scoop.linkage,
            scoop.tool,
            scoop.object,
            np.where(np.arange(6)[:, None] == 1, scoop.positions, [[-np.inf, np.inf]]),
            scoop.forces,
            np.array([0, 1, 0, 0, 0, 0]),
            scoop.sources,
            0,
            completion_precisions=[None, 0.005, None, None, None, None],
            control_gains=[None, 12.0, None, None, None, None],
        )
    )
    assert merged.completion_precisions[1] == 0.005 and merged.control_gains[1] == 12.0
    assert math.isnan(merged.control_gains[2])


def _set(rule: str, prop: str, value: float):
    def edit(graph):
        graph.set((SL[rule], SL[prop], Literal(value, datatype=XSD.double)))

    return edit


@pytest.mark.parametrize(
    ("rule", "prop", "value", "message"),
    [
        ("under_distance", "completionPrecision", -0.001, "completionPrecision -0.001"),
        ("flip_yaw", "controlGain", 0.0, "controlGain 0.0 [1/s]; it must be > 0"),
        # the property's domain (PositionRule) makes the reasoner refuse it on a force rule
        ("pressDownOnto_heightForce", "controlGain", 8.0, "controlGain domain PositionRule"),
    ],
)
def test_bad_values_are_refused_naming_the_rule(owl_copy, edit_owl, rule, prop, value, message):
    edit_owl(owl_copy, _set(rule, prop, value))
    with pytest.raises(KnowledgeBaseError) as info:
        load_knowledge(owl_copy, use_cache=False)
    assert rule in info.value.message and message in info.value.message


def test_a_gain_edited_in_the_ontology_takes_effect_without_code(owl_copy, edit_owl):
    edit_owl(owl_copy, _set("flip_yaw", "controlGain", 8.0))
    kb = load_knowledge(owl_copy, use_cache=False)
    chain = translate(SymbolicConstraint("flip", "spatula", "world", Mode.MOVE), kb)
    assert chain.control_gains[chain.axes.index("yaw")] == 8.0
