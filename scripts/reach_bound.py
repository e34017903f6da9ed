"""Which steps of Table I trials are provably out of the arm's reach: the joint-limit
relaxation of ``evaluation/reach_relaxation.py`` (shoulder, elbow and wrist limits; branch and
bound) per trial, for the paper scene with any box.

    .venv/bin/python scripts/reach_bound.py --step under --trials 0,0 5,2

prints seed, index, step, the verdict (UNREACHABLE: proven; POSSIBLE: the relaxation has a
configuration; UNDECIDED: out of budget) and the boxes examined.
"""

from __future__ import annotations

import argparse
import sys

from symbolink.controller import load_robot
from symbolink.evaluation.protocol import PAPER_BOX, Box, parse_box
from symbolink.evaluation.reach_relaxation import STEPS, arm_of, decide
from symbolink.evaluation.runner import _moved
from symbolink.evaluation.scenes import choose_scene, load_choice


def pancake_centre(seed: int, index: int, box: Box = PAPER_BOX, trials: int = 10):
    """(Arm, the pancake's centre [m]) of trial ``index`` of ``seed`` on the paper scene."""
    robot, scene = load_choice(choose_scene("paper"), load_robot(None))
    scene = _moved(scene, "oven", box.sample(trials, seed)[index])
    return arm_of(robot, scene), scene.object_pose("pancake").translation


def _trial(text: str) -> tuple[int, int]:
    try:
        seed, index = (int(v) for v in text.split(","))
    except ValueError:
        message = f"a trial is SEED,INDEX (e.g. 0,3), got {text!r}"
        raise argparse.ArgumentTypeError(message) from None
    if seed < 0 or index < 0:
        raise argparse.ArgumentTypeError(f"seed and index must be >= 0, got {text!r}")
    return seed, index


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--step", choices=tuple(STEPS), default="under")
    parser.add_argument("--trials", nargs="+", type=_trial, required=True, metavar="SEED,INDEX")
    parser.add_argument("--box", default="paper", help="the oven's box (default paper)")
    parser.add_argument("--per-seed", type=int, default=10, help="trials per seed (default 10)")
    parser.add_argument("--budget", type=int, default=20000, help="boxes at most (default 20000)")
    args = parser.parse_args(argv)
    if args.per_seed < 1 or args.budget < 1:
        parser.error("--per-seed and --budget must be >= 1")
    box = parse_box(args.box)
    for seed, index in args.trials:
        if index >= args.per_seed:
            parser.error(f"trial index {index} is not below --per-seed {args.per_seed}")
        arm, centre = pancake_centre(seed, index, box, args.per_seed)
        verdict, examined, _ = decide(arm, centre, args.step, args.budget)
        print(f"{seed} {index} {args.step} {verdict} {examined}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
