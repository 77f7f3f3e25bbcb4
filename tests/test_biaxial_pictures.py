"""``refdem run biaxial --vtk-every N --animate`` on a tiny cell: the observables columns, the
pictures, the ParaView series (read back with VTK) and the recorded start/peak/end states."""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from refdem.biaxial_pictures import load_moments
from refdem.cli import main
from refdem.biaxial.compression import compression_simulation
from refdem.biaxial.preparation import PREPARED, Prepared
from refdem.biaxial.cell import cell_from_table
from refdem.io import load_npz, read_csv
from refdem.scene import read_toml
from refdem.simulation import preferred_engine

vtk = pytest.importorskip("vtk")

OBSERVABLE_COLUMNS = ("sxx", "syy", "sxy", "p", "q", "stress_direction", "particle_contacts", "Z", "Z_m",
                      "rattler_fraction", "fabric_a", "fabric_direction", "force_fabric_a", "force_fabric_direction")
PICTURES = ("stress_strain.png", "observables.png", "force_chains.png", "contact_normals.png",
            "force_distribution.png", "compression.gif")


TINY_CELL = """
[biaxial_cell]
particles = 9
max_strain = 0.004
lid_speed = 0.025
dt_fraction = 0.1
output_every = 100
max_settle_time = 0.15
"""
"""Nine particles, a short preparation, a coarse step: seconds, not minutes. The preparation
misses its end criteria (nine particles do not come to rest under the servo in 0.15 s), so the
run is forced: these tests read the pictures, not the physics."""


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("biaxial")
    (folder / "cell.toml").write_text(TINY_CELL)
    out_dir = folder / "run"
    assert main(["run", str(folder / "cell.toml"), "--out", str(out_dir), "--vtk-every", "400", "--animate",
                 "--force-compression", "--quiet"]) == 0
    return out_dir


def test_the_time_series_has_the_observables(tiny_run):
    columns = read_csv(tiny_run / "compression" / "timeseries.csv")
    for name in OBSERVABLE_COLUMNS:
        assert name in columns and np.isfinite(columns[name]).all(), name
    # the deviator and the mean stress are those of the three components
    np.testing.assert_allclose(columns["p"], 0.5 * (columns["sxx"] + columns["syy"]), rtol=1e-12)
    np.testing.assert_allclose(columns["q"], np.hypot(0.5 * (columns["sxx"] - columns["syy"]), columns["sxy"]),
                               rtol=1e-12)


def test_every_picture_is_written(tiny_run):
    for name in PICTURES:
        assert (tiny_run / name).stat().st_size > 0, name
    from PIL import Image

    frames = sorted((tiny_run / "compression" / "frames").glob("step_*.npz"))
    with Image.open(tiny_run / "compression.gif") as image:
        assert image.n_frames == len(frames) > 1


def test_the_peak_picture_is_the_state_of_the_largest_lid_stress(tiny_run):
    columns = read_csv(tiny_run / "compression" / "timeseries.csv")
    moments = load_moments(tiny_run / "compression")
    assert moments["start"].strain == columns["strain"][0]
    assert moments["peak"].strain == columns["strain"][int(np.argmax(columns["sigma1"]))]
    assert moments["end"].strain == columns["strain"][-1]


def test_the_paraview_series_of_the_compression(tiny_run):
    folder = tiny_run / "compression" / "paraview"
    columns = read_csv(tiny_run / "compression" / "timeseries.csv")
    steps = [int(step) for step in columns["step"] if step % 400 == 0]
    entries = ElementTree.parse(folder / "contacts.pvd").getroot().findall("Collection/DataSet")
    assert [entry.get("file") for entry in entries] == [f"contacts_{step:08d}.vtp" for step in steps]
    times = dict(zip(columns["step"].astype(int).tolist(), columns["time"].tolist()))
    np.testing.assert_allclose([float(entry.get("timestep")) for entry in entries], [times[step] for step in steps],
                               rtol=1e-12)
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(folder / f"particles_{steps[-1]:08d}.vtp"))
    reader.Update()
    assert reader.GetOutput().GetNumberOfPolys() == 4 + 9  # walls and dodecagons
    # the first frame is the compression's first state, which prepared.npz rebuilds exactly: its
    # lines are the touching body pairs of a contact evaluation there (the row's contact count
    # is that of the step's evaluation at the predicted state, which differs by the contacts
    # opening or closing within the step: 23 against 18 in this coarse cell)
    reader.SetFileName(str(folder / f"contacts_{steps[0]:08d}.vtp"))
    reader.Update()
    cell = cell_from_table(read_toml(tiny_run.parent / "cell.toml")["biaxial_cell"])
    simulation = compression_simulation(cell, Prepared.load(tiny_run / PREPARED), preferred_engine())
    contacts = simulation.contact_evaluation().contacts
    body_pairs = set(zip(simulation.model.monomer_body[contacts.first].tolist(),
                         simulation.model.monomer_body[contacts.second].tolist()))
    assert steps[0] == 0 and reader.GetOutput().GetNumberOfLines() == len(body_pairs)
