"""``symbolink run PLAN``: execute a plan on the simulated robot and report every step."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from symbolink.core import SymbolinkError

from .common import (
    add_execution_options,
    add_json_option,
    add_strict_option,
    bundled_plan,
    load_robot_and_scene,
    print_json,
    strictly_failed,
    translate_file,
)
from .files import check_output, printable
from .main import EXIT_FAILED, EXIT_OK

#: [s] most simulated time per step the command line accepts.
MAX_TIMEOUT = 3600.0


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "run",
        help="execute a plan on the simulated robot",
        description="Translate PLAN and execute its steps in sequence on the simulated robot. "
        "Prints per step: reached or not, time, every weighted axis against its range, and the "
        "move/keep monitoring hints. Exit 0 when every step is reached, 1 otherwise, 2 on bad "
        "input.",
    )
    parser.add_argument(
        "plan",
        type=Path,
        nargs="?",
        default=None,
        help="plan file (default: the pancake plan; - = stdin)",
    )
    add_execution_options(parser)
    add_json_option(parser)
    add_strict_option(parser)
    parser.add_argument(
        "--plot", type=Path, default=None, metavar="FILE.png", help="draw every axis over time"
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=60.0,
        metavar="S",
        help=f"simulated seconds per step (0 < S <= {MAX_TIMEOUT:g})",
    )
    parser.add_argument(
        "--controller",
        choices=("dls", "qp"),
        default="dls",
        help="dls: the paper's dead-zone damped least squares (default); qp: a lexicographic QP "
        "with hard joint-limit and collision inequalities",
    )
    parser.add_argument(
        "--no-collisions",
        action="store_true",
        help="no collision geometry (the paper's kinematic set-up): tools may pass through objects",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from symbolink.controller import ExecutionOptions, execute

    if not (math.isfinite(args.timeout) and 0 < args.timeout <= MAX_TIMEOUT):
        raise SymbolinkError(
            f"--timeout: step_timeout must be a finite number > 0 and at most {MAX_TIMEOUT:g} s, "
            f"got {args.timeout}"
        )
    if args.plot is not None:
        check_output(args.plot, "--plot", plot=True)
    translation = translate_file(args.plan or bundled_plan(), args)
    if strictly_failed(args, translation):
        return EXIT_FAILED
    robot, scene = load_robot_and_scene(args)
    options = ExecutionOptions(
        step_timeout=args.timeout,
        record_every=0.02 if args.plot else None,
        mode=args.controller,
        collisions=not args.no_collisions,
    )
    report = execute(translation.steps, robot, scene, options)
    if args.plot:
        from symbolink.evaluation.figures import trajectory_figure

        trajectory_figure(args.plot, translation, report)
    if args.json:
        from symbolink.service.answers import IgnoredOut  # the service's wire format
        from symbolink.service.report_answers import ExecutionReportOut

        wire = ExecutionReportOut.wire_of(report)
        wire["ignored"] = [IgnoredOut.wire_of(i) for i in translation.ignored]
        print_json(wire)
    else:
        sys.stdout.write(printable(format_report(report, translation, options)))
        if args.plot:
            print(f"plot: {args.plot}")
    return EXIT_OK if report.reached else EXIT_FAILED


def _value(axis: str, value: float) -> str:
    from symbolink.core import LINEAR_AXES

    unit = "m" if axis in LINEAR_AXES else "rad"
    return f"{value:+.4f} {unit}" if math.isfinite(value) else "nan"


def _collision_lines(step) -> list[str]:
    """The step's closest pairs (the three nearest) and every penetration."""
    lines = []
    if step.min_distances:
        closest = ", ".join(
            f"{d.first}-{d.second} {d.distance * 1000:+.1f} mm" for d in step.min_distances[:3]
        )
        lines.append(f"  closest: {closest}")
    for p in step.penetrations:
        lines.append(
            f"  PENETRATION at {p.time:.2f} s: {p.first} {p.depth * 1000:.1f} mm inside {p.second}"
        )
    return lines


def _tolerance(axis: str, options) -> str:
    """The completion tolerance an axis is judged with: ``ok`` means value in range ± it."""
    from symbolink.core import LINEAR_AXES

    if axis in LINEAR_AXES:
        return f"± {options.completion_linear:g} m"
    return f"± {options.completion_angular:g} rad"


def format_report(report, translation, options=None) -> str:
    from symbolink.controller import ExecutionOptions

    options = options or ExecutionOptions()
    lines = [
        f"robot {report.robot}, scene {report.scene}, dt {report.dt} s, controller {report.mode}",
        f"an axis is ok when its value is in its range ± the completion tolerance "
        f"({options.completion_linear:g} m, {options.completion_angular:g} rad, "
        f"force {options.completion_force:g} N)",
    ]
    for step in report.steps:
        status = "reached" if step.reached else f"NOT reached ({step.reason.value})"
        lines.append(f"step {step.name}: {status} after {step.time:.2f} s")
        for chain in step.chains:
            lines.append(f"  {chain.tool} -> {chain.object} [{chain.linkage}]")
            for axis in chain.axes:
                mark = "ok" if axis.satisfied else "OUT"
                text = (
                    f"    {axis.axis:<9} {_value(axis.axis, axis.value):>14}  in {axis.range} "
                    f"{_tolerance(axis.axis, options)}"
                )
                if axis.force_range is not None:
                    text += (
                        f"  force {axis.force:+.2f} in {axis.force_range} "
                        f"± {options.completion_force:g} N"
                    )
                lines.append(f"{text}  {mark}")
        for conflict in step.conflicts:
            lines.append(f"  conflict: {conflict}")
        for finding in step.rank_conflicts:
            lines.append(
                f"  rank test (Eq. 7): {finding.first} and {finding.second} share task "
                f"directions in {finding.conflict_fraction:.0%} of {finding.samples} sampled "
                "configurations (they compete for the same motion; a hierarchy settles it if "
                "their ranges disagree)"
            )
        for event in step.events:
            lines.append(f"  {event.kind} at {event.time:.2f} s: {event.message}")
        lines += _collision_lines(step)
    if translation.ignored:
        lines.append("ignored instructions:")
        lines += [f"  {i.text.strip()[:70]}: {i.reason}" for i in translation.ignored]
    reached = sum(s.reached for s in report.steps)
    lines.append(
        f"{reached} of {len(report.steps)} steps reached, {len(report.penetrations)} penetrations"
    )
    return "\n".join(lines) + "\n"
