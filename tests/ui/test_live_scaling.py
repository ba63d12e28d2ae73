"""Nothing per change grows faster than the samples: hold markers, ticks, the timing chart."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from holdframe.ui.timing_overlay import MARKER_SIZE, stack_markers


def _stack_reference(xs: list[float], ys: list[float]) -> list[float]:
    """The stacking rule, checked against every marker placed before: a marker moves up by
    2.5 marker sizes while it overlaps one (at most once per marker before it)."""
    placed: list[tuple[float, float]] = []
    for x, y in zip(xs, ys, strict=True):
        for _ in range(len(placed)):
            if not any(
                abs(px - x) < 2 * MARKER_SIZE and abs(py - y) < 2 * MARKER_SIZE for px, py in placed
            ):
                break
            y -= 2.5 * MARKER_SIZE
        placed.append((x, y))
    return [y for _x, y in placed]


# places on a coarse lattice (many markers at one place, as holds at one pose) and off it
_coordinate = st.one_of(
    st.integers(0, 6).map(lambda i: 10.0 * i),
    st.floats(-100.0, 200.0, allow_nan=False),
)


@given(st.lists(st.tuples(_coordinate, _coordinate), max_size=60))
def test_markers_stack_as_the_rule_says(points):
    xs = [x for x, _y in points]
    ys = [y for _x, y in points]
    assert stack_markers(xs, ys) == _stack_reference(xs, ys)


def test_markers_at_one_place_stack_into_one_column():
    ys = stack_markers([50.0] * 400, [300.0] * 400)
    assert ys == _stack_reference([50.0] * 400, [300.0] * 400)
    assert len(set(ys)) == 400 and max(ys) == 300.0  # each one above the last
