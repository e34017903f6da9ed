"""``symbolink evaluate``: the paper's workspace evaluation (Table I) in one command."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from .common import (
    add_execution_options,
    bundled_plan,
    load_robot_and_scene,
    translate_file,
)
from .main import EXIT_OK


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="reproduce the paper's workspace evaluation (Table I)",
        description="Random oven poses in a box; the pancake plan once with the constraint-based "
        "controller and once with the pose-based baseline; successes per step beside the "
        "paper's numbers. Deterministic for a given seed (docs/evaluation.md).",
    )
    parser.add_argument("--plan", type=Path, default=None, help="plan (default: pancake plan)")
    parser.add_argument("--trials", type=int, default=30, help="random oven poses (default 30)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument(
        "--box",
        default="paper",
        help="where the oven is drawn: 'paper' (0.3,0.3,0.4), 'released' (0.4,0.4,0.3 shifted "
        "0.1 m forward and 0.15 m up), 'X,Y,Z' or 'X,Y,Z@OX,OY,OZ' in metres",
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="worker processes (default 1; 0 = all cores)",
    )
    parser.add_argument("--json", type=Path, default=None, metavar="FILE", help="write results")
    parser.add_argument("--plot", type=Path, default=None, metavar="FILE.png", help="bar chart")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_execution_options(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from symbolink.evaluation.figures import results_chart
    from symbolink.evaluation.protocol import PAPER_RESULTS, parse_box
    from symbolink.evaluation.runner import EvaluationConfig, run_evaluation
    from symbolink.evaluation.table import format_table

    config = EvaluationConfig(
        trials=args.trials,
        seed=args.seed,
        box=parse_box(args.box),
        jobs=args.jobs or (os.cpu_count() or 1),  # 0 = all cores; negatives are refused
    )
    translation = translate_file(args.plan or bundled_plan(), args)
    robot, scene = load_robot_and_scene(args)
    bar = None
    if not args.no_progress:
        try:  # an optional dependency (symbolink[plots]): without it, no progress bar
            from tqdm import tqdm
        except ImportError:
            tqdm = None
        if tqdm is not None:
            bar = tqdm(total=config.trials, unit="trial", file=sys.stderr, leave=False)

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.update(done - bar.n)

    try:
        evaluation = run_evaluation(translation, robot, scene, config, progress)
    finally:
        if bar is not None:
            bar.close()
    sys.stdout.write(format_table(evaluation))
    if args.json:
        _write_atomically(args.json, json.dumps(evaluation.to_wire(), indent=2) + "\n")
        print(f"json: {args.json}")
    if args.plot:
        results_chart(
            args.plot,
            {"constraint": evaluation.counts("constraint"), "pose": evaluation.counts("pose")},
            PAPER_RESULTS,
            config.trials,
            evaluation.steps,
            title=format_table(evaluation).splitlines()[0],
        )
        print(f"plot: {args.plot}")
    return EXIT_OK


def _write_atomically(path: Path, text: str) -> None:
    """Never leave a half-written results file: write beside it, then rename."""
    temporary = path.with_name(path.name + ".tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)
