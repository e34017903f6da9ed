"""The compiled kernels (controller/jit.py) against the arithmetic they replace."""

from __future__ import annotations

import numpy as np
from symbolink.controller.batch import ChainBatch
from symbolink.controller.damper_kernel import approach_bounds, due_pairs, needed_pairs, screen
from symbolink.controller.linkage import linkage_pose
from symbolink.controller.linkages import KERNELS
from symbolink.controller.linkages.compiled import CODES, chain_terms, compiled
from symbolink.controller.task import ChainTask
from symbolink.controller.tool_motion import no_tool_terms
from symbolink.core import Linkage

CART = Linkage.CARTESIAN


def _random_pose(rng) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = linkage_pose(CART, rng.uniform(-1.5, 1.5, 6))
    return pose


def test_every_kind_has_a_compiled_branch_equal_to_its_kernel():
    """chain_terms dispatches each registered kind to that kind's own pose_terms."""
    rng = np.random.default_rng(7)
    kinds = list(KERNELS)
    assert set(kinds) == set(CODES) and all(compiled(kind) for kind in kinds)
    entries = [6 + len(KERNELS[kind].entries) for kind in kinds]
    starts = np.cumsum([0, *entries[:-1]]).astype(np.intp)
    for _ in range(20):
        inverse = np.stack([np.linalg.inv(_random_pose(rng))[:3] for _ in kinds])
        poses = np.stack([_random_pose(rng), _random_pose(rng)])
        slots = rng.integers(0, 2, len(kinds)).astype(np.intp)
        out = np.full(sum(entries), np.nan)
        codes = np.array([CODES[kind] for kind in kinds], dtype=np.intp)
        chain_terms(inverse, poses, slots, codes, starts, out)
        for c, kind in enumerate(kinds):
            m = inverse[c] @ poses[slots[c]]
            expected = KERNELS[kind].pose_terms(
                m[0, 0], m[1, 0], m[2, 0], m[2, 1], m[2, 2], m[0, 3], m[1, 3], m[2, 3]
            )
            got = out[starts[c] : starts[c] + entries[c]]
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_the_chain_by_chain_path_equals_the_compiled_dispatch(make_chain):
    """A kind without a compiled branch goes chain by chain through its kernel: same rows."""
    tasks = [
        ChainTask.from_constraint(make_chain(Linkage.CYLINDRICAL, "oven", {"pitch": (-0.2, 0.2)})),
        ChainTask.from_constraint(make_chain(CART, "world", {"yaw": (2.0, 2.0), "z": (0, 1)})),
        ChainTask.from_constraint(make_chain(Linkage.SPHERICAL, "oven", {"distance": (0.2, 0.3)})),
    ]
    rng = np.random.default_rng(3)
    objects = [(_random_pose(rng)[:3, :3], rng.normal(size=3)) for _ in tasks]
    fast = ChainBatch(tasks, objects, [0, 1, 0], 7)
    slow = ChainBatch(tasks, objects, [0, 1, 0], 7)
    slow._compiled = False
    for _ in range(20):
        poses = [_random_pose(rng), _random_pose(rng)]
        jacobians = rng.normal(size=(2, 6, 7))
        fast.evaluate(poses, jacobians)
        slow.evaluate(poses, jacobians)
        np.testing.assert_allclose(fast.rows, slow.rows, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(fast.targets, slow.targets, rtol=1e-12, atol=1e-12)
        assert fast.complete == slow.complete


def test_the_broad_phase_kernel_accumulates_motion_until_a_pair_is_due():
    """moved += R |Δq|; a pair is due once moved reaches its slack, and starts again at 0."""
    reach = np.array([[1.0, 0.0], [0.5, 0.5]])
    last, moved = np.zeros(2), np.zeros(2)
    slack = np.array([0.25, 1.0])
    assert due_pairs(reach, np.array([0.1, 0.1]), last, moved, slack).tolist() == []
    np.testing.assert_allclose(moved, [0.1, 0.1])
    np.testing.assert_array_equal(last, [0.1, 0.1])
    assert due_pairs(reach, np.array([0.3, 0.1]), last, moved, slack).tolist() == [0]
    np.testing.assert_allclose(moved, [0.0, 0.2])


def test_needed_pairs_are_the_active_ones_the_approach_bound_might_violate():
    active = np.array([0, 2], dtype=np.intp)
    distances, safety = np.array([0.05, 0.5, 0.03]), np.array([0.01, 0.01, 0.01])
    gain_per_span = np.array([10.0, 10.0, 10.0])
    approach = np.array([0.3, 9.0, 0.1])  # h = 0.4, -, 0.2
    pairs, limits = needed_pairs(active, approach, distances, safety, gain_per_span)
    assert pairs.tolist() == []
    approach[2] = 0.25
    pairs, limits = needed_pairs(active, approach, distances, safety, gain_per_span)
    assert pairs.tolist() == [2]
    np.testing.assert_allclose(limits, [0.2])


def test_screen_counts_the_needed_pairs_and_the_look_ahead_pairs_in_one_call():
    """screen = approach_bounds, needed_pairs' count and the look-ahead's pairs, floors and
    trial configuration, on random pairs (some inside their floor, some far)."""
    rng = np.random.default_rng(11)
    dt, tolerance = 0.005, 1e-6
    for _ in range(200):
        n, nv = 4, 7
        reach = rng.uniform(0.0, 1.0, (n, nv))
        qdot, q = rng.normal(0.0, 1.0, nv), rng.normal(0.0, 1.0, nv)
        distances = rng.uniform(-0.01, 0.1, n)
        safety = rng.uniform(0.0, 0.02, n)
        gain_per_span = rng.uniform(1.0, 20.0, n)
        active = np.flatnonzero(rng.random(n) < 0.5).astype(np.intp)
        approach, near, floors = np.full(n, np.nan), np.zeros(n, np.intp), np.zeros(n)
        trial = np.zeros(nv)
        needed, count = screen(
            active, reach, qdot, distances, safety, gain_per_span, dt, tolerance, q, approach,
            near, floors, trial, *no_tool_terms(n, nv),
        )  # fmt: skip
        expected = approach_bounds(reach, qdot)
        np.testing.assert_array_equal(approach, expected)
        assert needed == needed_pairs(active, expected, distances, safety, gain_per_span)[0].size
        close = np.flatnonzero(np.maximum(distances - safety, 0) + tolerance <= expected * dt)
        assert near[:count].tolist() == close.tolist()
        np.testing.assert_array_equal(
            floors[:count], np.minimum(distances, safety)[close] - tolerance
        )
        if count:
            np.testing.assert_array_equal(trial, q + dt * qdot)


def test_after_warm_up_a_step_compiles_nothing(make_pancake_steps, robot, scene):
    """warm_up compiles (or loads) every kernel a cycle of either mode calls: a new step's
    cycles then add no compiled signature (no control cycle waits for the compiler)."""
    from symbolink.controller import ExecutionOptions, StepController, warm_up
    from symbolink.controller.jit import signature_count

    warm_up()
    before = signature_count()
    rng = np.random.default_rng(5)
    for step in make_pancake_steps():
        for mode in ("dls", "qp"):
            controller = StepController(step, robot, scene, ExecutionOptions(mode=mode))
            for _ in range(15):
                q = rng.uniform(robot.q_lower, robot.q_upper)
                controller.command(q)
    assert signature_count() == before
