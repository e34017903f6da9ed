"""``symbolink figures DIR``: the paper's figures 3 and 4 from the controller's own functions."""

from __future__ import annotations

import argparse
from pathlib import Path

from symbolink.core import SymbolinkError

from .files import printable
from .main import EXIT_OK


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "figures",
        help="draw figures 3 (range controller) and 4 (joint-limit avoidance)",
        description="Figure 3: desired velocity (Eq. 2a) and weight (Eq. 2b) over the task value; "
        "figure 4: the joint-limit avoidance velocity (Eq. 4) over a joint's range, with the "
        "executor's default activation distance and maximum velocity.",
    )
    parser.add_argument("out", type=Path, help="output directory (created if missing)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from symbolink.controller import ExecutionOptions
    from symbolink.evaluation.figures import joint_limit_figure, range_controller_figure

    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        shown = printable(str(args.out))
        raise SymbolinkError(f"{shown!r} exists and is not a directory") from None
    except OSError as error:
        raise SymbolinkError(
            f"cannot create the directory {printable(str(args.out))!r}: {error.strerror}"
        ) from None
    defaults = ExecutionOptions()
    written = [
        range_controller_figure(args.out / "fig3_range_controller.png"),
        joint_limit_figure(
            args.out / "fig4_joint_limit_avoidance.png",
            distance=defaults.joint_limit_distance,
            max_velocity=defaults.joint_limit_velocity,
        ),
    ]
    for path in written:
        print(path)
    return EXIT_OK
