"""symbolink: symbolic action designators to constraint sets on a virtual linkage.

The library in four calls (each imports its layer only when called, so ``import symbolink``
stays light)::

    import symbolink
    kb = symbolink.load_kb()                                    # the bundled ontology
    plan = symbolink.translate("('lift', 'spatula')", kb)       # text or a plan file
    report = symbolink.execute(plan)                            # on the bundled robot and scene
    print(report.reached, symbolink.evaluate(trials=2).counts("constraint"))

The layers underneath (``symbolink.grammar``, ``.kb``, ``.controller``, ``.evaluation``) give
every option; these four cover the common path.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from symbolink.controller import ExecutionReport
    from symbolink.core import Translation
    from symbolink.evaluation.runner import Evaluation
    from symbolink.kb import KnowledgeBase

__version__ = "0.1.0"

__all__ = ["__version__", "evaluate", "execute", "load_kb", "translate"]

PathLike = str | os.PathLike[str]


def load_kb(ontology: PathLike | None = None, *, use_cache: bool = True) -> KnowledgeBase:
    """Load, reason on and compile an ontology (None: the bundled one), in any OWL syntax
    Protégé saves; cached after the first load (see :func:`symbolink.kb.load_knowledge`)."""
    from symbolink.kb import load_knowledge

    return load_knowledge(ontology, use_cache=use_cache)


def translate(source: str | Path, kb: KnowledgeBase | None = None) -> Translation:
    """Designators, triples or a ``(plan ...)`` → constraint sets per step.

    ``source`` is the text itself, or a :class:`~pathlib.Path` of a plan file. ``kb`` defaults
    to the bundled knowledge base. Instructions that cannot be completed are in ``.ignored``.
    """
    from symbolink.grammar import parse_file, parse_text
    from symbolink.kb import translate_plan

    plan = parse_file(source) if isinstance(source, Path) else parse_text(source)
    return translate_plan(plan, kb if kb is not None else load_kb())


def execute(
    translation: Translation,
    *,
    robot: PathLike | None = None,
    scene: PathLike | None = None,
    **options: Any,
) -> ExecutionReport:
    """Execute every step of ``translation`` on a robot (URDF; default the bundled arm with a
    spatula) in a scene (JSON; default the pancake scene). ``options`` are
    :class:`~symbolink.controller.ExecutionOptions` fields (``step_timeout=30.0``, ...)."""
    from symbolink.controller import ExecutionOptions, load_robot, load_scene
    from symbolink.controller import execute as run

    return run(translation, load_robot(robot), load_scene(scene), ExecutionOptions(**options))


def evaluate(
    plan: str | Path | None = None, *, kb: KnowledgeBase | None = None, **config: Any
) -> Evaluation:
    """The paper's workspace evaluation (Table I) of ``plan`` (default: the pancake plan).
    ``config`` are :class:`~symbolink.evaluation.runner.EvaluationConfig` fields (``trials``,
    ``seed``, ``box``, ``jobs``); ``.counts("constraint")`` / ``.counts("pose")`` are the
    successes per step."""
    from importlib import resources

    from symbolink.controller import load_robot, load_scene
    from symbolink.evaluation.runner import EvaluationConfig, run_evaluation

    if plan is None:
        plan = Path(str(resources.files("symbolink.examples").joinpath("pancake.plan")))
    translation = translate(plan, kb)
    return run_evaluation(translation, load_robot(), load_scene(), EvaluationConfig(**config))
