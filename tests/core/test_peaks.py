"""core.peaks equals scipy's find_peaks and uniform_filter1d, which it replaces on the
command line's path (importing scipy.signal took longer than a retime)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.ndimage import uniform_filter1d
from scipy.signal import find_peaks as scipy_find_peaks

from holdframe.core.peaks import find_peaks, uniform_filter_nearest


def signals(draw, max_size: int = 400) -> np.ndarray:
    """Random walks, noise and step signals, with runs of equal values (plateaus, ties)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(1, max_size))
    kind = draw(st.sampled_from(["walk", "noise", "steps", "sine"]))
    if kind == "walk":
        x = np.cumsum(rng.normal(size=n))
    elif kind == "noise":
        x = rng.normal(size=n)
    elif kind == "steps":
        x = rng.integers(0, 4, size=n).astype(float)  # many ties and plateaus
    else:
        x = np.sin(np.linspace(0, rng.uniform(1, 60), n)) + 0.01 * rng.normal(size=n)
    if draw(st.booleans()):
        x = np.round(x, 1)  # ties between separate peaks
    if draw(st.booleans()):
        x[rng.random(n) < 0.3] = 0.0  # rests: exact zeros
    return x * draw(st.sampled_from([1.0, 1e-6, 1e6]))


@st.composite
def signal(draw):
    return signals(draw)


@settings(max_examples=300, deadline=None)
@given(signal(), st.integers(1, 60))
def test_running_mean_is_scipys_bit_for_bit(x, size):
    size = min(size, len(x))
    assert np.array_equal(
        uniform_filter_nearest(x, size), uniform_filter1d(x, size=size, mode="nearest")
    )


@settings(max_examples=300, deadline=None)
@given(
    signal(),
    st.one_of(st.none(), st.floats(-2, 2)),
    st.one_of(st.none(), st.floats(1, 40)),
    st.one_of(st.none(), st.floats(0, 3)),
)
def test_peaks_are_scipys(x, height, distance, prominence):
    scale = float(np.max(np.abs(x))) or 1.0
    h = None if height is None else height * scale
    p = None if prominence is None else prominence * scale
    expected, _ = scipy_find_peaks(x, height=h, distance=distance, prominence=p)
    found = find_peaks(x, height=h, distance=distance, prominence=p)
    assert found.tolist() == expected.tolist()


def test_long_signal_with_far_bases():
    """Peaks whose bases lie thousands of samples away (a rising trend under the peaks)."""
    rng = np.random.default_rng(5)
    t = np.linspace(0, 1, 200_000)
    x = t * 50 + np.sin(t * 900) + 0.1 * rng.normal(size=t.size)
    for signal_ in (x, -x, x[::-1]):
        expected, _ = scipy_find_peaks(signal_, prominence=0.5, distance=30)
        assert find_peaks(signal_, prominence=0.5, distance=30).tolist() == expected.tolist()


@settings(max_examples=200, deadline=None)
@given(signal(), st.integers(0, 40))
def test_running_median_is_scipys(x, half):
    from scipy.ndimage import median_filter

    from holdframe.core.peaks import running_median_nearest

    size = 2 * half + 1
    assert np.array_equal(running_median_nearest(x, size), median_filter(x, size, mode="nearest"))
