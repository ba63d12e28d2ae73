"""The spacing chart in the editor follows every control, and the timeline has a tick per frame."""

import numpy as np
import pytest
from PySide6.QtWidgets import QApplication


def test_the_spacing_chart_follows_a_control(window, qtbot):
    window.open_example("stroke")
    chart_widget = window.timing_chart
    assert chart_widget.isVisible()
    before = window.doc.spacing_chart()
    image_before = chart_widget.grab().toImage()
    window.panel.sigma_s.spin.setValue(400)  # the control, as typed: σs 0.4 s
    QApplication.processEvents()
    after = window.doc.spacing_chart()
    assert after is not before
    assert not np.allclose(
        after.result.positions[: len(before.result.positions)],
        before.result.positions[: len(after.result.positions)],
    )
    np.testing.assert_array_equal(after.original.positions, before.original.positions)
    assert chart_widget.grab().toImage() != image_before  # and it is drawn again
    # every hold of the result is a diamond on its row: the chart's holds are the result's
    frames = {n for _, n in after.result.holds}
    assert max(frames) >= 4


def test_the_spacing_chart_counts_each_hold_as_the_rest_of_the_editor(window, qtbot):
    window.open_example("stroke")
    for sigma_ms in (150, 400):  # (at its first value and after a change)
        window.panel.sigma_s.spin.setValue(sigma_ms)
        QApplication.processEvents()
        doc = window.doc
        table = doc.hold_table()
        # the frames the canvas's diamonds, the plots and the timing panel's Hold list give
        listed = sorted(n for n in table.frames if n >= 2)
        assert listed and sorted(n for _, n in doc.spacing_chart().result.holds) == listed
        assert [doc.hold_frames(h) for h in table.holds] == list(table.frames)


def test_the_timeline_has_a_tick_per_chart_frame(window):
    window.open_example("stroke")
    timeline = window.transport.timeline
    start, end = window.doc.time_range()
    frames = (end - start) * window.doc.chart_fps  # (not a whole number of them)
    assert timeline.frames == pytest.approx(frames) and frames % 1 > 0.01
    xs, every = timeline.tick_positions()
    assert every >= 1 and len(xs) == int(frames) // every + 1
    assert np.all(np.diff(xs) > 0)
    # each tick at its frame's time: the whole range lasts `frames` of their spacings (the
    # last tick short of the end by the part of a frame the shot lacks)
    groove, handle = timeline._groove_and_handle()
    per_frame = (xs[1] - xs[0]) / every
    assert per_frame * frames == pytest.approx(max(groove.width() - handle.width(), 1))
    window.doc.set_chart_fps(12.0)
    assert timeline.frames == pytest.approx((end - start) * 12)


def test_a_hold_label_at_the_end_of_the_chart_is_drawn_whole(window, qtbot, monkeypatch):
    """A hold at the end of the path had its ×N label drawn past the chart's right edge."""
    from PySide6.QtGui import QPainter

    window.open_example("stroke")
    doc = window.doc
    last = max(doc.holds, key=lambda h: h.source)
    doc.set_hold_weight(last.source, 3.0)  # the rest at the end made a hold of whole frames
    QApplication.processEvents()
    chart = window.timing_chart
    drawn = []
    real = QPainter.drawText

    def record(painter, *args):
        if len(args) == 2 and isinstance(args[1], str) and args[1].startswith("×"):
            drawn.append((args[0].x(), painter.fontMetrics().horizontalAdvance(args[1])))
        return real(painter, *args)

    monkeypatch.setattr(QPainter, "drawText", record)
    chart.resize(chart.width() + 1, chart.height())  # drawn afresh
    chart.grab()
    assert drawn
    rightmost = max(drawn)
    assert rightmost[0] + rightmost[1] <= chart.width()


def test_a_hold_label_never_runs_into_the_next_diamond(window, monkeypatch):
    """Holds close together: a label that would run into the next hold's diamond is left out
    ("×4" with a diamond in it read "◆×◆4")."""
    from PySide6.QtCore import QPointF
    from PySide6.QtGui import QPainter

    window.open_example("stroke")
    chart = window.timing_chart
    labels, diamonds = [], []
    real_text, real_pixmap = QPainter.drawText, QPainter.drawPixmap

    def text(painter, *args):
        if len(args) == 2 and isinstance(args[1], str) and args[1].startswith("×"):
            at = args[0]
            labels.append((at.x(), at.y(), painter.fontMetrics().horizontalAdvance(args[1])))
        return real_text(painter, *args)

    def stamp(painter, *args):
        if len(args) == 2 and isinstance(args[0], QPointF):  # a diamond: its centre
            half = args[1].width() / args[1].devicePixelRatio() / 2
            diamonds.append((args[0].x() + half, args[0].y() + half))
        return real_pixmap(painter, *args)

    monkeypatch.setattr(QPainter, "drawText", text)
    monkeypatch.setattr(QPainter, "drawPixmap", stamp)
    for width in range(150, 40, -10):  # narrower until the holds crowd together
        labels.clear()
        diamonds.clear()
        chart.resize(width, chart.height())
        QApplication.processEvents()
        chart.grab()
        if labels and len(diamonds) > len(labels):  # (some labels left out)
            break
    assert labels and len(diamonds) > len(labels), width
    r = 4.0
    for left, y, advance in labels:
        row = [x for x, dy in diamonds if abs(dy - (y - 3)) < 0.5 and x - r > left]
        assert all(x - r >= left + advance for x in row), (left, advance, row)


def test_a_long_hold_crowded_by_a_short_one_is_labelled_before_its_diamond(window, monkeypatch):
    """A ×13 whose label would cover a ×2's diamond just after it was left unlabelled while
    the ×2 kept its label: the longer hold is labelled first, before its diamond if need be,
    and no label covers a diamond."""
    from PySide6.QtGui import QImage, QPainter

    window.open_example("stroke")
    chart = window.timing_chart
    chart.resize(600, chart.height())
    xs = chart.xs_of([0.0, 1.0])
    step = 12 / (xs[1] - xs[0])  # the ×2's diamond 12 px after the ×13's: inside its label
    holds = ((0.4, 13), (0.4 + step, 2))
    labels = []
    real = QPainter.drawText

    def text(painter, *args):
        if len(args) == 2 and isinstance(args[1], str) and args[1].startswith("×"):
            labels.append((args[0].x(), args[1]))
        return real(painter, *args)

    monkeypatch.setattr(QPainter, "drawText", text)
    image = QImage(chart.size(), QImage.Format.Format_ARGB32_Premultiplied)
    painter = QPainter(image)
    chart._holds(painter, holds, 30.0)
    painter.end()
    assert sorted(t for _, t in labels) == ["×13", "×2"]
    xs = chart.xs_of([p for p, _ in holds])
    (left13,) = [x for x, t in labels if t == "×13"]
    assert left13 < xs[0]  # before its diamond, where nothing else is


def test_holds_at_one_place_keep_their_labels_and_an_inserted_one_is_purple(window, monkeypatch):
    """A hold inserted at the end pose beside the end's own hold: the longer one lost its
    label (each took the other's diamond for a neighbour's), and every diamond on the chart
    was red, the inserted ones too."""
    from PySide6.QtCore import QPointF
    from PySide6.QtGui import QImage, QPainter

    from holdframe.ui import theme
    from holdframe.ui.theme import qcolor

    chart = window.timing_chart
    chart.resize(400, chart.height())
    texts = []
    real = QPainter.drawText

    def text(painter, *args):
        if len(args) == 2 and isinstance(args[0], QPointF):
            texts.append((args[1], painter.pen().color().name()))
        return real(painter, *args)

    monkeypatch.setattr(QPainter, "drawText", text)
    image = QImage(chart.width(), chart.height(), QImage.Format.Format_ARGB32_Premultiplied)
    image.fill(0)
    painter = QPainter(image)
    y = 30.0
    chart._holds(painter, ((0.5, 12), (0.5, 49)), y, (True, False))
    painter.end()
    assert sorted(texts) == sorted(
        [("×49", qcolor(theme.HOLD).name()), ("×12", qcolor(theme.INSERTED).name())]
    )
    x = round(chart.xs_of([0.5])[0])
    colours = {
        image.pixelColor(x + dx, round(y - 4) + dy).name() for dx in (-1, 0, 1) for dy in (-1, 0, 1)
    }
    assert qcolor(theme.INSERTED).name() in colours  # drawn over the red one at its place


def test_the_chart_tells_an_inserted_hold_from_the_others(window):
    """The chart's result row says which of its holds were inserted (drawn purple)."""
    window.open_example("stroke")
    doc = window.doc
    assert not any(doc.spacing_chart().result.inserted)
    doc.insert_hold(0.6, 8)
    row = doc.spacing_chart().result
    assert len(row.inserted) == len(row.holds) and sum(row.inserted) == 1
    ((_place, frames),) = [h for h, f in zip(row.holds, row.inserted, strict=True) if f]
    assert frames == 8
    doc.undo_stack.undo()
    assert not any(doc.spacing_chart().result.inserted)
