"""The compiled engine against the plain overlap and the vectorised engine.

Three implementations of one law: the compiled overlap kernel (the plain overlap's algorithm
with a fast path for generic pairs) must agree with :func:`refdem.geometry.overlap` pair by
pair to the overlap conventions' bound (1e-12 of the pair scale, see ``test_overlap_batch.Tolerance``),
and the compiled engine with the vectorised engine step by step: the same contact pairs in
the same order, the same forces at the same state, the same trajectory.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import random_convex_polygon
from test_overlap_batch import CATALOGUE, RELATIVE, TRANSFORMS, tolerance_for, transformed_catalogue
from test_engines_agree import BOX_WIDTH, pile
from refdem.biaxial.cell import BiaxialCell
from refdem.biaxial.compression import compression_setting
from refdem.biaxial.preparation import start_scene
from refdem.packed_polygons import PackedPolygons
from refdem.compiled.overlap import overlap_pairs
from refdem.geometry import overlap, polygon_centroid
from refdem.scene import Scene
from refdem.simulation import DEFAULT_ENGINE, Simulation


def compiled_rows(polygons_p, polygons_q) -> np.ndarray:
    """Compiled overlaps of the pairs (P_b, Q_b), rows as in ``pair_overlap``."""
    packed = PackedPolygons.from_polygons(list(polygons_p) + list(polygons_q))
    count = len(polygons_p)
    return overlap_pairs(np.ascontiguousarray(packed.x.T), np.ascontiguousarray(packed.y.T), packed.count,
                         np.arange(count), np.arange(count, 2 * count), True)


def assert_row_agrees_with_plain(row: np.ndarray, polygon_p, polygon_q, label="") -> None:
    plain = overlap(polygon_p, polygon_q)
    bound = tolerance_for(polygon_p, polygon_q, plain.area_gradient)
    assert abs(row[0] - plain.area) <= bound.area(), label
    assert np.abs(row[1:3] - plain.centroid).max() <= bound.coordinate(plain.centroid), label
    assert np.abs(row[5:7] - plain.area_gradient).max() <= bound.length(), label
    assert abs(row[7] - plain.area_rate_moment) <= bound.moment(), label
    if plain.chord_length > RELATIVE * bound.scale:
        assert np.abs(row[3:5] - plain.normal).max() <= bound.direction(), label
    else:
        centre_distance = float(np.hypot(*(polygon_centroid(polygon_q) - polygon_centroid(polygon_p))))
        assert np.abs(row[3:5] - plain.normal).max() <= 1e-15 + bound.coordinate(plain.centroid) / max(
            centre_distance, bound.scale), label
    assert np.abs(row[8:10] - plain.chord_midpoint).max() <= bound.midpoint(plain.chord_midpoint), label


@pytest.mark.parametrize("transform", list(TRANSFORMS))
def test_hard_cases_agree_with_the_plain_overlap(transform):
    names, polygons_p, polygons_q, counts = transformed_catalogue(*TRANSFORMS[transform])
    rows = compiled_rows(polygons_p, polygons_q)
    assert np.all(np.isfinite(rows))
    for index, name in enumerate(names):
        assert_row_agrees_with_plain(rows[index], polygons_p[index], polygons_q[index], name)
        assert (rows[index, 0] > 0.0) == (counts[index] is not None), name


def test_hard_cases_cover_the_catalogue():
    assert {"identical dodecagons", "hexagram (six crossings)", "tiny overlap 1e-20", "Q inside P",
            "shared edge (touching)", "vertex on an edge, inside", "collinear overlapping edges"} <= set(CATALOGUE)


def test_identical_and_concentric_polygons_have_zero_normal_and_swap_antisymmetrically():
    polygon_p, polygon_q, _ = CATALOGUE["identical dodecagons"]
    polygon_r, polygon_s, _ = CATALOGUE["generic dodecagons"]
    rows = compiled_rows([polygon_p, polygon_r, polygon_s], [polygon_q, polygon_s, polygon_r])
    np.testing.assert_array_equal(rows[0, 3:7], 0.0)
    np.testing.assert_allclose(rows[1, 5:7], -rows[2, 5:7], rtol=0, atol=1e-15)


@st.composite
def scaled_pairs(draw):
    """Two convex polygons of size 1e-4…1e2 m (six decades), centres up to ±1e4 m away from
    the origin, Q within about one size of P."""
    seed = draw(st.integers(0, 2**32 - 1))
    generator = np.random.default_rng(seed)
    size = 10.0 ** draw(st.floats(-4.0, 2.0))
    centre = generator.uniform(-1e4, 1e4, 2) * draw(st.sampled_from([0.0, 1e-4, 1.0]))
    polygons = []
    for polygon_size, polygon_centre in ((size, centre),
                                         (size * generator.uniform(0.25, 4.0),
                                          centre + generator.uniform(-0.8, 0.8, 2) * size)):
        polygon = random_convex_polygon(generator, draw(st.integers(3, 16)), polygon_size, polygon_centre)
        while len(polygon) < 3:
            polygon = random_convex_polygon(generator, 8, polygon_size, polygon_centre)
        polygons.append(polygon)
    return polygons


@settings(max_examples=300, deadline=None)
@given(scaled_pairs())
def test_random_pairs_over_six_decades_agree_with_the_plain_overlap(pair):
    polygon_p, polygon_q = pair
    rows = compiled_rows([polygon_p, polygon_q], [polygon_q, polygon_p])
    assert_row_agrees_with_plain(rows[0], polygon_p, polygon_q)
    assert_row_agrees_with_plain(rows[1], polygon_q, polygon_p)


def assert_same_forces_at_the_same_state(reference: Simulation, compiled: Simulation) -> None:
    """Both engines evaluate the reference's state: same pairs in the same order, same forces."""
    compiled.state = reference.state
    expected, actual = reference.contact_evaluation(), compiled.contact_evaluation()
    np.testing.assert_array_equal(actual.contacts.first, expected.contacts.first)
    np.testing.assert_array_equal(actual.contacts.second, expected.contacts.second)
    # 1e-12 of the largest body force: the two overlap kernels differ by rounding, which a
    # shallow overlap of depth d on a grain of size s amplifies by s/d in the area (d/s >~ 1e-3)
    for name in ("body_force", "body_torque"):
        scale = np.abs(getattr(expected, name)).max()
        assert np.abs(getattr(actual, name) - getattr(expected, name)).max() <= 1e-12 * scale, name


def body_radius(simulation: Simulation) -> np.ndarray:
    """Largest distance of a vertex from its body's centre of mass, (B,) [m]."""
    model = simulation.model
    frame = model.body_frame
    radius = np.zeros(model.body_count)
    np.maximum.at(radius, model.monomer_body, np.hypot(frame.x, frame.y).max(axis=0))
    return radius


ROUNDING_TWIN_FACTOR = 10.0
"""How far beyond the rounding twin's divergence the compiled engine may be (measured: at
most 1.4 times it, on the 100-particle biaxial preparation over 2000 steps)."""


def rounding_twin(scene: Scene) -> Simulation:
    """The vectorised engine started one rounding unit away: every free body's position (in
    the state and the Nordsieck vector) times 1 + 2⁻⁵²."""
    twin = Simulation(scene)
    state = twin.state
    nordsieck = state.nordsieck.copy()
    nordsieck[0, :, :2] *= 1.0 + 2.0**-52
    position = state.position.copy()
    position[twin.model.free] *= 1.0 + 2.0**-52
    twin.state = replace(state, position=position, nordsieck=nordsieck)
    return twin


def trajectory_difference(simulation: Simulation, reference: Simulation, radius: np.ndarray) -> float:
    """Largest displacement of a material point between two runs [m]: centres directly, the
    orientation through the rim displacement |Δφ|·R of each body."""
    return max(np.abs(simulation.state.position - reference.state.position).max(),
               (np.abs(simulation.state.angle - reference.state.angle) * radius).max())


def run_side_by_side(scene: Scene, steps: int, chunk: int, length_scale: float):
    """Run both engines; at every chunk compare trajectories and the forces both compute at
    the vectorised engine's state. Returns the contacts seen.

    The two overlap kernels differ by rounding, and a packing amplifies rounding
    exponentially (about ×2 per 130 steps in the biaxial cell). So every material point must
    agree to the larger of 1e-12 of ``length_scale`` and ``ROUNDING_TWIN_FACTOR`` times the
    divergence of the :func:`rounding_twin`: the compiled engine may not be further from the
    vectorised one than the vectorised one is from itself after a rounding error. A wrong
    law shows within the first chunk, far above 1e-12 of the scale.
    """
    reference, compiled, twin = Simulation(scene), Simulation(scene, engine="compiled"), rounding_twin(scene)
    radius = body_radius(reference)
    contacts_seen = 0
    for _ in range(steps // chunk):
        for simulation in (reference, compiled, twin):
            simulation.run(steps=chunk)
        assert compiled.state.contact_count == reference.state.contact_count
        if reference.state.memory is not None:
            np.testing.assert_array_equal(compiled.state.memory.keys, reference.state.memory.keys)
        allowed = max(1e-12 * length_scale, ROUNDING_TWIN_FACTOR * trajectory_difference(twin, reference, radius))
        assert trajectory_difference(compiled, reference, radius) <= allowed
        contacts_seen += reference.state.contact_count
    saved = compiled.state
    assert_same_forces_at_the_same_state(reference, compiled)
    compiled.state = saved
    return contacts_seen


def test_fifty_grain_pile_with_friction_agrees_over_1000_steps():
    assert run_side_by_side(Scene.from_dict(pile()), 1000, 50, BOX_WIDTH) > 20


def test_the_trajectory_check_fails_for_a_modulus_wrong_by_one_part_in_a_billion(monkeypatch):
    original = Simulation.__init__

    def slightly_stiffer(self, scene, engine=DEFAULT_ENGINE):
        original(self, scene, engine)
        if engine == "compiled":
            parameters = self._compiled.parameters
            self._compiled.parameters = parameters._replace(youngs_modulus=parameters.youngs_modulus * (1.0 + 1e-9))

    monkeypatch.setattr(Simulation, "__init__", slightly_stiffer)
    with pytest.raises(AssertionError):
        run_side_by_side(Scene.from_dict(pile()), 200, 50, BOX_WIDTH)


@pytest.mark.parametrize("stage", ["relaxation", "compression"])
def test_biaxial_cell_with_every_effect_agrees_over_2000_steps(stage):
    cell = BiaxialCell(particles=100)
    scene = start_scene(cell, compression_setting(cell) if stage == "compression" else None)
    assert scene.effects == {"gravity", "normal_elastic", "normal_damping", "friction", "walls", "pressure_servo"}
    assert run_side_by_side(scene, 2000, 100, 0.1) > 100


def test_constricted_cluster_packing_agrees():
    cell = BiaxialCell(particles=100, constriction=0.3, monomers=4)
    assert run_side_by_side(start_scene(cell), 1000, 100, 0.1) > 50


@pytest.mark.parametrize("options", [
    {"force_point": "chord_midpoint"}, {"area_rate": "backward"}, {"characteristic_length": "monomer"},
    {"damping_cap": 4.0}, {"tangential_damping": 2.0}, {"gear_values": 5}, {"gear_values": 6},
])
def test_every_scene_option_agrees(options):
    data = pile(20)
    data["particle_grids"][0]["origin"] = [0.01, 0.0075]
    data["parameters"].update(options)
    assert run_side_by_side(Scene.from_dict(data), 400, 50, BOX_WIDTH) > 0


def test_unlisted_contact_effects_cost_nothing():
    data = pile(10)
    data["effects"] = ["gravity", "walls"]
    simulation = Simulation(Scene.from_dict(data), engine="compiled")
    simulation.run(steps=50)
    assert simulation.state.contact_count == 0 and simulation.state.memory is None
    switches = dict(zip(("contacts", "normal_damping", "friction"), simulation._compiled.switches[:3]))
    assert switches == {"contacts": False, "normal_damping": False, "friction": False}


def test_runs_are_bit_identical_run_to_run():
    scene = start_scene(BiaxialCell(particles=60))
    first, second = Simulation(scene, engine="compiled"), Simulation(scene, engine="compiled")
    first.run(steps=300)
    second.run(steps=300)
    np.testing.assert_array_equal(first.state.position, second.state.position)
    np.testing.assert_array_equal(first.state.nordsieck, second.state.nordsieck)
    np.testing.assert_array_equal(first.state.memory.spring, second.state.memory.spring)


def test_threaded_and_serial_overlaps_are_bit_identical():
    import numba

    from refdem.compiled.broad_phase import bounding_boxes
    from refdem.compiled.overlap import HINT_FIELDS, RESULT_FIELDS, bounding_discs
    from refdem.compiled.step import OVERLAP_CHUNK, PARALLEL_MINIMUM_CHUNKS, overlap_candidates

    generator = np.random.default_rng(7)
    polygons = [random_convex_polygon(generator, 12, 0.01, generator.uniform(0.0, 0.05, 2)) for _ in range(90)]
    packed = PackedPolygons.from_polygons(polygons)
    x, y = np.ascontiguousarray(packed.x.T), np.ascontiguousarray(packed.y.T)
    first, second = (np.ascontiguousarray(index, dtype=np.int64) for index in np.triu_indices(len(polygons), 1))
    assert len(first) >= PARALLEL_MINIMUM_CHUNKS * OVERLAP_CHUNK  # the threaded path runs
    lower, upper = bounding_boxes(x, y, packed.count)
    centre, radius = bounding_discs(x, y, packed.count)
    results = []
    for threaded in (True, False):
        rows, touching = np.empty((len(first), RESULT_FIELDS)), np.empty(len(first), dtype=np.bool_)
        hints = np.full((len(first), HINT_FIELDS), -1, dtype=np.int64)
        overlap_candidates(x, y, lower, upper, packed.count, first, second, True, centre, radius, rows, touching,
                           hints, threaded and numba.get_num_threads() > 1)
        results.append((rows, touching))
    assert results[0][1].sum() > 100
    np.testing.assert_array_equal(results[0][1], results[1][1])
    np.testing.assert_array_equal(results[0][0], results[1][0])


def test_world_geometry_gives_the_boxes_and_discs_of_its_vertices_bit_for_bit():
    from refdem.compiled.broad_phase import bounding_boxes
    from refdem.compiled.overlap import bounding_discs
    from refdem.compiled.step import world_geometry

    simulation = Simulation(start_scene(BiaxialCell(particles=40, constriction=0.3, monomers=4)), engine="compiled")
    simulation.run(steps=20)
    frame_x, frame_y, vertex_count, monomer_body = simulation._compiled._geometry[:4]
    assert len(set(vertex_count)) > 1  # padded rows: polygons with fewer vertices than the widest
    x, y, lower, upper, centre, radius = world_geometry(frame_x, frame_y, vertex_count, monomer_body,
                                                        simulation.state.position, simulation.state.angle)
    for computed, expected in zip((lower, upper, centre, radius),
                                  (*bounding_boxes(x, y, vertex_count), *bounding_discs(x, y, vertex_count))):
        np.testing.assert_array_equal(computed, expected)


def test_results_do_not_depend_on_the_number_of_threads():
    import numba

    from refdem.compiled.engine import set_threads

    scene = start_scene(BiaxialCell(particles=150))
    states = []
    before = numba.get_num_threads()
    try:
        for threads in (1, 2):
            set_threads(threads)
            simulation = Simulation(scene, engine="compiled")
            simulation.run(steps=200)
            states.append(simulation.state)
    finally:
        set_threads(before)
    np.testing.assert_array_equal(states[0].position, states[1].position)
    np.testing.assert_array_equal(states[0].nordsieck, states[1].nordsieck)
    np.testing.assert_array_equal(states[0].memory.spring, states[1].memory.spring)


def assert_same_state(state, reference) -> None:
    """Every array of two states (positions to ledger and memory) equal bit for bit."""
    arrays, expected = state.to_arrays(), reference.to_arrays()
    assert sorted(arrays) == sorted(expected)
    for name in expected:
        np.testing.assert_array_equal(arrays[name], expected[name], err_msg=name)


def test_steps_taken_in_one_call_are_the_bits_of_one_call_per_step():
    # the compression: friction springs and areas kept, gravity, a driven lid and the servo
    cell = BiaxialCell(particles=60)
    scene = start_scene(cell, compression_setting(cell))
    in_one_call, per_step = Simulation(scene, engine="compiled"), Simulation(scene, engine="compiled")
    in_one_call.advance(2000)
    for _ in range(2000):
        per_step.step()
    assert in_one_call.state.step == 2000 and in_one_call.state.contact_count > 40
    assert in_one_call.state.ledger.friction > 0.0 and np.any(in_one_call.state.servo_speed != 0.0)
    assert_same_state(in_one_call.state, per_step.state)


def closing_squares() -> dict:
    """Two squares one side apart closing at 2 × 30 m/s (15 % of the side per step): the
    runaway-overlap limit (25 %) is crossed a few steps after they meet."""
    side = 0.01
    return {
        "effects": ["normal_elastic"],
        "bodies": [
            {"name": "left", "shape": {"rectangle": [side, side]}, "position": [0.0, 0.0], "velocity": [30.0, 0.0]},
            {"name": "right", "shape": {"rectangle": [side, side]}, "position": [2.0 * side, 0.0],
             "velocity": [-30.0, 0.0]},
        ],
    }


def test_a_step_that_fails_inside_one_call_raises_its_error_with_the_last_good_state():
    from refdem.simulation import SimulationError

    in_one_call = Simulation(Scene.from_dict(closing_squares()), engine="compiled")
    per_step = Simulation(Scene.from_dict(closing_squares()), engine="compiled")
    with pytest.raises(SimulationError) as expected:
        for _ in range(100):
            per_step.step()
    with pytest.raises(SimulationError) as caught:
        in_one_call.advance(100)
    assert caught.value.step == expected.value.step > 5 and str(caught.value) == str(expected.value)
    assert in_one_call.state.step == caught.value.step - 1
    assert_same_state(in_one_call.state, per_step.state)
