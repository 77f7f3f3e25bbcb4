"""The ParaView series of ``refdem run SCENE --vtk-every N``, read back with the VTK library."""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from refdem.cli import main
from refdem.observables import contact_network
from refdem.scene import Scene
from refdem.simulation import Simulation

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

SCENE = """
effects = ["normal_elastic", "walls"]

[parameters]
youngs_modulus = 1e7
density = 2640.0

[output]
every = 5

[[bodies]]
name = "floor"
shape = { rectangle = [0.1, 0.02] }
position = [0.0, -0.01]
kind = "fixed"
wall = true

[[bodies]]
name = "a"
shape = { rectangle = [0.01, 0.01] }
position = [0.0, 0.0048]

[[bodies]]
name = "b"
shape = { rectangle = [0.01, 0.01] }
position = [0.0, 0.0146]

[[bodies]]
name = "pair"
shape = { monomers = [[[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]], [[0.01, 0.0], [0.02, 0.0], [0.02, 0.01], [0.01, 0.01]]] }
position = [0.03, 0.0048]
"""


def read_polydata(path):
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


@pytest.fixture(scope="module")
def series(tmp_path_factory):
    folder = tmp_path_factory.mktemp("paraview")
    scene_path = folder / "stack.toml"
    scene_path.write_text(SCENE)
    assert main(["run", str(scene_path), "--out", str(folder / "run"), "--steps", "10", "--vtk-every", "5",
                 "--quiet"]) == 0
    return folder


def test_the_pvd_lists_every_frame_with_its_time(series):
    scene = Scene.from_toml(series / "stack.toml")
    dt = Simulation(scene).dt
    for name in ("particles", "contacts"):
        entries = ElementTree.parse(series / "run" / "paraview" / f"{name}.pvd").getroot().findall("Collection/DataSet")
        assert [entry.get("file") for entry in entries] == [f"{name}_{step:08d}.vtp" for step in (0, 5, 10)]
        np.testing.assert_allclose([float(entry.get("timestep")) for entry in entries], [0.0, 5 * dt, 10 * dt],
                                   rtol=1e-15)


def test_particles_are_polygons_and_contacts_are_lines_with_the_forces(series):
    scene = Scene.from_toml(series / "stack.toml")
    simulation = Simulation(scene)
    particles = read_polydata(series / "run" / "paraview" / "particles_00000000.vtp")
    contacts = read_polydata(series / "run" / "paraview" / "contacts_00000000.vtp")
    # floor, two squares and a cluster of two monomers: five polygons; the squares touch the
    # floor and each other, the cluster touches the floor with both monomers: four lines
    assert particles.GetNumberOfPolys() == 5 and particles.GetNumberOfLines() == 0
    assert contacts.GetNumberOfLines() == 4 and contacts.GetNumberOfPolys() == 0
    np.testing.assert_array_equal(vtk_to_numpy(particles.GetCellData().GetArray("body")), [0, 1, 2, 3, 3])
    network = contact_network(simulation)
    np.testing.assert_allclose(vtk_to_numpy(contacts.GetCellData().GetArray("normal_force")), network.normal_force,
                               rtol=1e-15)
    force_sum = vtk_to_numpy(particles.GetCellData().GetArray("contact_force"))
    assert force_sum.shape == (5, 3)
    np.testing.assert_allclose(force_sum[:, :2], network.body_force()[[0, 1, 2, 3, 3]], rtol=1e-15)


def test_a_vtk_interval_off_the_output_grid_is_refused(tmp_path, capsys):
    scene_path = tmp_path / "stack.toml"
    scene_path.write_text(SCENE)
    assert main(["run", str(scene_path), "--out", str(tmp_path / "run"), "--steps", "10", "--vtk-every", "7"]) == 2
    assert "--vtk-every must be a positive multiple of the output interval 5" in capsys.readouterr().err
