"""The Model: immutable arrays derived once from a Scene (masses, kinds, monomers, time step).

The engine never looks at :class:`~refdem.scene.BodySpec` objects in the hot path; it works on
the arrays collected here. The time step is fixed here too (docs/model.md#time-integration): the contact time of the
lightest free body is ``T = pi sqrt(m_min / Y)``, the default step ``T/20``, and a step above
``T/10`` is refused unless the scene sets ``allow_unstable_dt = true``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from refdem import forces
from refdem.bodies import monomer_table
from refdem.packed_polygons import PackedPolygons
from refdem.integrate import GearIntegrator
from refdem.scene import Scene, SceneError

STABLE_DT_FRACTION = 0.1
"""Paper §2: the simulation is stable with time steps below T/10."""
CONTACT_EFFECTS = frozenset({"normal_elastic", "normal_damping", "friction"})
"""Effects that need the contact detection."""


def contact_time(mass: float, youngs_modulus: float) -> float:
    """Contact time of a square of mass ``m`` on an immobile square, ``T = pi sqrt(m/Y)`` [s]."""
    return math.pi * math.sqrt(mass / youngs_modulus)


@dataclass(frozen=True)
class ServoWalls:
    """Pressure-controlled walls (paper eqs. 4–5), S of them.

    Attributes
    ----------
    body : ndarray of int, shape (S,)
    pressure : ndarray, shape (S,)
        ``p`` [N/m].
    direction : ndarray, shape (S, 2)
        Inward unit vector: ``p l_y`` pushes the wall along it.
    gap_bodies : ndarray of int, shape (S, 2)
        The two bodies whose gap, measured perpendicular to ``direction``, is ``l_y``.
    mass : float
        Servo mass ``M = servo_mass_factor * m_total`` [kg].
    """

    body: np.ndarray
    pressure: np.ndarray
    direction: np.ndarray
    gap_bodies: np.ndarray
    mass: float


@dataclass(frozen=True)
class EffectTerms:
    """The contact terms of the step, resolved once from the scene's effects
    (docs/model.md#forces-on-bodies); the body forces are ``Model.gravity`` and ``Model.servo``.

    Attributes
    ----------
    contacts : bool
        A contact effect is listed: the contacts are detected and their forces evaluated.
    damping : callable or None
        The normal damping term (:func:`refdem.forces.normal_damping` with the scene's area
        rate); None without ``normal_damping``.
    friction : callable or None
        :func:`refdem.forces.tangential_friction`; None without ``friction``.
    memory : bool
        The contact memory is kept: friction springs, or the previous areas of the backward
        area rate.
    """

    contacts: bool
    damping: Callable | None
    friction: Callable | None
    memory: bool


def effect_terms(effects: frozenset[str], contact_law) -> EffectTerms:
    """The terms of ``effects`` with the options of ``contact_law`` (a ContactLaw)."""
    damping = None
    if "normal_damping" in effects:
        rate = forces.exact_contact_area_rate if contact_law.area_rate == "exact" else forces.backward_contact_area_rate
        damping = functools.partial(forces.normal_damping, area_rate=rate)
    friction = forces.tangential_friction if "friction" in effects else None
    return EffectTerms(
        contacts=bool(effects & CONTACT_EFFECTS),
        damping=damping,
        friction=friction,
        memory=friction is not None or (damping is not None and contact_law.area_rate == "backward"),
    )


@dataclass(frozen=True)
class Model:
    """Arrays describing B bodies with M monomers in total.

    Attributes
    ----------
    scene : Scene
    names : tuple of str, length B
    mass, inertia : ndarray, shape (B,)
    free : ndarray of int, shape (F,)
        Indices of the free bodies, integrated by Gear.
    driven : ndarray of int, shape (D,)
        Indices of bodies with a prescribed constant velocity.
    is_free, is_wall : ndarray of bool, shape (B,)
    monomer_body : ndarray of int, shape (M,)
    monomer_area : ndarray, shape (M,)
    monomer_centroid : ndarray, shape (M, 2)
        Body-frame monomer centroids.
    body_frame : PackedPolygons
        Body-frame vertices of all monomers, padded, monomer index last.
    servo : ServoWalls or None
        None when the scene does not list the effect ``pressure_servo``.
    gravity : ndarray, shape (2,), or None
        None when the scene does not list the effect ``gravity``.
    terms : EffectTerms
        The contact terms the step calls.
    dt, contact_time : float
        Time step and ``T`` of the lightest free body [s].
    integrator : GearIntegrator
    """

    scene: Scene
    names: tuple[str, ...]
    mass: np.ndarray
    inertia: np.ndarray
    free: np.ndarray
    driven: np.ndarray
    is_free: np.ndarray
    is_wall: np.ndarray
    monomer_body: np.ndarray
    monomer_area: np.ndarray
    monomer_centroid: np.ndarray
    body_frame: PackedPolygons
    servo: ServoWalls | None
    gravity: np.ndarray | None
    terms: EffectTerms
    dt: float
    contact_time: float
    integrator: GearIntegrator

    @property
    def body_count(self) -> int:
        return len(self.names)

    @property
    def monomer_count(self) -> int:
        return len(self.monomer_body)

    def body_index(self, name: str) -> int:
        """Index of the body called ``name`` (KeyError naming it otherwise)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no body named {name!r}") from None


def build_model(scene: Scene) -> Model:
    """Collect the arrays of ``scene`` and choose the time step (docs/model.md#time-integration)."""
    templates = [body.template for body in scene.bodies]
    table = monomer_table(templates)
    kinds = np.array([body.kind for body in scene.bodies])
    mass = np.array([template.mass for template in templates])
    inertia = np.array([template.inertia for template in templates])
    free = np.flatnonzero(kinds == "free")
    youngs_modulus = scene.contact.youngs_modulus
    lightest = float(mass[free].min())
    period = contact_time(lightest, youngs_modulus)
    dt = scene.integration.dt
    if dt is None:
        dt = scene.integration.dt_fraction * period
    if dt > STABLE_DT_FRACTION * period and not scene.integration.allow_unstable_dt:
        raise SceneError(
            f"parameters.dt: the time step {dt:.4g} s exceeds T/10 = {STABLE_DT_FRACTION * period:.4g} s "
            f"(T = pi sqrt(m_min/Y) = {period:.4g} s for the lightest free body, "
            f"m_min = {lightest:.4g} kg); the paper's integration is unstable there. "
            "Set allow_unstable_dt = true to run it anyway."
        )
    polygons = [table.monomer_vertices(index) for index in range(table.monomer_count)]
    return Model(
        scene=scene,
        names=scene.body_names,
        mass=mass,
        inertia=inertia,
        free=free,
        driven=np.flatnonzero(kinds == "driven"),
        is_free=kinds == "free",
        is_wall=np.array([body.wall for body in scene.bodies]),
        monomer_body=np.asarray(table.body_of_monomer),
        monomer_area=np.asarray(table.areas),
        monomer_centroid=np.asarray(table.centroids),
        body_frame=PackedPolygons.from_polygons(polygons),
        servo=_servo_walls(scene, mass[free].sum()),
        gravity=np.array(scene.gravity, dtype=float) if "gravity" in scene.effects else None,
        terms=effect_terms(scene.effects, scene.contact),
        dt=float(dt),
        contact_time=period,
        integrator=GearIntegrator.create(scene.integration.gear_values, float(dt)),
    )


def _servo_walls(scene: Scene, particle_mass: float) -> ServoWalls | None:
    if "pressure_servo" not in scene.effects:
        return None
    names = scene.body_names
    bodies = [index for index, body in enumerate(scene.bodies) if body.kind == "pressure"]
    return ServoWalls(
        body=np.array(bodies),
        pressure=np.array([scene.bodies[index].pressure for index in bodies]),
        direction=np.array([scene.bodies[index].direction for index in bodies]),
        gap_bodies=np.array([[names.index(other) for other in scene.bodies[index].length_between] for index in bodies]),
        mass=scene.servo_mass_factor * particle_mass,
    )
