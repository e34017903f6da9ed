"""End to end from text: the grammar's parser, then interpret and translate with the KB."""

from __future__ import annotations

import pytest
from symbolink.core import Mode
from symbolink.grammar import parse_text
from symbolink.kb import translate_plan
from symbolink.service.answers import IgnoredOut

PANCAKE_PLAN = """
(plan pancake-flipping
  (context (tool spatula))
  (constraint cp ('point towards', 'spatula', 'oven'))
  (constraint ch ('keep horizontal', 'spatula'))
  (constraint cn ('move next to', 'spatula', 'pancake'))
  (constraint cu ('move under', 'spatula', 'pancake'))
  (constraint cl ('lift', 'spatula'))
  (constraint co ('keep over', 'spatula', 'oven'))
  (constraint cf ('flip', 'spatula'))
  (step approach cp ch cn)
  (step under cp ch cu)
  (step lift ch co cl)
  (step flip co cf))
"""

SPEC_DESIGNATOR = """
(perform (an action
  (type push)
  (object (an object-part (part-of spatula) (type blade)))
  (destination ?loc = (a location (under pancake)))
  (desired-effect (and (pose spatula ?loc)
                       (succeeds (an action (type lift) (object pancake) (starting-pose ?loc)))))
  (undesired-effects (and (damaged pancake) (on pancake counter)))))
"""


def test_the_papers_pancake_plan(kb):
    result = translate_plan(parse_text(PANCAKE_PLAN), kb)
    assert result.ignored == ()
    assert [s.name for s in result.steps] == ["approach", "under", "lift", "flip"]
    assert result.compatible
    chains = {s.name: sorted(c.chain for c in s.chains) for s in result.steps}
    assert chains["approach"] == [("spatula", "oven"), ("spatula", "pancake"), ("spatula", "world")]
    assert chains["flip"] == [("spatula", "oven"), ("spatula", "world")]
    lift = result.step("lift")
    (world,) = [c for c in lift.chains if c.object == "world"]
    assert {a for a in world.axes if world.is_weighted(a)} == {"height", "roll", "yaw"}
    modes = {src.label: src.constraint.mode for c in lift.chains for src in c.sources}
    assert modes == {"ch": Mode.KEEP, "co": Mode.KEEP, "cl": Mode.MOVE}


def test_the_spec_designator(kb):
    result = translate_plan(parse_text(SPEC_DESIGNATOR), kb)
    (step,) = result.steps
    (chain,) = step.chains
    assert chain.chain == ("spatula.blade", "pancake")
    (source,) = chain.sources
    assert (source.constraint.action, source.constraint.mode) == ("under", Mode.MOVE)
    # the pancake rests on the oven: between the oven's top and the pancake's centre plane
    blade, pancake = kb.object("spatula.blade").height, kb.object("pancake").height
    assert chain.position_range("height").lo == pytest.approx((blade - pancake) / 2)
    assert chain.position_range("height").hi == pytest.approx(0.0)


def test_ignored_instructions_point_at_their_line(kb):
    text = "('lift', 'spatula')\n('dance', 'spatula')\n(an action (type lift) (object moon))\n"
    result = translate_plan(parse_text(text), kb)
    assert [(i.span.line, i.reason.split(";")[0]) for i in result.ignored] == [
        (2, "unknown action 'dance'"),
        (3, "unknown object 'moon'"),
    ]
    assert result.ignored[0].text.startswith("('dance'")
    assert IgnoredOut.wire_of(result.ignored[0])["line"] == 2
