"""Tests of the shape figures (paper Figs. 1, 3, 4, 6) and the data behind them."""

import matplotlib.image
import numpy as np
import pytest

from refdem.paper_figures import fig1_overlap, fig3_characteristic_length, fig6_size_distribution
from refdem.paper_figures.shape_figures import SHAPE_FIGURES, write_shape_figures
from refdem.shapes import BASE_RADIUS


def test_write_shape_figures_writes_non_trivial_pngs(tmp_path):
    paths = write_shape_figures(tmp_path / "figures")
    assert [path.name for path in paths] == [f"{stem}.png" for stem in SHAPE_FIGURES]
    for path in paths:
        assert path.is_file()
        # A blank or near-blank 150 dpi PNG compresses to a few kB; drawn figures are 60–110 kB.
        assert path.stat().st_size > 10_000, path.name
        pixels = matplotlib.image.imread(path)[:, :, :3]
        channels = (pixels * 255).round().astype(np.int64).reshape(-1, 3)
        colours = np.unique(channels @ np.array([1 << 16, 1 << 8, 1]))
        # Outlines, fills, arrows and anti-aliasing: far more than a handful of colours.
        assert len(colours) >= 20, path.name
        non_white = np.any(pixels < 0.95, axis=2).mean()
        assert 0.02 < non_white < 0.9, path.name


def test_fig1_contact_vectors_end_at_the_overlap_centroid():
    data = fig1_overlap.compute()
    contact = data.contact
    assert contact.area > 0.0
    assert len(contact.points) == 2
    chord = contact.points[1] - contact.points[0]
    # The normal is perpendicular to the chord and points from P towards Q (docs/model.md#overlap-geometry);
    # rounding of the intersection points ~1e-16 of the size.
    assert abs(np.dot(chord, contact.normal)) <= 1e-12 * np.linalg.norm(chord)
    assert np.dot(data.centre_q - data.centre_p, contact.normal) > 0.0


def test_fig3_monomer_definition_gives_the_shorter_characteristic_length():
    data = fig3_characteristic_length.compute()
    monomer, cluster = data.definitions
    assert data.contact.area > 0.0
    assert data.contact_pair_count == 1  # the default placement shows a single monomer contact
    # Both definitions share the force point; the monomer centres lie closer to it.
    np.testing.assert_array_equal(monomer.force_point, cluster.force_point)
    assert monomer.characteristic_length < cluster.characteristic_length
    # l = 4 r1 r2/(r1 + r2) lies between 2 min(r) and 2 max(r) (harmonic mean of r1, r2, × 2).
    for definition in data.definitions:
        lengths = [np.linalg.norm(definition.lever_1), np.linalg.norm(definition.lever_2)]
        assert 2 * min(lengths) <= definition.characteristic_length <= 2 * max(lengths)


def test_fig6_exact_density_is_normalised_and_matches_the_sample():
    unit = 3.0 * BASE_RADIUS**2
    grid = np.linspace(unit * 0.75**2, unit * 1.25**2, 200_001)
    density = fig6_size_distribution.area_density(grid)
    step = grid[1] - grid[0]
    # Trapezoidal rule on a density with a log-kink: error ~1e-9 at 2e5 points.
    assert np.trapezoid(density, dx=step) == pytest.approx(1.0, abs=1e-6)
    # E[3 r² X Y] = 3 r² E[X]² = 3 r².
    assert np.trapezoid(grid * density, dx=step) == pytest.approx(unit, rel=1e-6)
    data = fig6_size_distribution.compute()
    assert len(data.areas) == 1400
    # Sample mean of 1400 draws: σ(XY) = √((1 + 1/48)² − 1) ≈ 0.205, standard error
    # 0.205/√1400 ≈ 0.55 % of the mean; allow four standard errors.
    assert np.mean(data.areas) == pytest.approx(unit, rel=0.022)
    assert np.all((data.areas >= unit * 0.75**2) & (data.areas < unit * 1.25**2))


@pytest.mark.parametrize(
    "module", [fig1_overlap, fig3_characteristic_length, fig6_size_distribution]
)
def test_unknown_config_key_is_refused(module):
    with pytest.raises(ValueError, match="unknown"):
        module.compute({"no_such_key": 1})
