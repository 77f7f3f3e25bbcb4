"""Generate the contact-law reference set ``contact_law.json``.

Each case is one contact between two bodies P and Q, fully specified: the overlap geometry
(area, centroid, normal, area gradient, area-rate moment, chord midpoint), the two bodies'
masses, centres of mass, monomer centroids, velocities and flags, the contact memory
(previous spring and previous area), the time step and the law parameters. The expected
outputs are the model equations (docs/model.md, contact law; paper eqs. 1–3 and the
Cundall–Strack spring) evaluated with mpmath at 60 digits from exactly the float64 inputs,
independently of refdem's float code:

* lever arms r = |p − C| from the reference points C (body centre of mass, or the monomer's
  centroid for ``characteristic_length = "monomer"``) to the force point p (overlap centroid
  or chord midpoint); l = 4 r_P r_Q/(r_P + r_Q), or l = 4 r_particle against a wall;
* F_el = Y A/l; m* = m_P m_Q/(m_P + m_Q) with every body's own mass (fixed ones too);
* dA/dt = U·G + Ω K (exact) or (A − A_old)/dt (backward); F_diss = γ √(m* Y) (dA/dt)/l,
  capped at ``damping_cap`` · F_el when a cap is given;
* N = max(F_el + F_diss, 0); the damping force reported is N − F_el;
* ξ = clip(ξ_old − k_t v_t dt, −μN, μN), v_t = t·(v_Q(p) − v_P(p)), t = (−n_y, n_x);
  F_t = ξ, or clip(ξ − η_t √(k_t m*) v_t, −μN, μN) with tangential damping;
* f_Q = N n + F_t t = −f_P at p; torques τ = (p − X) × f about each centre of mass.

The overlap geometry comes from real polygon pairs (paper dodecagons, squares, c-X% cluster
quadrants, walls) through the exact rational overlap of ``make_overlaps.py``; the
velocities are then chosen so that each case lands in the regime it is named after
(approach, separation, cutoff reached, damping capped, sticking, sliding, new contact).

Run from the repository root::

    python verification/reference/make_contact_law.py          # writes contact_law.json
    python verification/reference/make_contact_law.py --check  # byte-for-byte comparison
"""

from __future__ import annotations

import random
import sys
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Sequence

import mpmath as mp

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from refdem.verification.reference import make_overlaps as overlaps  # noqa: E402

SEED = 20261216
DECIMAL_DIGITS = 40
OUTPUT_PATH = Path(__file__).with_name("contact_law.json")

YOUNGS_MODULUS = 1.0e7
"""Paper Tab. 1 [N/m]."""
DENSITY = 2640.0
"""Particle density, paper Tab. 1 [kg/m²]."""
WALL_DENSITY = 5000.0
"""Wall density [kg/m²] (docs/model.md, bodies)."""
RELATIVE_TOLERANCE = 1e-12
"""Relative tolerance of a float64 evaluation of the law (see ``tolerances``)."""

OUTPUT_FIELDS = ("elastic_force", "damping_force", "normal_force", "spring", "tangential_force",
                 "force_p", "force_q", "torque_p", "torque_q")
"""The outputs a checked contact law returns (README, contact_law.json)."""


@dataclass(frozen=True)
class Body:
    """A body as the contact law sees it: the monomer in contact and the body's data."""

    monomer: list            # float64 world vertices of the monomer in contact (CCW)
    mass: float              # [kg], density × area of the whole body
    centre_of_mass: tuple    # [m], of the whole body (cluster)
    monomer_centroid: tuple  # [m], centroid of the monomer in contact
    wall: bool = False
    fixed: bool = False      # fixed or driven: the velocity is prescribed, not chosen here
    velocity: tuple = (0.0, 0.0)
    angular_velocity: float = 0.0


@dataclass(frozen=True)
class Geometry:
    """A contact configuration: two bodies and the category of the pair."""

    name: str
    category: str
    description: str
    body_p: Body
    body_q: Body
    cluster: bool = False


# ------------------------------------------------------------------------ exact body data


def _exact(polygon):
    return [(Fraction(x), Fraction(y)) for x, y in polygon]


def _area_and_centroid(monomers):
    """Exact area and centroid of a union of monomers that share only edges."""
    total = Fraction(0)
    moment_x = moment_y = Fraction(0)
    for monomer in monomers:
        exact = _exact(monomer)
        area = overlaps._twice_signed_area(exact) / 2
        centroid = overlaps._polygon_centroid(exact)
        total += area
        moment_x += area * centroid[0]
        moment_y += area * centroid[1]
    return total, (moment_x / total, moment_y / total)


def make_body(monomers, contact_index, density, wall=False, fixed=False, velocity=(0.0, 0.0),
              angular_velocity=0.0) -> Body:
    """Body data of a union of ``monomers``; ``contact_index`` is the monomer in contact."""
    area, centre = _area_and_centroid(monomers)
    _, monomer_centre = _area_and_centroid([monomers[contact_index]])
    return Body(monomer=monomers[contact_index], mass=float(Fraction(density) * area),
                centre_of_mass=(float(centre[0]), float(centre[1])),
                monomer_centroid=(float(monomer_centre[0]), float(monomer_centre[1])),
                wall=wall, fixed=fixed, velocity=velocity, angular_velocity=angular_velocity)


def _translated(polygons, dx, dy):
    return [overlaps.translate(polygon, dx, dy) for polygon in polygons]


def _placed_cluster(anchor_monomer, cluster_shape, monomer_index, heading, target):
    """Translate a cluster (centred at the origin) along ``heading`` from the anchor
    monomer's centroid until its monomer ``monomer_index`` overlaps the anchor by ``target``
    of the smaller area; returns the translated cluster."""
    placed = overlaps.place_at_overlap_fraction(
        anchor_monomer, cluster_shape[monomer_index], (mp.cos(heading), mp.sin(heading)),
        mp.mpf(target), mp.mpf("0.05"))
    dx = mp.mpf(placed[0][0]) - mp.mpf(cluster_shape[monomer_index][0][0])
    dy = mp.mpf(placed[0][1]) - mp.mpf(cluster_shape[monomer_index][0][1])
    return _translated(cluster_shape, dx, dy)


# ------------------------------------------------------------------------ configurations


def geometries(rng: random.Random) -> list[Geometry]:
    """The contact configurations (each is then combined with every scenario)."""
    result = []

    for index, elongation in enumerate((1.0, 1.4, 1.8) * 4 + (1.4, 1.0)):
        a_p, b_p = overlaps.paper_half_axes(rng, elongation)
        a_q, b_q = overlaps.paper_half_axes(rng, elongation)
        centre = (mp.mpf("0.1") * (rng.random() - mp.mpf("0.5")), mp.mpf("0.1") * rng.random())
        polygon_p = overlaps.dodecagon(centre, a_p, b_p, 2 * mp.pi * rng.random())
        shape_q = overlaps.dodecagon((0, 0), a_q, b_q, 2 * mp.pi * rng.random())
        target = mp.mpf("0.003") + mp.mpf("0.03") * rng.random()
        heading = 2 * mp.pi * rng.random()
        polygon_q = overlaps.place_at_overlap_fraction(
            polygon_p, shape_q, (mp.cos(heading), mp.sin(heading)), target, mp.mpf("0.05"))
        result.append(Geometry(
            f"dodecagons-{index}", "convex",
            f"paper dodecagons, elongation {elongation}, overlap {mp.nstr(100 * target, 2)} %",
            make_body([polygon_p], 0, DENSITY), make_body([polygon_q], 0, DENSITY)))

    side = 0.01
    square_p = overlaps.axis_aligned_rectangle(0, 0, side, side)
    result.append(Geometry(
        "squares-face-on", "convex", "equal 1 cm squares face-on, 2e-4 m overlap",
        make_body([square_p], 0, DENSITY),
        make_body([overlaps.axis_aligned_rectangle(side - 2e-4, 0, 2 * side - 2e-4, side)], 0, DENSITY)))
    corner = overlaps._rotated_about(overlaps.axis_aligned_rectangle(0.0098, 0.003, 0.0198, 0.013),
                                     (0.0148, 0.008), mp.mpf("0.6"))
    result.append(Geometry(
        "squares-corner", "convex", "1 cm square rotated 0.6 rad, its corner in another's face",
        make_body([square_p], 0, DENSITY), make_body([corner], 0, DENSITY)))
    far = overlaps.dodecagon((mp.mpf(1e4), mp.mpf(-1e4)), mp.mpf("0.0061"), mp.mpf("0.0047"),
                             mp.mpf("0.37"))
    far_q = overlaps.place_at_overlap_fraction(
        far, overlaps.dodecagon((0, 0), mp.mpf("0.0055"), mp.mpf("0.005"), mp.mpf("1.3")),
        (mp.cos(0.4), mp.sin(0.4)), mp.mpf("0.02"), mp.mpf("0.05"))
    result.append(Geometry(
        "dodecagons-offset", "convex", "dodecagons overlapping 2 % at (1e4, −1e4) m",
        make_body([far], 0, DENSITY), make_body([far_q], 0, DENSITY)))

    for index, (constriction, target) in enumerate((("0.3", "0.02"), ("0.15", "0.01"),
                                                    ("0.3", "0.05"))):
        a_p, b_p = overlaps.paper_half_axes(rng, 1.4)
        a_q, b_q = overlaps.paper_half_axes(rng, 1.4)
        centre = (mp.mpf("0.02") * rng.random(), mp.mpf("0.02") * rng.random())
        cluster_p = overlaps.cluster_monomers(centre, a_p, b_p, 2 * mp.pi * rng.random(), constriction)
        shape_q = overlaps.cluster_monomers((0, 0), a_q, b_q, 2 * mp.pi * rng.random(), constriction)
        monomer_p, monomer_q = index % 4, (index + 2) % 4
        heading = 2 * mp.pi * rng.random()
        cluster_q = _placed_cluster(cluster_p[monomer_p], shape_q, monomer_q, heading, target)
        percent = int(mp.mpf(constriction) * 100)
        result.append(Geometry(
            f"clusters-{index}", "cluster",
            f"c-{percent}% clusters, quadrant {monomer_p} on quadrant {monomer_q}, "
            f"{mp.nstr(100 * mp.mpf(target), 2)} % overlap",
            make_body(cluster_p, monomer_p, DENSITY), make_body(cluster_q, monomer_q, DENSITY),
            cluster=True))
    interlock_radius = mp.mpf("0.0062")
    first = overlaps.cluster_monomers((0, 0), interlock_radius, interlock_radius, 0, "0.3")
    second = overlaps.cluster_monomers((mp.mpf("1.5") * interlock_radius, mp.mpf("0.0003")),
                                       interlock_radius, interlock_radius,
                                       mp.pi / 4 + mp.mpf("0.02"), "0.3")
    result.append(Geometry(
        "clusters-interlocked", "cluster",
        "c-30% clusters interlocked: a quadrant's bulge pressed into the other's notch",
        make_body(first, 0, DENSITY), make_body(second, 1, DENSITY), cluster=True))

    floor = overlaps.axis_aligned_rectangle(-0.1, -0.02, 0.1, 0.0)
    a, b = overlaps.paper_half_axes(rng, 1.8)
    resting = overlaps.place_at_overlap_fraction(
        floor, overlaps.dodecagon((0, 0), a, b, mp.mpf("0.3")), (0, 1), mp.mpf("0.0004"),
        mp.mpf("0.05"))
    result.append(Geometry(
        "wall-floor", "wall", "dodecagon (ε = 1.8) pressed into a fixed floor wall (wall is P)",
        make_body([floor], 0, WALL_DENSITY, wall=True, fixed=True), make_body([resting], 0, DENSITY)))
    lid = overlaps.axis_aligned_rectangle(-0.1, 0.05, 0.1, 0.07)
    a, b = overlaps.paper_half_axes(rng, 1.0)
    under_lid = overlaps.place_at_overlap_fraction(
        lid, overlaps.dodecagon((0, 0), a, b, mp.mpf("1.1")), (0, -1), mp.mpf("0.0003"),
        mp.mpf("0.05"))
    result.append(Geometry(
        "wall-lid", "wall", "dodecagon under a driven lid moving down at 0.01 m/s (particle is P)",
        make_body([under_lid], 0, DENSITY),
        make_body([lid], 0, WALL_DENSITY, wall=True, fixed=True, velocity=(0.0, -0.01))))
    side_wall = overlaps.axis_aligned_rectangle(0.1, -0.1, 0.12, 0.1)
    a, b = overlaps.paper_half_axes(rng, 1.4)
    shape = overlaps.cluster_monomers((0, 0), a, b, mp.mpf("2.2"), "0.2")
    cluster = _placed_cluster(side_wall, shape, 2, mp.pi, "0.0005")
    result.append(Geometry(
        "wall-cluster", "wall", "c-20% cluster quadrant against a fixed side wall (wall is Q)",
        make_body(cluster, 2, DENSITY), make_body([side_wall], 0, WALL_DENSITY, wall=True, fixed=True),
        cluster=True))

    fixed_square = overlaps.axis_aligned_rectangle(0.01, 0, 0.02, 0.01)
    a, b = overlaps.paper_half_axes(rng, 1.0)
    on_square = overlaps.place_at_overlap_fraction(
        fixed_square, overlaps.dodecagon((0, 0), a, b, mp.mpf("0.7")),
        (mp.cos(mp.mpf("2.8")), mp.sin(mp.mpf("2.8"))), mp.mpf("0.01"), mp.mpf("0.05"))
    result.append(Geometry(
        "fixed-square", "fixed", "dodecagon on an immobile 1 cm square (not a wall; Q is fixed)",
        make_body([on_square], 0, DENSITY), make_body([fixed_square], 0, DENSITY, fixed=True)))
    result.append(Geometry(
        "fixed-square-face-on", "fixed", "1 cm square face-on into an immobile square (P is fixed)",
        make_body([overlaps.axis_aligned_rectangle(0, 0, side, side)], 0, DENSITY, fixed=True),
        make_body([overlaps.axis_aligned_rectangle(side - 1e-4, 0, 2 * side - 1e-4, side)], 0, DENSITY)))
    a, b = overlaps.paper_half_axes(rng, 1.4)
    heavy = overlaps.dodecagon((mp.mpf("0.05"), mp.mpf("0.02")), 2 * a, 2 * b, mp.mpf("0.1"))
    light = overlaps.place_at_overlap_fraction(
        heavy, overlaps.dodecagon((0, 0), a, b, mp.mpf("1.9")),
        (mp.cos(mp.mpf("0.9")), mp.sin(mp.mpf("0.9"))), mp.mpf("0.01"), mp.mpf("0.05"))
    result.append(Geometry(
        "fixed-dodecagon", "fixed", "dodecagon on an immobile dodecagon twice its size (P is fixed)",
        make_body([heavy], 0, DENSITY, fixed=True), make_body([light], 0, DENSITY)))
    return result


# ------------------------------------------------------------------------ scenarios


@dataclass(frozen=True)
class Scenario:
    """A kinematic regime: targets for the damping ratio and the spring, and law options.

    ``damping_ratio`` is the target F_diss/F_el before the cutoff (−1 reaches it); the spring
    targets are fractions of the case's Coulomb limit estimate μN: ``previous_spring`` = ξ_old
    and ``increment`` = −k_t v_t dt. The time step is dt = T/``steps_per_contact_time``; the
    capped cases use T/100, where the backward rate (at most A/dt) can exceed the cap.
    """

    name: str
    damping_ratio: float
    previous_spring: float
    increment: float
    damping_cap: float | None = None
    tangential_damping: float = 0.0
    new_contact: bool = False
    steps_per_contact_time: int = 20


SCENARIOS = (
    Scenario("approach-stick", 0.4, 0.2, -0.3),
    Scenario("approach-slide", 0.8, 0.5, 1.2),
    Scenario("separation-stick", -0.5, -0.3, 0.4),
    Scenario("separation-slide", -0.6, 1.5, -0.1),
    Scenario("cutoff", -2.5, 0.4, 0.3),
    Scenario("cutoff-just", -1.2, -0.2, 0.1),
    Scenario("capped", 7.0, 0.1, -0.5, damping_cap=4.0, steps_per_contact_time=100),
    Scenario("cap-inactive", 1.5, -0.4, -0.3, damping_cap=4.0),
    Scenario("tangential-damping", 0.3, 0.1, 0.2, tangential_damping=0.7),
    Scenario("new-contact", 0.6, 0.0, 0.5, new_contact=True),
)

FORCE_POINTS = ("centroid", "chord_midpoint")
AREA_RATES = ("exact", "backward")


def _mpf_pair(values):
    return [mp.mpf(values[0]), mp.mpf(values[1])]


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _norm(a):
    return mp.sqrt(a[0] ** 2 + a[1] ** 2)


def _point_velocity(body, point):
    """v(p) = V + ω ẑ × (p − X), mpmath."""
    velocity = _mpf_pair(body["velocity"])
    omega = mp.mpf(body["angular_velocity"])
    centre = _mpf_pair(body["centre_of_mass"])
    return [velocity[0] - omega * (point[1] - centre[1]), velocity[1] + omega * (point[0] - centre[0])]


def law(case_input) -> dict:
    """The model equations at mp.dps digits for one case input (plain dict, see README).

    Returns a dict of mpf values: the nine outputs plus the intermediate quantities
    (characteristic length, reduced mass, area rate, raw damping, tangential velocity).
    """
    parameters, overlap, memory = case_input["parameters"], case_input["overlap"], case_input["memory"]
    body_p, body_q = case_input["bodies"]
    youngs_modulus = mp.mpf(parameters["youngs_modulus"])
    normal = _mpf_pair(overlap["normal"])
    tangent = [-normal[1], normal[0]]
    point = _mpf_pair(overlap["centroid"] if parameters["force_point"] == "centroid"
                      else overlap["chord_midpoint"])
    reference_key = "centre_of_mass" if parameters["characteristic_length"] == "cluster" else "monomer_centroid"
    lever_p = _norm([point[k] - mp.mpf(body_p[reference_key][k]) for k in range(2)])
    lever_q = _norm([point[k] - mp.mpf(body_q[reference_key][k]) for k in range(2)])
    if body_p["wall"]:
        length = 4 * lever_q
    elif body_q["wall"]:
        length = 4 * lever_p
    else:
        length = 4 * lever_p * lever_q / (lever_p + lever_q)
    area = mp.mpf(overlap["area"])
    elastic = youngs_modulus * area / length
    mass_p, mass_q = mp.mpf(body_p["mass"]), mp.mpf(body_q["mass"])
    reduced_mass = mass_p * mass_q / (mass_p + mass_q)
    if parameters["area_rate"] == "exact":
        translation = [0, 0]
        for body, sign in ((body_q, 1), (body_p, -1)):
            omega = mp.mpf(body["angular_velocity"])
            centre = _mpf_pair(body["centre_of_mass"])
            velocity = _mpf_pair(body["velocity"])
            translation[0] += sign * (velocity[0] + omega * centre[1])
            translation[1] += sign * (velocity[1] - omega * centre[0])
        rotation = mp.mpf(body_q["angular_velocity"]) - mp.mpf(body_p["angular_velocity"])
        gradient = _mpf_pair(overlap["area_gradient"])
        area_rate = (translation[0] * gradient[0] + translation[1] * gradient[1]
                     + rotation * mp.mpf(overlap["area_rate_moment"]))
    else:
        area_rate = (area - mp.mpf(memory["previous_area"])) / mp.mpf(parameters["dt"])
    raw_damping = mp.mpf(parameters["damping"]) * mp.sqrt(reduced_mass * youngs_modulus) * area_rate / length
    damping = raw_damping
    if parameters["damping_cap"] is not None:
        damping = min(damping, mp.mpf(parameters["damping_cap"]) * elastic)
    normal_force = max(elastic + damping, mp.mpf(0))
    velocity_q, velocity_p = _point_velocity(body_q, point), _point_velocity(body_p, point)
    tangential_velocity = sum(tangent[k] * (velocity_q[k] - velocity_p[k]) for k in range(2))
    limit = mp.mpf(parameters["friction"]) * normal_force
    stiffness = mp.mpf(parameters["tangential_stiffness"])
    trial = mp.mpf(memory["spring"]) - stiffness * tangential_velocity * mp.mpf(parameters["dt"])
    spring = min(max(trial, -limit), limit)
    tangential = spring
    eta = mp.mpf(parameters["tangential_damping"])
    if eta != 0:
        tangential = min(max(spring - eta * mp.sqrt(stiffness * reduced_mass) * tangential_velocity, -limit), limit)
    force_q = [normal_force * normal[k] + tangential * tangent[k] for k in range(2)]
    force_p = [-force_q[0], -force_q[1]]
    arm_p = [point[k] - mp.mpf(body_p["centre_of_mass"][k]) for k in range(2)]
    arm_q = [point[k] - mp.mpf(body_q["centre_of_mass"][k]) for k in range(2)]
    return {
        "elastic_force": elastic, "damping_force": normal_force - elastic, "normal_force": normal_force,
        "spring": spring, "tangential_force": tangential, "force_p": force_p, "force_q": force_q,
        "torque_p": _cross(arm_p, force_p), "torque_q": _cross(arm_q, force_q),
        "characteristic_length": length, "reduced_mass": reduced_mass, "area_rate": area_rate,
        "raw_damping_force": raw_damping, "tangential_velocity": tangential_velocity,
        "trial_spring": trial, "lever_arms": [lever_p, lever_q],
    }


def _body_input(body: Body, velocity, angular_velocity) -> dict:
    return {"mass": body.mass, "centre_of_mass": list(body.centre_of_mass),
            "monomer_centroid": list(body.monomer_centroid), "velocity": [float(v) for v in velocity],
            "angular_velocity": float(angular_velocity), "wall": body.wall, "fixed": body.fixed}


def _overlap_input(geometry: Geometry) -> dict:
    result = overlaps.reference_overlap(geometry.body_p.monomer, geometry.body_q.monomer)
    if result.area == 0:
        raise RuntimeError(f"{geometry.name}: the monomers do not overlap")
    return {
        "area": float(result.area),
        "centroid": [float(c) for c in result.centroid],
        "normal": [float(c) for c in result.normal],
        "area_gradient": [float(c) for c in result.area_gradient],
        "area_rate_moment": float(result.area_rate_moment),
        "chord_length": float(result.chord_length),
        "chord_midpoint": [float(c) for c in result.chord_midpoint],
    }


def _solve_velocities(geometry, overlap, parameters, scenario, rng):
    """Body velocities and memory that put the case in the scenario's regime.

    The free body (Q unless Q is fixed) gets a random base velocity plus s n + w t: the exact
    area rate is linear in s (dȦ/ds = n·G = −L) and the tangential velocity linear in w
    (dv_t/dw = 1), so both targets are met by one linear solve each, in mpmath.
    """
    speed = mp.mpf("0.05")
    size = overlaps._to_mpf(overlaps.bounding_scale(_exact(geometry.body_p.monomer), _exact(geometry.body_q.monomer)))
    bodies = []
    for body in (geometry.body_p, geometry.body_q):
        if body.fixed:
            bodies.append([_mpf_pair(body.velocity), mp.mpf(body.angular_velocity)])
        else:
            bodies.append([[speed * (rng.random() - mp.mpf("0.5")), speed * (rng.random() - mp.mpf("0.5"))],
                           speed / size * (rng.random() - mp.mpf("0.5"))])
    moving = 0 if geometry.body_q.fixed else 1
    sign = 1 if moving == 1 else -1
    normal = _mpf_pair(overlap["normal"])
    tangent = [-normal[1], normal[0]]

    def case_input(shift, slide, spring, previous_area):
        velocities = [list(bodies[0][0]), list(bodies[1][0])]
        for k in range(2):
            velocities[moving][k] += sign * (shift * normal[k] + slide * tangent[k])
        return {
            "parameters": parameters, "overlap": overlap, "memory": {"spring": spring, "previous_area": previous_area},
            "bodies": [_body_input(geometry.body_p, [float(v) for v in velocities[0]], bodies[0][1]),
                       _body_input(geometry.body_q, [float(v) for v in velocities[1]], bodies[1][1])],
        }

    exact = dict(parameters, area_rate="exact", damping_cap=None)
    base = law(dict(case_input(0, 0, 0.0, 0.0), parameters=exact))
    elastic = base["elastic_force"]
    damping_unit = mp.mpf(parameters["damping"]) * mp.sqrt(base["reduced_mass"] * YOUNGS_MODULUS) / base["characteristic_length"]
    target_rate = scenario.damping_ratio * elastic / damping_unit
    shift = (target_rate - base["area_rate"]) / (-mp.mpf(overlap["chord_length"]))
    ratio = scenario.damping_ratio if scenario.damping_cap is None else min(scenario.damping_ratio, scenario.damping_cap)
    limit = mp.mpf(parameters["friction"]) * elastic * max(1 + ratio, 0)
    unit = limit if limit > 0 else mp.mpf(parameters["friction"]) * elastic
    # −k_t v_t dt = increment · unit
    target_velocity = -scenario.increment * unit / (mp.mpf(parameters["tangential_stiffness"]) * mp.mpf(parameters["dt"]))
    slide = target_velocity - base["tangential_velocity"]
    if scenario.new_contact:
        previous_area = 0.0
    else:
        previous_area = float(max(mp.mpf(overlap["area"]) - target_rate * mp.mpf(parameters["dt"]), 0))
    spring = float(scenario.previous_spring * unit)
    # round the solved velocity components to float64 as the stored input will be
    trial = case_input(float(shift), float(slide), spring, previous_area)
    return trial["bodies"], trial["memory"]


def _contact_time(body_p: Body, body_q: Body) -> float:
    """T = π √(m/Y) of the lighter free body: the time scale of dt."""
    masses = [body.mass for body in (body_p, body_q) if not body.fixed]
    return float(mp.pi * mp.sqrt(mp.mpf(min(masses)) / YOUNGS_MODULUS))


def tolerances(case_input, reference) -> dict:
    """Absolute tolerance of each output for a float64 evaluation of the same inputs.

    Each output is a Lipschitz function of the inputs (max, min and clip are continuous),
    so a float64 evaluation errs by its rounding, amplified by cancellation. The force scale
    S sums the magnitudes of every term that enters N and F_t (elastic, the raw damping from
    the summed magnitudes of the area-rate terms, the spring terms); the lever arms are
    rounded at the coordinates' magnitude R, which changes l by ulp(R)/r relative. Then
    tol(force) = (1e-12 + 4 ulp(R)/r_min)·S and tol(torque) = tol(force)·|arm| + 4 ulp(R)·S.
    1e-12 is ~1000 times the rounding of the ~30 operations involved: another correct order of
    evaluation passes, a wrong equation (errors of 1e-6 and more) does not.
    """
    parameters, overlap, memory = case_input["parameters"], case_input["overlap"], case_input["memory"]
    body_p, body_q = case_input["bodies"]
    reach = max(abs(c) for body in (body_p, body_q) for c in body["centre_of_mass"] + body["monomer_centroid"])
    reach = max(reach, max(abs(c) for c in overlap["centroid"] + overlap["chord_midpoint"]))
    ulp = float(mp.mpf(2) ** (mp.floor(mp.log(max(reach, 1e-300), 2)) - 52))
    lever = min(float(x) for x in reference["lever_arms"] if x > 0)
    relative = RELATIVE_TOLERANCE + 4 * ulp / lever
    length = float(reference["characteristic_length"])
    damping_unit = float(mp.mpf(parameters["damping"]) * mp.sqrt(reference["reduced_mass"] * YOUNGS_MODULUS)) / length
    if parameters["area_rate"] == "exact":
        translation = sum(abs(v) for body in (body_p, body_q) for v in body["velocity"]) + sum(
            abs(body["angular_velocity"]) * max(abs(c) for c in body["centre_of_mass"]) * 2 for body in (body_p, body_q))
        rate_scale = translation * overlap["chord_length"] + (
            abs(body_p["angular_velocity"]) + abs(body_q["angular_velocity"])) * abs(overlap["area_rate_moment"])
    else:
        rate_scale = (overlap["area"] + memory["previous_area"]) / parameters["dt"]
    elastic = float(reference["elastic_force"])
    normal_scale = elastic + damping_unit * rate_scale
    point = overlap["centroid"] if parameters["force_point"] == "centroid" else overlap["chord_midpoint"]
    arms = [max(abs(point[k] - body["centre_of_mass"][k]) for k in range(2)) for body in (body_p, body_q)]
    velocity_scale = sum(abs(v) for body in (body_p, body_q) for v in body["velocity"]) + sum(
        abs(body["angular_velocity"]) * arm for body, arm in zip((body_p, body_q), arms))
    stiffness = parameters["tangential_stiffness"]
    tangential_scale = (parameters["friction"] * normal_scale + abs(memory["spring"])
                        + stiffness * velocity_scale * parameters["dt"]
                        + parameters["tangential_damping"] * float(mp.sqrt(stiffness * reference["reduced_mass"])) * velocity_scale)
    force_scale = normal_scale + tangential_scale
    force = relative * force_scale
    return {
        "elastic_force": relative * elastic,
        "damping_force": relative * normal_scale,
        "normal_force": relative * normal_scale,
        "spring": relative * tangential_scale,
        "tangential_force": relative * tangential_scale,
        "force_p": force, "force_q": force,
        "torque_p": force * arms[0] * 2 + 4 * ulp * force_scale,
        "torque_q": force * arms[1] * 2 + 4 * ulp * force_scale,
    }


def regime(reference, case_input) -> dict:
    """What happens in the case, read off the reference values (for coverage and reports)."""
    parameters = case_input["parameters"]
    raw_normal = reference["elastic_force"] + reference["raw_damping_force"]
    capped = parameters["damping_cap"] is not None and reference["raw_damping_force"] > mp.mpf(parameters["damping_cap"]) * reference["elastic_force"]
    limit = mp.mpf(parameters["friction"]) * reference["normal_force"]
    return {
        "approaching": bool(reference["area_rate"] > 0),
        "cutoff": bool(raw_normal < 0 and not capped),
        "capped": bool(capped),
        "sliding": bool(abs(reference["trial_spring"]) > limit),
        "new_contact": case_input["memory"]["previous_area"] == 0.0 and case_input["memory"]["spring"] == 0.0,
    }


def _decimal(value):
    if isinstance(value, dict):
        return {key: _decimal(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_decimal(item) for item in value]
    return mp.nstr(value, DECIMAL_DIGITS)


def _float(value):
    if isinstance(value, dict):
        return {key: _float(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_float(item) for item in value]
    return float(value)


def build_reference_set() -> dict:
    """The whole reference set as a JSON-ready dictionary (deterministic)."""
    rng = random.Random(SEED)
    cases = []
    for geometry_index, geometry in enumerate(geometries(rng)):
        overlap = _overlap_input(geometry)
        lengths = ("cluster", "monomer") if geometry.cluster else ("cluster",)
        for length_index, characteristic_length in enumerate(lengths):
            for scenario_index, scenario in enumerate(SCENARIOS):
                turn = geometry_index + length_index + scenario_index
                parameters = {
                    "youngs_modulus": YOUNGS_MODULUS, "damping": 0.3 if scenario_index % 5 else 0.7,
                    "friction": 0.6, "tangential_stiffness": 2.0 / 7.0 * YOUNGS_MODULUS,
                    "tangential_damping": scenario.tangential_damping,
                    "characteristic_length": characteristic_length,
                    "force_point": FORCE_POINTS[turn % 2], "area_rate": AREA_RATES[(turn // 2) % 2],
                    "damping_cap": scenario.damping_cap,
                    "dt": _contact_time(geometry.body_p, geometry.body_q) / scenario.steps_per_contact_time,
                }
                bodies, memory = _solve_velocities(geometry, overlap, parameters, scenario, rng)
                case_input = {"parameters": parameters, "overlap": overlap, "bodies": bodies, "memory": memory}
                with mp.workdps(60):
                    reference = law(case_input)
                suffix = "" if len(lengths) == 1 else f"-{characteristic_length}-length"
                outputs = {name: reference[name] for name in OUTPUT_FIELDS}
                diagnostics = {name: reference[name] for name in (
                    "characteristic_length", "reduced_mass", "area_rate", "raw_damping_force",
                    "tangential_velocity", "trial_spring", "lever_arms")}
                cases.append({
                    "id": f"{geometry.name}{suffix}-{scenario.name}",
                    "category": geometry.category,
                    "description": f"{geometry.description}; {scenario.name.replace('-', ' ')}; "
                                   f"force at the {parameters['force_point'].replace('_', ' ')}, "
                                   f"{parameters['area_rate']} area rate",
                    "regime": regime(reference, case_input),
                    "input": case_input,
                    "decimal": _decimal(outputs),
                    "float64": _float(outputs),
                    "diagnostics": _float(diagnostics),
                    "tolerance": tolerances(case_input, reference),
                })
    return {
        "format": "refdem contact-law reference set",
        "version": 1,
        "generator": "verification/reference/make_contact_law.py",
        "seed": SEED,
        "decimal_digits": DECIMAL_DIGITS,
        "conventions": "verification/reference/README.md",
        "case_count": len(cases),
        "cases": cases,
    }


def serialise(reference_set: dict) -> str:
    """The JSON text of contact_law.json (the same stable layout as overlaps.json)."""
    return overlaps.serialise(reference_set)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: write contact_law.json, or with --check verify it is reproduced byte for byte."""
    return overlaps.generator_main(__doc__.splitlines()[0], OUTPUT_PATH, build_reference_set, argv)


if __name__ == "__main__":
    sys.exit(main())
