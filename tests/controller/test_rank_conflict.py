"""Eq. 7 (errata): chains that fight over the same joints conflict; disjoint ones do not."""

from __future__ import annotations

import numpy as np
import pytest
from symbolink.controller.angles import ControllerInputError
from symbolink.controller.rank_conflict import rank_conflict

NQ = 7


def samples(rng, count=20):
    return [rng.normal(size=(3, NQ)) for _ in range(count)]


def test_identical_jacobians_conflict_everywhere():
    rng = np.random.default_rng(1)
    first = samples(rng)
    result = rank_conflict(first, [j.copy() for j in first])
    assert result.conflict and result.conflict_fraction == 1.0
    assert not result.orthogonal
    assert result.samples == 20
    assert (result.ranks == [3, 3, 3]).all()


def test_chains_on_disjoint_joints_neither_conflict_nor_interfere():
    rng = np.random.default_rng(2)
    first, second = [], []
    for _ in range(20):
        arm = np.zeros((3, NQ))
        arm[:, :4] = rng.normal(size=(3, 4))
        wrist = np.zeros((3, NQ))
        wrist[:, 4:] = rng.normal(size=(3, 3))
        first.append(arm)
        second.append(wrist)
    result = rank_conflict(first, second)
    assert not result.conflict and result.conflict_fraction == 0.0
    assert result.orthogonal


def test_independent_but_coupled_rows_do_not_conflict_but_interfere():
    rng = np.random.default_rng(3)
    first, second = samples(rng), samples(rng)  # 3 + 3 generic rows in 7 DOF: independent
    result = rank_conflict(first, second)
    assert not result.conflict
    assert not result.orthogonal


def test_too_many_rows_for_the_joints_conflict():
    rng = np.random.default_rng(4)
    first = [rng.normal(size=(6, NQ)) for _ in range(5)]
    second = [rng.normal(size=(6, NQ)) for _ in range(5)]
    result = rank_conflict(first, second)
    assert result.conflict and (result.ranks == [6, 6, 7]).all()


def test_conflict_in_some_configurations_only_is_a_fraction():
    rng = np.random.default_rng(5)
    first, second = samples(rng, 10), samples(rng, 10)
    for k in range(3):  # at three samples the second chain repeats one row of the first
        second[k][0] = first[k][1]
    result = rank_conflict(first, second)
    assert result.conflict
    assert result.conflict_fraction == pytest.approx(0.3)


def test_only_weighted_rows_count():
    rng = np.random.default_rng(6)
    first = samples(rng, 5)
    second = [np.vstack([j[0], rng.normal(size=(2, NQ))]) for j in first]  # shares row 0
    assert rank_conflict(first, second).conflict
    weights_2 = np.array([0.0, 1.0, 1.0])  # the shared row is free in the second chain
    assert not rank_conflict(first, second, weights_2=weights_2).conflict
    weights_1 = np.array([0.0, 1.0, 1.0])
    assert not rank_conflict(first, second, weights_1=weights_1).conflict
    # nothing weighted: trivially no conflict
    assert not rank_conflict(first, second, weights_1=np.zeros(3)).conflict


def test_bad_input_is_reported():
    rng = np.random.default_rng(7)
    with pytest.raises(ControllerInputError, match="per sample"):
        rank_conflict(samples(rng, 2), samples(rng, 3))
    with pytest.raises(ControllerInputError, match="at least one"):
        rank_conflict([], [])
    with pytest.raises(ControllerInputError, match=r"\(m, 7\)"):
        rank_conflict(samples(rng, 1), [np.zeros((3, 6))])
    with pytest.raises(ControllerInputError, match="weights"):
        rank_conflict(samples(rng, 1), samples(rng, 1), weights_1=np.ones(4))
