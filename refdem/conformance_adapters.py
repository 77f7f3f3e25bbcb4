"""refdem's own code wrapped for the conformance kit (the callables of :mod:`refdem.conformance`).

Each adapter uses only refdem's public pieces, as another code's adapter would use its own:

- :func:`overlap_plain`, :func:`overlap_vectorized`: the one-pair overlap of
  :mod:`refdem.geometry` and the batched kernel of :mod:`refdem.overlap_batch`;
- :func:`contact_law`: the force evaluation of the engines (:func:`refdem.forces.contact_forces`,
  which applies the law of :mod:`refdem.contact`) on one contact;
- :func:`collision_plain`, :func:`collision_vectorized` (and :func:`collision_adapter` for any
  engine name): a whole collision run by :class:`refdem.simulation.Simulation`.

Run one from the command line, e.g. ``refdem conformance refdem.conformance_adapters:contact_law``.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from refdem.conformance import conformance_kind

COLLISION_STEPS_PER_CONTACT_TIME = 200
"""The collision adapters run at dt = T/200, T = π √(m_min/Y) of the lightest free body: the
collision tolerances follow from dt (see ``refdem.conformance.collision_tolerances``)."""


def _overlap_fields(result) -> dict:
    return {name: getattr(result, name) for name in (
        "area", "centroid", "normal", "area_gradient", "area_rate_moment", "chord_length",
        "chord_midpoint", "points")}


@conformance_kind("overlap")
def overlap_plain(polygon_p, polygon_q) -> dict:
    """Overlap of two convex CCW polygons by the plain kernel :func:`refdem.geometry.overlap`."""
    from refdem.geometry import overlap

    return _overlap_fields(overlap(polygon_p, polygon_q))


@conformance_kind("overlap")
def overlap_vectorized(polygon_p, polygon_q) -> dict:
    """The same by the batched kernel :func:`refdem.overlap_batch.overlap_many` (a batch of one)."""
    from refdem.overlap_batch import overlap_many

    batch = overlap_many([polygon_p], [polygon_q])
    fields = {name: getattr(batch, name)[0] for name in (
        "area", "centroid", "normal", "area_gradient", "area_rate_moment", "chord_length", "chord_midpoint")}
    fields["points"] = batch.points[0, : int(batch.point_count[0])]
    return fields


@conformance_kind("contact_law")
def contact_law(case_input) -> dict:
    """One contact through :func:`refdem.forces.contact_forces`, the engines' force evaluation.

    The case's two bodies become bodies 0 (P) and 1 (Q), each with one monomer; the model
    object carries only what the force evaluation reads (masses, wall flags, law parameters,
    dt and the contact terms).
    """
    from refdem.detection import Contacts
    from refdem.forces import contact_forces
    from refdem.model import effect_terms
    from refdem.scene import ContactLaw

    parameters = case_input["parameters"]
    overlap = case_input["overlap"]
    bodies = case_input["bodies"]
    law = ContactLaw(
        youngs_modulus=parameters["youngs_modulus"], damping=parameters["damping"],
        friction=parameters["friction"], tangential_stiffness=parameters["tangential_stiffness"],
        tangential_damping=parameters["tangential_damping"],
        characteristic_length=parameters["characteristic_length"], force_point=parameters["force_point"],
        area_rate=parameters["area_rate"], damping_cap=parameters["damping_cap"],
    )
    model = SimpleNamespace(
        scene=SimpleNamespace(contact=law),
        terms=effect_terms(frozenset({"normal_elastic", "normal_damping", "friction"}), law),
        monomer_body=np.array([0, 1]), is_wall=np.array([body["wall"] for body in bodies]),
        mass=np.array([body["mass"] for body in bodies], dtype=float), body_count=2, dt=parameters["dt"],
    )
    contacts = Contacts(
        first=np.array([0]), second=np.array([1]), area=np.array([overlap["area"]]),
        centroid=np.array([overlap["centroid"]]), normal=np.array([overlap["normal"]]),
        area_gradient=np.array([overlap["area_gradient"]]), area_rate_moment=np.array([overlap["area_rate_moment"]]),
        chord_midpoint=np.array([overlap["chord_midpoint"]]),
    )
    state = (np.array([body["centre_of_mass"] for body in bodies], dtype=float),
             np.array([body["velocity"] for body in bodies], dtype=float),
             np.array([body["angular_velocity"] for body in bodies], dtype=float))
    memory = case_input["memory"]
    result = contact_forces(model, contacts, state, np.array([body["monomer_centroid"] for body in bodies], dtype=float),
                            np.array([memory["spring"]], dtype=float), np.array([memory["previous_area"]], dtype=float))
    return {
        "elastic_force": float(result.elastic[0]), "damping_force": float(result.damping[0]),
        "normal_force": float(result.normal_force[0]), "spring": float(result.spring[0]),
        "tangential_force": float(result.tangential_force[0]),
        "force_p": result.body_force[0].tolist(), "force_q": result.body_force[1].tolist(),
        "torque_p": float(result.body_torque[0]), "torque_q": float(result.body_torque[1]),
    }


def collision_scene(case_input, steps_per_contact_time=COLLISION_STEPS_PER_CONTACT_TIME):
    """The :class:`refdem.scene.Scene` of a collision case (dt = T/steps_per_contact_time)."""
    from refdem.scene import Scene

    parameters = case_input["parameters"]
    bodies = []
    for body in case_input["bodies"]:
        table = {
            "name": body["name"], "shape": {"polygon": body["monomers"][0]}, "density": body["density"],
            "position": body["position"], "angle": body["angle"], "velocity": body["velocity"],
            "angular_velocity": body["angular_velocity"], "kind": body["kind"],
        }
        if body["wall"]:
            table["wall"] = True
        bodies.append(table)
    effects = ["normal_elastic"]
    if parameters["damping"] > 0:
        effects.append("normal_damping")
    if parameters["friction"] > 0:
        effects.append("friction")
    if any(body["wall"] for body in case_input["bodies"]):
        effects.append("walls")
    values = {name: parameters[name] for name in (
        "youngs_modulus", "damping", "friction", "tangential_stiffness", "tangential_damping",
        "characteristic_length", "force_point", "area_rate")}
    if parameters["damping_cap"] is not None:
        values["damping_cap"] = parameters["damping_cap"]
    values["dt_fraction"] = 1.0 / steps_per_contact_time
    return Scene.from_dict({"effects": effects, "parameters": values, "bodies": bodies})


def run_collision(case_input, engine: str, steps_per_contact_time=COLLISION_STEPS_PER_CONTACT_TIME) -> dict:
    """Step a collision case with refdem's ``engine`` until ``end_time``.

    The contact time is the number of steps whose force evaluation found a contact, times dt
    (so it is known to within a step at each end); the velocities are those at the end.
    """
    from refdem.simulation import Simulation

    simulation = Simulation(collision_scene(case_input, steps_per_contact_time), engine=engine)
    steps = int(np.ceil(case_input["end_time"] / simulation.dt))
    touching_steps = 0
    for _ in range(steps):
        simulation.step()
        touching_steps += simulation.state.contact_count > 0
    state = simulation.state
    return {"dt": simulation.dt, "contact_time": touching_steps * simulation.dt,
            "velocity": state.velocity.tolist(), "angular_velocity": state.angular_velocity.tolist()}


def collision_adapter(engine: str, steps_per_contact_time=COLLISION_STEPS_PER_CONTACT_TIME):
    """A collision callable running refdem's ``engine`` ("plain", "vectorized", …)."""

    @conformance_kind("collision")
    def collision(case_input) -> dict:
        return run_collision(case_input, engine, steps_per_contact_time)

    collision.__qualname__ = f"collision_adapter({engine!r})"
    return collision


collision_plain = collision_adapter("plain")
collision_vectorized = collision_adapter("vectorized")
