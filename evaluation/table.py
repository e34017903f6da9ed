"""Table I as text: ours beside the paper's, in the paper's layout, with Wilson 95 % intervals."""

from __future__ import annotations

from .protocol import PAPER_RESULTS, PAPER_TRIALS
from .runner import Evaluation


def format_table(evaluation: Evaluation) -> str:
    steps = evaluation.steps
    config = evaluation.config
    size = " x ".join(f"{v:g}" for v in config.box.size)
    offset = ", ".join(f"{v:g}" for v in config.box.offset)
    n = len(evaluation.trials)
    seeds = evaluation.seeds
    seed_text = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {seeds[0]}..{seeds[-1]}"
    mount = (evaluation.tool_mount or {}).get("name", "urdf")
    header = f"{'':<26}" + "".join(f"{s:>10}" for s in steps) + f"{'total':>10}"
    modes = evaluation.config.controllers
    rows = [(f"constraint-based ({mode})", evaluation.counts(mode)) for mode in modes]
    rows += [
        ("pose-based (ours)", evaluation.counts("pose")),
        ("constraint-based (paper)", PAPER_RESULTS["constraint"]),
        ("pose-based (paper)", PAPER_RESULTS["pose"]),
    ]
    lines = [
        f"Workspace evaluation: {n} trials ({config.trials} x {len(seeds)} seeds; paper: "
        f"{PAPER_TRIALS}), {seed_text}, scene {evaluation.scene}, tool mount {mount}, "
        f"oven box {size} m, offset ({offset}) m",
        header,
    ]
    for label, counts in rows:
        lines.append(
            f"{label:<26}"
            + "".join(f"{counts.get(s, '-'):>10}" for s in steps)  # the paper has 4 steps
            + f"{counts['total']:>10}"
        )
    lines.append("Wilson 95 % intervals of the success rate [%]:")
    runs = [(f"constraint-based ({m})", m) for m in modes] + [("pose-based", "pose")]
    for label, controller in runs:
        ci = evaluation.intervals(controller)
        cells = [*steps, "total"]
        lines.append(
            f"{label:<26}"
            + "".join(f"{f'{100 * ci[c][0]:.0f}-{100 * ci[c][1]:.0f}':>10}" for c in cells)
        )
    if config.collisions:
        lines.append(
            "steps failed by penetration (> "
            f"{1000 * config.penetration_limit:g} mm): "
            + ", ".join(
                f"{label.split(' ')[0]} {run}: {evaluation.penetrations(run)}"
                for label, run in runs
            )
        )
    else:
        lines.append("collisions not checked (--no-collisions)")
    if config.physics:
        physics = evaluation.physics_summary()
        lines.append(
            f"physics (MuJoCo replay): {physics['flipped']} of {physics['trials_all_steps']} "
            "trials that reached all steps flipped the pancake"
        )
    return "\n".join(lines) + "\n"
