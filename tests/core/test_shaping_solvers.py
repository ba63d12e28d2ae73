"""The shaping stage's solvers: each move's speed scale (`_solve_scale`) and running sums within
moves (`segment_cumsum`), against plain definitions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from holdframe.core import shaping
from holdframe.core.shaping import _at_index, _solve_scale, segment_cumsum


@st.composite
def problems(draw):
    """Moves of terms min(speed + κ · gain, cap) and the sum each must reach."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 400))
    label = np.sort(rng.integers(0, int(rng.integers(1, 8)), n))
    label = np.unique(label, return_inverse=True)[1]
    count = int(label.max()) + 1
    speed = rng.uniform(0, 2, n) * (rng.random(n) < 0.9)
    cap = np.where(rng.random(n) < 0.2, np.inf, speed * rng.uniform(0.3, 6, n))
    cap = np.where(rng.random(n) < 0.05, 1e14, cap)  # a cap that never binds, far above
    gain = None if draw(st.booleans()) else rng.uniform(0, 1, n) * (rng.random(n) < 0.8)
    start = np.bincount(label, weights=np.minimum(speed, cap), minlength=count)
    return speed, cap, label, start * rng.uniform(0.8, 4, count), gain


def total(speed, cap, label, kappa, gain):
    g = speed if gain is None else gain
    return np.bincount(label, weights=np.minimum(speed + kappa[label] * g, cap))


@pytest.mark.parametrize("newton_steps", [1, 12])
@given(problems())
def test_the_speed_scale_is_the_least_that_reaches_each_moves_sum(newton_steps, problem):
    speed, cap, label, want, gain = problem
    old = shaping.NEWTON_STEPS
    shaping.NEWTON_STEPS = newton_steps  # 1: the exact solver takes most moves
    try:
        result = _solve_scale(speed, cap, label, want, gain)
    finally:
        shaping.NEWTON_STEPS = old
    kappa = result - 1.0 if gain is None else result
    assert np.all(kappa >= 0)
    got = total(speed, cap, label, kappa, gain)
    start = total(speed, cap, label, np.zeros(len(want)), gain)
    assert np.all(kappa[start >= want] == 0)  # reached from the start: nothing to add
    most = total(speed, cap, label, np.full(len(want), 1e30), gain)  # every term capped
    reachable = (most >= want * (1 + 1e-9)) & (start < want)
    np.testing.assert_allclose(got[reachable], want[reachable], rtol=1e-9)
    # the least such κ: a hair less falls short, unless κ is 0 (the sum reached from the start)
    less = total(speed, cap, label, kappa * (1 - 1e-6), gain)
    moving = reachable & (kappa > 0)
    assert np.all(less[moving] < want[moving])
    beyond = most < want * (1 - 1e-9)  # want more than every term capped gives: all capped
    np.testing.assert_allclose(got[beyond], most[beyond], rtol=1e-9)


def test_running_sums_within_labels_ignore_a_huge_label_before():
    rng = np.random.default_rng(3)
    sizes = np.array([700, 3, 1, 40, 0, 129, 2000])
    label = np.repeat(np.arange(len(sizes)), sizes)
    values = rng.uniform(0, 1, (len(label), 2))
    values[label == 0] *= 1e15  # a running total over everything would lose the rest
    first = np.searchsorted(label, np.arange(len(sizes)))
    got = segment_cumsum(values, label, first, sizes)
    for k in range(len(sizes)):
        np.testing.assert_array_equal(got[label == k], np.cumsum(values[label == k], axis=0))


@given(
    values=st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=1, max_size=40),
    fractions=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=40),
)
def test_at_index_is_numpys_interpolation_to_the_last_bit(values, fractions):
    v = np.array(values)
    index = np.array(fractions) * (len(v) - 1)
    index = np.r_[index, 0.0, len(v) - 1.0, np.floor(index)]
    expected = np.interp(index, np.arange(len(v)), v)
    assert np.array_equal(_at_index(v, index), expected)
