"""The command line: translate and kb check, their exit codes and their errors (no tracebacks)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from symbolink.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
PANCAKE = ROOT / "examples" / "pancake.plan"


def test_translate_prints_every_step_and_the_free_axes(capsys):
    assert main(["translate", str(PANCAKE)]) == 0
    out = capsys.readouterr().out
    for step in ("approach", "under", "lift", "flip"):
        assert f"step {step}" in out
    assert "chain spatula -> oven  [cylindrical]" in out
    assert "free (null space): angle, distance, height, roll, yaw" in out


def test_translate_shows_a_rules_completion_precision_and_gain(capsys):
    assert main(["translate", str(PANCAKE)]) == 0
    assert "completes within" not in capsys.readouterr().out  # the paper's rules state none
    assert main(["translate", str(ROOT / "examples" / "pancake_physical.plan"), "--strict"]) == 0
    out = capsys.readouterr().out
    assert "cs (move)  [completes within 0.005 m; gain 12 /s]" in out
    assert "cf (move)  [gain 12 /s]" in out


def test_translate_json_is_the_wire_format(capsys):
    assert main(["translate", str(PANCAKE), "--json"]) == 0
    wire = json.loads(capsys.readouterr().out)
    assert [s["name"] for s in wire["steps"]] == ["approach", "under", "lift", "flip"]
    approach = wire["steps"][0]
    assert approach["compatible"] is True
    oven = next(c for c in approach["chains"] if c["object"] == "oven")
    assert oven["axes"] == ["angle", "distance", "height", "roll", "pitch", "yaw"]
    assert oven["weights"] == [0, 0, 0, 0, 1, 0]
    assert oven["positions"][4] == [-0.2, 0.2]
    assert oven["positions"][0] == [None, None]
    assert oven["sources"][0]["action"] == "point towards"
    assert wire["ignored"] == []


def test_designator_plan_means_the_same_as_the_triple_plan_on_the_shared_chains(capsys):
    main(["translate", str(PANCAKE), "--json"])
    triples = json.loads(capsys.readouterr().out)
    main(["translate", str(ROOT / "examples" / "pancake_designators.plan"), "--json"])
    designators = json.loads(capsys.readouterr().out)
    for a, b in zip(triples["steps"], designators["steps"], strict=True):
        oven_a = next(c for c in a["chains"] if c["object"] == "oven")
        oven_b = next(c for c in b["chains"] if c["object"] == "oven")
        assert oven_a["positions"] == oven_b["positions"]
        assert oven_a["weights"] == oven_b["weights"]


def test_syntax_error_exits_2_with_line_column_and_caret(tmp_path, capsys):
    bad = tmp_path / "bad.plan"
    bad.write_text("(perform (an action\n  (type push))))\n")
    assert main(["translate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:2:16" in err  # the fourth ")" closes nothing
    assert "^" in err
    assert "Traceback" not in err


def test_unknown_action_is_reported_as_ignored_not_an_error(tmp_path, capsys):
    plan = tmp_path / "dance.plan"
    plan.write_text("('move under', 'spatula', 'pancake')\n('dance', 'spatula')\n")
    assert main(["translate", str(plan), "--json"]) == 0
    wire = json.loads(capsys.readouterr().out)
    assert len(wire["steps"][0]["chains"]) == 1
    (ignored,) = wire["ignored"]
    assert ignored["line"] == 2
    assert "dance" in ignored["reason"]


def test_incompatible_step_exits_1_and_names_the_axis(tmp_path, capsys):
    plan = tmp_path / "clash.plan"
    plan.write_text("('move under', 'spatula', 'pancake')\n('move over', 'spatula', 'pancake')\n")
    assert main(["translate", str(plan)]) == 1
    out = capsys.readouterr().out
    assert "INCOMPATIBLE" in out
    assert "conflict: position of axis 'height'" in out


def test_missing_file_exits_2(tmp_path, capsys):
    assert main(["translate", str(tmp_path / "nope.plan")]) == 2
    assert "nope.plan" in capsys.readouterr().err


def test_kb_check_reports_consistency_and_counts(capsys):
    assert main(["kb", "check", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["consistent"] is True
    assert report["actions"] >= 10
    assert report["objects"] >= 9


def test_kb_check_on_a_non_ontology_exits_2(tmp_path, capsys):
    broken = tmp_path / "broken.owl"
    broken.write_text("<rdf:RDF this is not xml")
    assert main(["kb", "check", "--ontology", str(broken)]) == 2
    err = capsys.readouterr().err
    assert "broken.owl" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("argv", [["translate"], ["kb"], ["frobnicate"]])
def test_usage_errors_exit_2_from_argparse(argv):
    proc = subprocess.run(
        [sys.executable, "-m", "symbolink.cli.main", *argv], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "usage:" in proc.stderr
    assert "Traceback" not in proc.stderr
