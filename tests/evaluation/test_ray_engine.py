"""Trials on a local Ray instance give the same per-trial results as the local pool."""

from __future__ import annotations

from symbolink.evaluation.protocol import Box
from symbolink.evaluation.ray_engine import RayEngine
from symbolink.evaluation.runner import EvaluationConfig, LocalPool, run_evaluation
from symbolink.evaluation.scenes import choose_scene, load_choice


def test_a_small_sweep_on_ray_equals_the_local_pool(pancake_translation, robot):
    robot, scene = load_choice(choose_scene("paper"), robot)
    config = EvaluationConfig(
        trials=1, seeds=2, box=Box((0.3, 0.3, 0.4)), constraint_timeout=4, pose_timeout=2
    )
    local = run_evaluation(pancake_translation, robot, scene, config, engine=LocalPool(1))
    on_ray = run_evaluation(pancake_translation, robot, scene, config, engine=RayEngine(jobs=2))
    assert [t.to_wire() for t in on_ray.trials] == [t.to_wire() for t in local.trials]
    assert [(t.seed, t.index) for t in on_ray.trials] == [(0, 0), (1, 0)]
