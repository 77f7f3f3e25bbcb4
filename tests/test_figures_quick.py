"""The paper's simulation figures at quick size, and the pictures of refdem.render.

The quick set (all figures, 19 biaxial variants of ``QUICK_FIGURE_CELL``, one seed) runs ONCE per
module into a temporary folder (about 630 s of CPU in all, ~5–6 minutes on two idle cores;
18.5 minutes were measured on the shared, loaded machine). Set
``REFDEM_FIGURES_DIR`` to reuse a folder that ``refdem figures --quick --out DIR`` filled:
finished runs are not redone, the figures are rewritten.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest

from refdem.biaxial.summary import read_summary
from refdem.campaigns.scheduler import run_dir
from refdem.paper_figures.biaxial_runs import QUICK_FIGURE_CELL, variant
from refdem.paper_figures.figure_sets import FIGURE_MODULES, run_figures
from refdem.render import SnapshotRecorder, contact_force_magnitude, snapshot, write_animation, write_snapshot_png
from refdem.runner import run_with_output
from refdem.scene import Scene
from refdem.simulation import Simulation

EXPECTED_FILES = (
    "fig5_cell.png", "fig7_elongation.png", "fig9_composite.png", "fig10_constriction_e1.png",
    "fig11_constriction_e1.4.png", "fig12_constriction_e1.8.png", "fig_y_quarter.png", "results.md",
    "fig5_compression.gif",
)


@pytest.fixture(scope="module")
def quick_figures(tmp_path_factory) -> Path:
    out_dir = Path(os.environ.get("REFDEM_FIGURES_DIR") or tmp_path_factory.mktemp("figures_quick"))
    run_figures(list(FIGURE_MODULES), "quick", out_dir, workers=2, scheduler=None)
    return out_dir


def peak_deviator(out_dir: Path, **changes) -> float:
    return read_summary(run_dir(out_dir, variant(QUICK_FIGURE_CELL, **changes)))["measures"]["peak_deviator"]


def test_every_figure_is_written(quick_figures):
    for name in EXPECTED_FILES:
        path = quick_figures / name
        assert path.exists() and path.stat().st_size > 0, name
    # the measured strength ratio in results.md is the one the run folders give
    solid = dict(monomers=1, constriction=0.0)
    ratio = peak_deviator(quick_figures, elongation=1.8, **solid) / peak_deviator(quick_figures, elongation=1.0, **solid)
    row = next(line for line in (quick_figures / "results.md").read_text().splitlines()
               if line.startswith("| elongation 1.0 → 1.8, solid dodecagons |"))
    assert row.rstrip(" |").rsplit("|", 1)[1].strip() == f"×{ratio:.3f}"


def pressed_squares(overlap_depth: float, side: float = 0.01) -> Scene:
    return Scene.from_dict({
        "effects": ["normal_elastic"],
        "parameters": {"youngs_modulus": 1.0e7, "density": 2640.0, "dt": "auto"},
        "output": {"every": 5},
        "bodies": [
            {"name": "left", "shape": {"rectangle": [side, side]}, "position": [0.0, 0.0]},
            {"name": "right", "shape": {"rectangle": [side, side]}, "position": [side - overlap_depth, 0.0]},
        ],
    })


def test_force_colour_is_the_contact_force_magnitude():
    overlap_depth, side, youngs_modulus = 1.0e-4, 0.01, 1.0e7
    magnitude = contact_force_magnitude(Simulation(pressed_squares(overlap_depth, side)))
    # docs/model.md#contact-law: F_el = Y A / l, A = side * delta, lever arms |r| = (side - delta) / 2 from each
    # centre to the overlap centroid, so l = 4 r r / (r + r) = side - delta
    expected = youngs_modulus * side * overlap_depth / (side - overlap_depth)
    # clipping axis-aligned squares is exact up to coordinate rounding, ~1e-16 / (delta / side)
    np.testing.assert_allclose(magnitude, [expected, expected], rtol=1e-10)


def test_snapshots_vtp_and_animation(tmp_path):
    simulation = Simulation(pressed_squares(1.0e-4))
    recorder = SnapshotRecorder(tmp_path / "snapshots")
    run_with_output(simulation, tmp_path / "run", 20, on_output=recorder)
    vtp_files = sorted((tmp_path / "snapshots").glob("step_*.vtp"))
    assert len(vtp_files) == 5  # step 0 and every 5 steps
    piece = ElementTree.parse(vtp_files[-1]).getroot().find("PolyData/Piece")
    assert piece.get("NumberOfPolys") == "2"
    gif = write_animation(tmp_path / "snapshots", tmp_path / "run.gif")
    from PIL import Image

    with Image.open(gif) as image:
        assert image.n_frames == 5
    png = write_snapshot_png(snapshot(simulation), tmp_path / "final.png")
    assert png.stat().st_size > 0
