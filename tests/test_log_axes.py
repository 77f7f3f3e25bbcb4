"""Log axes carry labels at powers of ten only, at least two of them, whatever the data span."""

from __future__ import annotations

import math

import pytest
from matplotlib.figure import Figure

from refdem.io import write_figure_png
from refdem.log_axes import label_decades


def visible_labels(axis, which: str) -> list[tuple[float, str]]:
    """(tick value, label text) of the ticks inside the limits that carry a label after drawing."""
    low, high = sorted(axis.get_view_interval())
    ticks = axis.get_minor_ticks() if which == "minor" else axis.get_major_ticks()
    locations = axis.get_minorticklocs() if which == "minor" else axis.get_majorticklocs()
    return [(float(location), tick.label1.get_text()) for tick, location in zip(ticks, locations)
            if low <= location <= high and tick.label1.get_text()]


@pytest.mark.parametrize("low, high", [(0.02, 0.5), (8.0, 64.0), (1.2e-3, 4e-1), (1e-9, 1e-1), (3.0, 3.5)])
def test_only_decades_are_labelled(low, high, tmp_path):
    figure = Figure()
    axes = figure.subplots()
    axes.loglog([low, high], [high, low], "o-")
    write_figure_png(tmp_path / "figure.png", figure)  # draws, after label_decades
    for axis in (axes.xaxis, axes.yaxis):
        assert visible_labels(axis, "minor") == []
        major = visible_labels(axis, "major")
        assert len(major) >= 2, major
        assert all(math.isclose(math.log10(value), round(math.log10(value))) for value, _ in major), major
        view_low, view_high = sorted(axis.get_view_interval())
        assert view_low <= low and view_high >= high  # the data stay inside


def test_linear_axes_and_inverted_log_axes_keep_their_direction():
    figure = Figure()
    axes = figure.subplots()
    axes.plot([1.0, 2.0], [0.03, 0.3])
    axes.set_yscale("log")
    axes.set_ylim(0.3, 0.03)
    x_limits = axes.get_xlim()
    label_decades(axes)
    assert axes.get_xlim() == x_limits
    top, bottom = axes.get_ylim()
    assert top > bottom and bottom <= 0.03 and top >= 0.3
