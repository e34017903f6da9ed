"""``symbolink evaluate``: the paper's workspace evaluation (Table I) in one command."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import os
import sys
from pathlib import Path

from .common import add_execution_options, bundled_plan, translate_file
from .files import check_output, write_atomically
from .main import EXIT_OK


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="reproduce the paper's workspace evaluation (Table I)",
        description="Random oven poses in a box; the pancake plan once with the constraint-based "
        "controller and once with the pose-based baseline; successes per step beside the "
        "paper's numbers. Deterministic for a given seed (docs/evaluation.md).",
    )
    _add_protocol_arguments(parser)
    _add_running_arguments(parser)
    parser.add_argument("--json", type=Path, default=None, metavar="FILE", help="write results")
    parser.add_argument("--plot", type=Path, default=None, metavar="FILE.png", help="bar chart")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_execution_options(parser)
    for action in parser._actions:  # --scene here also takes a name (evaluation/scenes.py)
        if action.dest == "scene":
            action.type = str
            action.metavar = "NAME|FILE"
            action.help = "paper (default: the authors' set-up), onaxis, or a scene JSON file"
    parser.set_defaults(func=run)


def _add_protocol_arguments(parser: argparse.ArgumentParser) -> None:
    """What is evaluated: plan, trials and seeds, mount, controller, box."""
    parser.add_argument("--plan", type=Path, default=None, help="plan (default: pancake plan)")
    parser.add_argument("--trials", type=int, default=30, help="random oven poses (default 30)")
    parser.add_argument("--seed", type=int, default=0, help="first random seed (default 0)")
    parser.add_argument(
        "--seeds",
        type=int,
        default=1,
        help="run seeds SEED..SEED+K-1, each with --trials oven poses (default 1)",
    )
    parser.add_argument(
        "--tool-mount",
        default=None,
        help="where the blade sits on the flange: authors, onaxis, perpendicular, hand "
        "(default: the scene's; docs/evaluation.md)",
    )
    parser.add_argument(
        "--controller",
        default="dls",
        choices=("dls", "qp", "both"),
        help="constraint-based controller mode: dls (default, the paper's dead-zone damped "
        "least squares), qp (hard inequalities, hierarchy) or both side by side",
    )
    parser.add_argument(
        "--no-collisions",
        action="store_true",
        help="kinematic only: no collision geometry, no penetration check",
    )
    parser.add_argument(
        "--posture",
        action="store_true",
        help="with the controller's posture task for the bundled arm (named scenes only; "
        "controller/posture.py; off by default: docs/evaluation.md says why)",
    )
    parser.add_argument(
        "--lookahead",
        action="store_true",
        help="with the controller's reach look-ahead (every mode and the baseline alike; "
        "controller/reach_lookahead.py, docs/controller.md)",
    )
    parser.add_argument(
        "--box",
        default="paper",
        help="where the oven is drawn: 'paper' (0.3,0.3,0.4), 'released' (0.4,0.4,0.3 shifted "
        "0.1 m forward and 0.15 m up), 'X,Y,Z' or 'X,Y,Z@OX,OY,OZ' in metres",
    )


def _add_running_arguments(parser: argparse.ArgumentParser) -> None:
    """How it runs: workers, physics replay, engine, sweep."""
    parser.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="worker processes (default 1; 0 = all cores)",
    )
    parser.add_argument(
        "--physics",
        action="store_true",
        help="replay every trial that reaches all steps in MuJoCo with a free-body pancake "
        "and count the flips (evaluation/physics.py)",
    )
    parser.add_argument(
        "--physics-plot",
        type=Path,
        default=None,
        metavar="FILE.png",
        help="draw the MuJoCo replay of the nominal oven pose frame by frame",
    )
    parser.add_argument(
        "--engine",
        choices=("local", "ray"),
        default="local",
        help="where trials run: local process pool (default) or Ray tasks (needs the "
        "[cluster] extra; docs/evaluation.md)",
    )
    parser.add_argument(
        "--address",
        default=None,
        help="Ray cluster address for --engine ray (default: start a local Ray instance "
        "with --jobs CPUs)",
    )
    parser.add_argument(
        "--sweep",
        action="store_true",
        help="instead of one table: every tool mount x the boxes paper, released and a 0.6 m "
        "cube (--box is ignored); --json and --plot get the sweep",
    )


def run(args: argparse.Namespace) -> int:
    from symbolink.controller import load_robot
    from symbolink.evaluation.protocol import EvaluationError
    from symbolink.evaluation.runner import run_evaluation
    from symbolink.evaluation.scenes import choose_scene, load_choice
    from symbolink.evaluation.table import format_table

    for option, path, plot in (
        ("--json", args.json, False),
        ("--plot", args.plot, True),
        ("--physics-plot", args.physics_plot, True),
    ):
        if path is not None:
            check_output(path, option, plot=plot)
    translation = translate_file(args.plan or bundled_plan(), args)
    choice = choose_scene(None if args.scene is None else str(args.scene), args.tool_mount)
    config = _config(args, choice)
    engine = None
    if args.engine == "ray":
        from symbolink.evaluation.ray_engine import RayEngine

        engine = RayEngine(args.address, config.jobs)
    elif args.address is not None:
        raise EvaluationError("--address needs --engine ray")
    robot, scene = load_choice(choice, load_robot(args.robot))
    if args.sweep:
        return _sweep(args, translation, robot, scene, choice, config, engine)
    with _progress_bar(args, config.trials * config.seeds) as progress:
        evaluation = run_evaluation(
            translation,
            robot,
            scene,
            config,
            progress,
            scene_name=choice.name,
            tool_mount=choice.mount.to_wire(robot),
            engine=engine,
        )
    sys.stdout.write(format_table(evaluation))
    _write_results(args, evaluation)
    if args.physics_plot:
        _physics_plot(args.physics_plot, translation, robot, scene, choice, config)
    return EXIT_OK


def _config(args: argparse.Namespace, choice):
    """The evaluation's protocol settings from the command line (``--posture`` needs a named
    scene: the posture is the bundled arm's)."""
    from symbolink.controller.reach_lookahead import Lookahead
    from symbolink.evaluation.protocol import EvaluationError, parse_box
    from symbolink.evaluation.runner import EvaluationConfig
    from symbolink.evaluation.scenes import SCENES

    config = EvaluationConfig(
        trials=args.trials,
        seed=args.seed,
        seeds=args.seeds,
        physics=args.physics,
        controllers=("dls", "qp") if args.controller == "both" else (args.controller,),
        collisions=not args.no_collisions,
        box=parse_box(args.box),
        jobs=args.jobs or (os.cpu_count() or 1),  # 0 = all cores; negatives are refused
        lookahead=Lookahead() if args.lookahead else None,
    )
    if not args.posture:
        return config
    if choice.posture is None:
        raise EvaluationError(
            f"--posture needs a named scene ({', '.join(SCENES)}): the posture is the bundled "
            f"arm's, and scene {choice.name!r} is a file"
        )
    return dataclasses.replace(config, posture=choice.posture)


@contextlib.contextmanager
def _progress_bar(args: argparse.Namespace, total: int):
    """A ``progress(done, total)`` callback drawing a bar on stderr (tqdm, an optional
    dependency: without it, or with ``--no-progress``, no bar)."""
    tqdm = None
    if not args.no_progress:
        try:  # symbolink[plots]
            from tqdm import tqdm
        except ImportError:
            tqdm = None
    bar = None if tqdm is None else tqdm(total=total, unit="trial", file=sys.stderr, leave=False)

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.update(done - bar.n)

    try:
        yield progress
    finally:
        if bar is not None:
            bar.close()


def _write_results(args: argparse.Namespace, evaluation) -> None:
    """``--json`` (written atomically) and ``--plot`` (the paper's bars beside ours)."""
    from symbolink.evaluation.figures import results_chart
    from symbolink.evaluation.protocol import PAPER_RESULTS
    from symbolink.evaluation.table import format_table

    if args.json:
        write_atomically(args.json, json.dumps(evaluation.to_wire(), indent=2) + "\n")
        print(f"json: {args.json}")
    if args.plot:
        results_chart(
            args.plot,
            {"constraint": evaluation.counts("constraint"), "pose": evaluation.counts("pose")},
            PAPER_RESULTS,
            len(evaluation.trials),
            evaluation.steps,
            title=format_table(evaluation).splitlines()[0],
            intervals={c: evaluation.intervals(c) for c in ("constraint", "pose")},
        )
        print(f"plot: {args.plot}")


def _physics_plot(path: Path, translation, robot, scene, choice, config) -> None:
    """The MuJoCo replay of the nominal oven pose, frame by frame, with its verdict."""
    from symbolink.evaluation.physics_figure import nominal_replay, physics_frames_figure

    result, reached = nominal_replay(
        translation, robot, scene, mode=config.controllers[0], collisions=config.collisions
    )
    steps = ", ".join(f"{k} {'ok' if v else 'failed'}" for k, v in reached.items())
    verdict = "flipped" if result.flipped else "not flipped"
    physics_frames_figure(
        path,
        result,
        scene,
        f"MuJoCo replay at the nominal oven pose ({choice.name}, mount "
        f"{choice.mount.name}{'' if config.collisions else ', collision avoidance off'}): "
        f"{steps}; pancake {verdict}, final n_z = {result.normal_z:+.2f}",
    )
    print(f"physics plot: {path}")


def _sweep(args, translation, base_robot, scene, choice, config, engine) -> int:
    from symbolink.controller import load_robot
    from symbolink.evaluation.sweep import format_sweep, run_sweep, sweep_chart

    rows = run_sweep(
        translation,
        load_robot(args.robot),  # unmounted: each row applies its own mount
        scene,
        config,
        engine_for=lambda: engine,
        scene_name=choice.name,
    )
    title = (
        f"Mount sweep, scene {choice.name}: {config.trials} trials x {config.seeds} seeds per "
        f"cell from seed {config.seed}"
    )
    sys.stdout.write(title + "\n" + format_sweep(rows))
    if args.json:
        data = {"scene": choice.name, "trials": config.trials, "seed": config.seed}
        data |= {"seeds": config.seeds, "rows": rows}
        write_atomically(args.json, json.dumps(data, indent=2) + "\n")
        print(f"json: {args.json}")
    if args.plot:
        sweep_chart(args.plot, rows, title)
        print(f"plot: {args.plot}")
    return EXIT_OK
