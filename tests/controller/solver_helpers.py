"""Helpers of the solver tests (``test_solver.py``, ``test_solver_damping_floor.py``)."""

from __future__ import annotations

import numpy as np
from symbolink.controller.solver import TaskLevel

NQ = 7


def random_level(rng, m, weights=None) -> TaskLevel:
    weights = np.ones(m) if weights is None else np.asarray(weights, dtype=float)
    return TaskLevel(rng.normal(size=(m, NQ)), rng.normal(size=m), weights)


def damped_reference(jacobian, velocity, weights, damping):
    """(W J)⁺ W ẏ with the damped pseudo-inverse written through the SVD: Σ σ/(σ²+λ²)."""
    u, s, vt = np.linalg.svd(weights[:, None] * jacobian, full_matrices=False)
    return vt.T @ ((s / (s**2 + damping**2)) * (u.T @ (weights * velocity)))
