"""Is a step of a Table I trial reachable at all? A search for a configuration that passes the
step's completion test without a collision, independent of the controller.

For each trial (seed, index) of the paper's scene and box, bounded least squares
(``scipy.optimize.least_squares``; scipy comes with qpsolvers; joint limits as bounds)
minimises, from several starts, the step's range violations beyond ``--tolerance`` × the
completion tolerance (0.015 m, 0.05 rad) on its weighted axes, plus 3 × how far each checked
pair is below its damper's safety distance (less 0.5 mm). A best maximum residual below 1e-4
is a configuration the step accepts. The search is local, so "none found" is evidence, not
proof (docs/evaluation.md gives the cases where a controller reached a step the search did
not). Starts: four configurations that solved the approach on other trials, then ``--starts``
uniform random ones (seeded).

    .venv/bin/python scripts/reach_feasibility.py --step under --trials 0,0 5,2 --starts 24

prints one line per trial: seed, index, step, the best residual [m or rad], FOUND or none, the
best configuration [deg]. Minutes per trial on a loaded 2-core machine.

``--witness`` adds starts from the relaxation of ``evaluation/reach_relaxation.py``: if it
proves the step out of reach the trial prints UNREACHABLE and is not searched; else the blade
pose and elbow of its witness are solved for joint angles (least squares within the joint
limits, from ``--witness-starts`` random starts) and those come first. ``--neighbours`` also
starts from the configurations found on the trials listed before.

``--bound`` (under step only) instead proves unreachability where it can, without a search: the
shoulder (A2's origin, fixed by A1) and the wrist centre (A6's origin, on A7's axis, so fixed in
the blade's frame at ``t``) are at most ``R`` = the sum of the joint offsets A2→A6 apart (0.79 m).
The step accepts only blade positions within ``ρ`` = hypot(0.015, 0.018) m of the pancake's
centre (distance 0 ± 0.015 m, height −0.003…0 ± 0.015 m) and orientations ``Rz(ψ) Ry(roll)
Rx(yaw)`` in the world with |roll|, |yaw| ≤ 0.05 + 0.05 rad (any heading ψ), so the wrist centre
lies within ``ρ`` of the set ``p_c + Rz(ψ) A t`` with A a rotation by at most 0.2 rad: its
elevation angle within ±0.2 rad of ``t``'s, any heading. The smallest distance ``D`` from the
shoulder to that set, minus ``ρ``, is a lower bound (the other rows and collisions only
remove configurations): ``D − ρ > R`` means no configuration of the arm passes the step's
completion test. Prints seed, index, the bound [m], R [m], UNREACHABLE or possible.
"""

from __future__ import annotations

import argparse
import sys
import warnings

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares
from symbolink.cli.common import bundled_plan, translate_file
from symbolink.controller import ExecutionOptions, StepController, load_robot
from symbolink.controller.reach_lookahead import goal_residual
from symbolink.evaluation import reach_relaxation as relaxation
from symbolink.evaluation.protocol import PAPER_BOX
from symbolink.evaluation.runner import _moved
from symbolink.evaluation.scenes import choose_scene, load_choice

#: configurations [deg] that solved the approach at low ovens (found by this search)
KNOWN = (
    (-83, 90, 70, -45, 11, 112, -82),
    (118, -88, -111, -16, 16, 120, -58),
    (-70, 103, 130, -31, -38, 120, -52),
    (-80, 89, -108, 41, -170, 112, -75),
)
COMPLETION = (0.015, 0.05)  # [m], [rad]: the completion test's tolerances


def _trial(text: str) -> tuple[int, int]:
    try:
        seed, index = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"a trial is SEED,INDEX (e.g. 0,3), got {text!r}"
        ) from None
    if seed < 0 or not 0 <= index < 30:
        raise argparse.ArgumentTypeError(f"seed must be >= 0 and index in 0..29, got {text!r}")
    return seed, index


def _residual(controller: StepController, robot, tolerance: float):
    """The controller's own goal residual (:func:`~symbolink.controller.reach_lookahead.
    goal_residual`), the ranges widened by ``tolerance`` × the completion tolerance."""
    return goal_residual(controller, robot, (tolerance * COMPLETION[0], tolerance * COMPLETION[1]))


def search(seed: int, index: int, step: int, starts: int, tolerance: float, first=()):
    """The best (residual, configuration) for step ``step`` of trial ``index`` of ``seed``;
    ``first``: configurations [rad] to start from before the known and the random ones."""
    translation = translate_file(bundled_plan(), argparse.Namespace(ontology=None))
    robot, scene = trial_scene(seed, index, 30)
    controller = StepController(
        translation.steps[step], robot, scene, ExecutionOptions(rank_samples=0)
    )
    residual = _residual(controller, robot, tolerance)
    lower, upper = robot.q_lower, robot.q_upper
    rng = np.random.default_rng(0)
    candidates = list(first) + [np.radians(np.array(k, dtype=float)) for k in KNOWN]
    candidates += [rng.uniform(lower + 0.02, upper - 0.02) for _ in range(starts)]
    best = (np.inf, candidates[0])
    for q0 in candidates:
        result = least_squares(
            residual, np.clip(q0, lower, upper), bounds=(lower, upper), max_nfev=300, diff_step=1e-4
        )
        cost = float(np.abs(result.fun).max())
        if cost < best[0]:
            best = (cost, result.x)
        if cost < 1e-4:
            break
    return best


def trial_scene(seed: int, index: int, per_seed: int = 10):
    """(mounted robot, scene with the oven moved) of trial ``index`` of ``seed`` (of
    ``per_seed`` trials per seed: the first ten poses of a seed do not depend on it)."""
    robot, scene = load_choice(choose_scene("paper"), load_robot(None))
    return robot, _moved(scene, "oven", PAPER_BOX.sample(per_seed, seed)[index])


def reach_bound(seed: int, index: int) -> tuple[float, float]:
    """(lower bound [m] on the shoulder–wrist distance the under step needs, the arm's R [m])."""
    robot, scene = trial_scene(seed, index)
    model, data = robot.model, robot.model.createData()
    q = np.zeros(robot.nq)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    blade = data.oMf[robot.frame_id(scene.robot_frame("spatula"))]
    wrist, shoulder = data.oMi[6].translation, data.oMi[2].translation  # A6's and A2's origins
    t = blade.rotation.T @ (wrist - blade.translation)  # the wrist centre in the blade's frame
    arm = sum(float(np.linalg.norm(model.jointPlacements[j].translation)) for j in (3, 4, 5, 6))
    world = scene.object_pose("world")  # z vertical
    base = world.inverse().compose(scene.base)
    s = base.rotation @ shoulder + base.translation
    centre = world.inverse().compose(scene.object_pose("pancake")).translation
    d = centre - s
    length = float(np.linalg.norm(t))
    rho = float(np.hypot(0.015, 0.018))
    elevation = float(np.arcsin(t[2] / length))
    e = np.linspace(elevation - 0.2, elevation + 0.2, 4001)
    squared = d @ d + length**2 + 2 * length * (d[2] * np.sin(e) - np.hypot(d[0], d[1]) * np.cos(e))
    return float(np.sqrt(max(squared.min(), 0.0))) - rho, arm


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--step", choices=("approach", "under"), default="under")
    parser.add_argument("--trials", nargs="+", type=_trial, required=True, metavar="SEED,INDEX")
    parser.add_argument("--starts", type=int, default=24, help="random starts (default 24)")
    parser.add_argument("--bound", action="store_true", help="under: the reach bound (docstring)")
    parser.add_argument("--witness", action="store_true", help="start from reach_bound's witness")
    parser.add_argument("--witness-starts", type=int, default=8, help="its IK starts (default 8)")
    parser.add_argument("--neighbours", action="store_true", help="start from earlier trials'")
    parser.add_argument(
        "--tolerance", type=float, default=1.0, help="x the completion tolerance (default 1)"
    )
    args = parser.parse_args(argv)
    if args.starts < 0 or not 0 < args.tolerance <= 1:
        parser.error("--starts must be >= 0 and --tolerance in (0, 1]")
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    step = ("approach", "under").index(args.step)
    if args.bound:
        for seed, index in args.trials:
            bound, arm = reach_bound(seed, index)
            verdict = "UNREACHABLE" if bound > arm else "possible"
            print(f"{seed} {index} under {bound:.4f} {arm:.4f} {verdict}", flush=True)
        return 0
    solved: list[np.ndarray] = []
    for seed, index in args.trials:
        first = list(solved) if args.neighbours else []
        if args.witness:
            robot, scene = trial_scene(seed, index, 30)
            arm = relaxation.arm_of(robot, scene)
            centre = scene.object_pose("pancake").translation
            proof, _, witness = relaxation.decide(arm, centre, args.step)
            if proof == "UNREACHABLE":
                print(f"{seed} {index} {args.step} - UNREACHABLE", flush=True)
                continue
            if witness is not None:
                first = (
                    relaxation.witness_starts(robot, scene, witness, args.witness_starts) + first
                )
        cost, q = search(seed, index, step, args.starts, args.tolerance, first)
        verdict = "FOUND" if cost < 1e-4 else "none"
        if cost < 1e-4:
            solved.append(q)
        degrees = np.round(np.degrees(q)).astype(int).tolist()
        print(f"{seed} {index} {args.step} {cost:.4f} {verdict} {degrees}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
