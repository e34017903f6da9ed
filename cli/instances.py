"""``symbolink instances PLAN --step NAME``: allowed tool poses of a step (figures 5 and 6)."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from symbolink.core import UnknownNameError

from .common import (
    add_execution_options,
    bundled_plan,
    load_kb,
    load_robot_and_scene,
    parse_plan_file,
)
from .files import check_output
from .main import EXIT_OK


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "instances",
        help="sample and draw the tool poses a step allows (the paper's figures 5 and 6)",
        description="Sample tool poses that satisfy a step's constraint set, mark which the "
        "robot can reach from its start configuration, and draw them around the objects. With "
        "--without NAME the step is also sampled without that constraint and drawn in red "
        "(figure 6: lift with and without 'keep over oven').",
    )
    parser.add_argument("plan", type=Path, nargs="?", default=None, help="plan (default: pancake)")
    parser.add_argument("--step", required=True, help="the step to sample, e.g. approach")
    parser.add_argument("--n", type=int, default=50, help="instances to sample (default 50)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--without", default=None, metavar="NAME", help="compare without it")
    parser.add_argument("--plot", type=Path, default=None, metavar="FILE.png")
    parser.add_argument("--no-reach", action="store_true", help="skip the reachability check")
    add_execution_options(parser)
    parser.set_defaults(func=run)


def _step_without(plan, step_name: str, drop: str):
    step = next(s for s in plan.steps if s.name == step_name)
    names = [i.name for i in step.instructions]
    if drop not in names:
        raise UnknownNameError(f"constraint of step {step_name!r}", drop, [n for n in names if n])
    kept = tuple(i for i in step.instructions if i.name != drop)
    return dataclasses.replace(plan, steps=(dataclasses.replace(step, instructions=kept),))


def run(args: argparse.Namespace) -> int:
    from symbolink.evaluation.figures import instances_figure
    from symbolink.evaluation.instances import check_reachable, sample_instances
    from symbolink.evaluation.protocol import EvaluationError
    from symbolink.kb import translate_plan

    if args.n < 1:
        raise EvaluationError(f"--n must be >= 1 instances, got {args.n}")
    if not 0 <= args.seed < 2**32:
        raise EvaluationError(f"--seed must be a whole number in 0..{2**32 - 1}, got {args.seed}")
    if args.plot is not None:
        check_output(args.plot, "--plot", plot=True)
    plan = parse_plan_file(args.plan or bundled_plan())
    kb = load_kb(args)
    translation = translate_plan(plan, kb)
    step = translation.step(args.step)
    robot, scene = load_robot_and_scene(args)
    groups = [(f"{args.step}", step, "tab:grey")]
    if args.without:
        reduced = translate_plan(_step_without(plan, args.step, args.without), kb).steps[0]
        groups.append((f"{args.step} without {args.without}", reduced, "tab:red"))
    drawn = []
    for label, constraint_set, color in groups:
        instances = sample_instances(constraint_set, scene, args.n, args.seed)
        if not args.no_reach:
            instances = check_reachable(instances, constraint_set, robot, scene)
        reached = sum(1 for i in instances if i.reachable)
        reach_text = "" if args.no_reach else f", {reached} reachable by the robot"
        print(f"{label}: {len(instances)} allowed poses sampled{reach_text}")
        drawn.append((label, instances, color))
    if args.plot:
        instances_figure(args.plot, scene, drawn, f"Allowed instances: step {args.step}")
        print(f"plot: {args.plot}")
    return EXIT_OK
