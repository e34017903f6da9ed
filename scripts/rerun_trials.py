"""Re-run chosen trials of a Table I run and compare them with its JSON, step by step.

Runs exactly what ``symbolink evaluate --scene paper --controller both --lookahead`` runs for
those trials (the same oven poses, seeds, pose-based targets and options; ``run_trial`` of
``evaluation/runner.py``) with the code as it is now, so a controller change can be measured on
the trials it can affect without the whole table:

    .venv/bin/python scripts/rerun_trials.py docs/results/table1_lookahead.json 0,6 2,9

prints per trial and run (dls, qp, pose) the steps reached then → now, and a last line with
the changed step counts per run. ``--json FILE`` writes the new per-trial records.
"""

from __future__ import annotations

import argparse
import json
import sys

from symbolink.cli.common import bundled_plan, translate_file
from symbolink.controller import load_robot
from symbolink.controller.reach_lookahead import Lookahead
from symbolink.evaluation.protocol import EvaluationConfig, parse_box
from symbolink.evaluation.runner import _check_plan, _pose_steps, _Setup, run_trial
from symbolink.evaluation.scenes import choose_scene, load_choice

RUNS = ("dls", "qp", "pose")


def _trial(text: str) -> tuple[int, int]:
    try:
        seed, index = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"a trial is SEED,INDEX, got {text!r}") from None
    return seed, index


def setup_of(record: dict, seeds: set[int]) -> _Setup:
    """The evaluation's shared setup for ``seeds`` of the run in ``record`` (its JSON)."""
    translation = translate_file(bundled_plan(), argparse.Namespace(ontology=None))
    robot, scene = load_choice(choose_scene(record["scene"]), load_robot(None))
    box = ",".join(str(v) for v in record["box"]) + "@" + ",".join(map(str, record["box_offset"]))
    config = EvaluationConfig(
        trials=record["trials"],
        seed=record["seed"],
        seeds=len(record["seeds"]),
        controllers=("dls", "qp") if record["controller"] == "both" else (record["controller"],),
        box=parse_box(box),
        jobs=1,
        lookahead=Lookahead() if record["protocol"]["lookahead"] else None,
    )
    tool, linkage = _check_plan(translation, config.reference)
    offsets, pose_steps = {}, {}
    for seed in seeds:
        _, pose_steps[seed] = _pose_steps(translation, robot, scene, config, seed, tool, linkage)
        offsets[seed] = config.box.sample(config.trials, seed)
    return _Setup(translation.steps, robot, scene, config, offsets, pose_steps)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("record", help="the run's --json file")
    parser.add_argument("trials", nargs="+", type=_trial, metavar="SEED,INDEX")
    parser.add_argument("--json", help="write the new per-trial records here")
    args = parser.parse_args(argv)
    with open(args.record, encoding="utf-8") as handle:
        record = json.load(handle)
    before = {(t["seed"], t["index"]): t for t in record["per_trial"]}
    unknown = [t for t in args.trials if t not in before]
    if unknown:
        parser.error(f"trials {unknown} are not in {args.record}")
    setup = setup_of(record, {seed for seed, _ in args.trials})
    changed = dict.fromkeys(RUNS, 0)
    new = []
    for task in args.trials:
        result = run_trial(setup, task).to_wire()
        new.append(result)
        for run in RUNS:
            then, now = before[task]["runs"].get(run), result["runs"].get(run)
            if then is None or now is None:
                continue
            changed[run] += sum(now.values()) - sum(then.values())
            print(f"{task[0]} {task[1]} {run} {then} -> {now}", flush=True)
    print("changed steps:", changed)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(new, handle, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
