"""Generate the two-body collision reference set ``collisions.json``.

Each case is a collision of two single-monomer bodies (squares face-on, free or against an
immobile partner, mass ratios 1 to 100, damping γ = 0 … 0.9; oblique dodecagon impacts
with friction). The reference integrates Newton's equations of both bodies with the model's
contact law (docs/model.md, contact law; exact area rate, force at the overlap centroid)
using an adaptive Dormand–Prince 5(4) Runge–Kutta method at a tolerance of 1e-12 relative
to the natural scales, independently of refdem's Gear integrator and float kernels:

* the overlap geometry at every stage is the exact rational overlap of ``make_overlaps.py``
  (the world vertices are the float64 values X + R(φ)v);
* the contact force is the mpmath law of ``make_contact_law.py`` with the continuous
  Cundall–Strack spring dξ/dt = −k_t v_t as an extra state variable, clipped to |ξ| ≤ μN
  where it is used and projected back after every accepted step;
* first touch is found by bisection in free flight (exact: the motion is uniform before it),
  and the integration starts there, so the jump of the damping force at first touch is
  resolved; separation (the overlap area returns to zero) is located by bisecting the length
  of the last step.

Every case is integrated at tolerances 1e-10 and 1e-12; the difference is stored as the
reference's own uncertainty. The face-on squares are also checked against the
one-dimensional oracles of ``verification/oscillator.py`` (energy quadrature of the undamped
contact time, fine RK4 with the cutoff for the damped restitution).

Run from the repository root (about 3 minutes of CPU)::

    python verification/reference/make_collisions.py          # writes collisions.json
    python verification/reference/make_collisions.py --check  # digit-for-digit comparison
"""

from __future__ import annotations

import math
import sys
from fractions import Fraction
from pathlib import Path
from typing import Sequence

import mpmath as mp

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from refdem.verification.reference import make_contact_law as contact_law  # noqa: E402
from refdem.verification.reference import make_overlaps as overlaps  # noqa: E402

OUTPUT_PATH = Path(__file__).with_name("collisions.json")
TOLERANCE = 1e-12
"""Dormand–Prince tolerance, relative to each state component's natural scale."""
COARSE_TOLERANCE = 1e-10
"""Second run; |fine − coarse| is stored as the reference uncertainty."""
STORED_DIGITS = 15
"""Significant digits written for each result (the float64 round trip needs 17; the
reference's own uncertainty, about 1e-11 relative, is far above 1e-15)."""

YOUNGS_MODULUS = contact_law.YOUNGS_MODULUS
DENSITY = contact_law.DENSITY
SIDE = 0.01
"""Side of the test squares [m]."""

# Dormand–Prince 5(4) tableau (Dormand & Prince 1980), exact rationals rounded once.
_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
_A = (
    (),
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
    (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84),
)
_B = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0)
_B_STAR = (5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40)


# ------------------------------------------------------------------------ bodies


def _second_moment(vertices) -> Fraction:
    """Exact ∫(x² + y²) dA of a CCW polygon about the origin."""
    exact = [(Fraction(x), Fraction(y)) for x, y in vertices]
    total = Fraction(0)
    for (x0, y0), (x1, y1) in overlaps._edges(exact):
        cross = x0 * y1 - x1 * y0
        total += cross * (x0 * x0 + x0 * x1 + x1 * x1 + y0 * y0 + y0 * y1 + y1 * y1)
    return total / 12


def body(name, vertices, density, position, velocity=(0.0, 0.0), angle=0.0, angular_velocity=0.0,
         kind="free", wall=False) -> dict:
    """A body of the case input; ``vertices`` in the body frame with the centroid at the origin."""
    exact = [(Fraction(x), Fraction(y)) for x, y in vertices]
    area = overlaps._twice_signed_area(exact) / 2
    centroid = overlaps._polygon_centroid(exact)
    if centroid != (0, 0):
        raise ValueError(f"{name}: the body-frame centroid must be exactly the origin")
    return {
        "name": name, "monomers": [[[float(x), float(y)] for x, y in vertices]], "density": density,
        "mass": float(Fraction(density) * area), "inertia": float(Fraction(density) * _second_moment(vertices)),
        "position": [float(position[0]), float(position[1])], "angle": float(angle),
        "velocity": [float(velocity[0]), float(velocity[1])], "angular_velocity": float(angular_velocity),
        "kind": kind, "wall": wall,
    }


def square(side=SIDE):
    half = side / 2
    return [(-half, -half), (half, -half), (half, half), (-half, half)]


def dodecagon(half_axis_a, half_axis_b):
    """Body-frame paper dodecagon (a cos 2πk/12, b sin 2πk/12): the first quadrant rounded to
    float64 and mirrored, so the vertices are exactly symmetric and the centroid is exactly 0."""
    (a, _), (x1, y1), (x2, y2), (_, b) = [
        (float(mp.mpf(half_axis_a) * mp.cos(mp.pi * k / 6)), float(mp.mpf(half_axis_b) * mp.sin(mp.pi * k / 6)))
        for k in range(4)]
    vertices = [(a, 0.0), (x1, y1), (x2, y2), (0.0, b), (-x2, y2), (-x1, y1),
                (-a, 0.0), (-x1, -y1), (-x2, -y2), (0.0, -b), (x2, -y2), (x1, -y1)]
    return vertices


# ------------------------------------------------------------------------ dynamics


class Dynamics:
    """Right-hand side of the two-body problem with one contact (both single monomers).

    State y (13,): x, y, φ of body 0 and 1 (0:3, 3:6), their velocities (6:9, 9:12) and the
    tangential spring ξ (12). Fixed bodies keep their initial pose and zero velocity.
    """

    def __init__(self, case_input):
        self.parameters = dict(case_input["parameters"], dt=0.0)
        self.bodies = case_input["bodies"]
        self.free = [b["kind"] == "free" for b in self.bodies]
        self.evaluations = 0

    def world_polygon(self, index, y):
        x0, y0, angle = y[3 * index:3 * index + 3]
        cosine, sine = math.cos(angle), math.sin(angle)
        return [(x0 + cosine * vx - sine * vy, y0 + sine * vx + cosine * vy)
                for vx, vy in self.bodies[index]["monomers"][0]]

    def overlap(self, y):
        """Exact overlap of the two monomers at state y, or None without contact."""
        exact_p = [(Fraction(x), Fraction(y_)) for x, y_ in self.world_polygon(0, y)]
        exact_q = [(Fraction(x), Fraction(y_)) for x, y_ in self.world_polygon(1, y)]
        polygon = overlaps.clip_convex_exact(exact_p, exact_q)
        if not polygon:
            return None
        area = overlaps._twice_signed_area(polygon) / 2
        if area <= 0:
            return None
        gradient, moment, _ = overlaps.gradient_and_moment(polygon, exact_p, exact_q)
        centroid = overlaps._polygon_centroid(polygon)
        length = math.hypot(float(gradient[0]), float(gradient[1]))
        return {
            "area": float(area), "centroid": [float(centroid[0]), float(centroid[1])],
            "normal": [-float(gradient[0]) / length, -float(gradient[1]) / length],
            "area_gradient": [float(gradient[0]), float(gradient[1])],
            "area_rate_moment": float(moment), "chord_length": length, "chord_midpoint": [0.0, 0.0],
        }

    def contact(self, y):
        """Contact-law values at y (dict of mpf from the mpmath law), or None."""
        overlap = self.overlap(y)
        if overlap is None:
            return None
        bodies = []
        for index, spec in enumerate(self.bodies):
            position = [y[3 * index], y[3 * index + 1]]
            bodies.append({
                "mass": spec["mass"], "centre_of_mass": position, "monomer_centroid": position,
                "velocity": [y[6 + 3 * index], y[7 + 3 * index]], "angular_velocity": y[8 + 3 * index],
                "wall": spec["wall"], "fixed": not self.free[index],
            })
        case_input = {"parameters": self.parameters, "overlap": overlap, "bodies": bodies,
                      "memory": {"spring": y[12], "previous_area": 0.0}}
        with mp.workdps(30):
            return contact_law.law(case_input)

    def __call__(self, y):
        self.evaluations += 1
        derivative = [0.0] * 13
        values = self.contact(y)
        for index in range(2):
            if not self.free[index]:
                continue
            derivative[3 * index:3 * index + 3] = y[6 + 3 * index:9 + 3 * index]
            if values is not None:
                key = "p" if index == 0 else "q"
                force = values[f"force_{key}"]
                spec = self.bodies[index]
                derivative[6 + 3 * index] = float(force[0]) / spec["mass"]
                derivative[7 + 3 * index] = float(force[1]) / spec["mass"]
                derivative[8 + 3 * index] = float(values[f"torque_{key}"]) / spec["inertia"]
        if values is not None:
            derivative[12] = -self.parameters["tangential_stiffness"] * float(values["tangential_velocity"])
        return derivative

    def project_spring(self, y):
        """ξ clipped to the Coulomb limit μN at state y (0 without contact)."""
        values = self.contact(y)
        limit = 0.0 if values is None else self.parameters["friction"] * float(values["normal_force"])
        y = list(y)
        y[12] = min(max(y[12], -limit), limit)
        return y


def _dormand_prince_step(function, y, h):
    """One Dormand–Prince step: (5th-order solution, error estimate)."""
    stages = []
    for row in _A:
        point = [y[k] + h * sum(a * stage[k] for a, stage in zip(row, stages)) for k in range(len(y))]
        stages.append(function(point))
    fifth = [y[k] + h * sum(b * stage[k] for b, stage in zip(_B, stages)) for k in range(len(y))]
    error = [h * sum((b - b_star) * stage[k] for b, b_star, stage in zip(_B, _B_STAR, stages))
             for k in range(len(y))]
    return fifth, error


def _scales(case_input):
    """Natural scale of each state component: size, 1 rad, speed, speed/size, μ·F."""
    speed = max(math.hypot(*b["velocity"]) for b in case_input["bodies"]) or 1.0
    size = max(abs(c) for b in case_input["bodies"] for v in b["monomers"][0] for c in v)
    mass = min(b["mass"] for b in case_input["bodies"])
    force = speed * math.sqrt(mass * case_input["parameters"]["youngs_modulus"])
    return [size, size, 1.0] * 2 + [speed, speed, speed / size] * 2 + [force]


def _in_contact(dynamics, y):
    return dynamics.overlap(y) is not None


def _free_flight(y, duration):
    y = list(y)
    for index in range(2):
        for k in range(3):
            y[3 * index + k] += duration * y[6 + 3 * index + k]
    return y


def integrate(case_input, tolerance=TOLERANCE):
    """Touch, contact and separation of one case; returns a dict of floats."""
    dynamics = Dynamics(case_input)
    y0 = []
    for spec in case_input["bodies"]:
        y0 += [spec["position"][0], spec["position"][1], spec["angle"]]
    for spec in case_input["bodies"]:
        y0 += [spec["velocity"][0], spec["velocity"][1], spec["angular_velocity"]]
    y0.append(0.0)
    end_time = case_input["end_time"]

    # first touch: scan the uniform free flight (every T/20, less than a contact lasts),
    # then bisect the bracket to the last bit
    spacing = case_input["contact_time_scale"] / 20
    low, high = 0.0, None
    for k in range(1, int(end_time / spacing) + 2):
        if _in_contact(dynamics, _free_flight(y0, k * spacing)):
            high = k * spacing
            break
        low = k * spacing
    if high is None:
        raise RuntimeError("the bodies never touch before end_time")
    for _ in range(80):
        middle = 0.5 * (low + high)
        if middle in (low, high):
            break
        if _in_contact(dynamics, _free_flight(y0, middle)):
            high = middle
        else:
            low = middle
    touch_time = high
    y = _free_flight(y0, touch_time)
    before = [y[9] - y[6], y[10] - y[7]]

    scales = _scales(case_input)
    now, h = touch_time, 1e-4 * case_input["contact_time_scale"]
    separation = None
    for _ in range(200000):
        candidate, error = _dormand_prince_step(dynamics, y, h)
        norm = max(abs(e) / (tolerance * s) for e, s in zip(error, scales))
        if norm <= 1.0:
            if not _in_contact(dynamics, candidate):
                # separation inside this step: bisect the step length
                inside, outside = 0.0, h
                for _ in range(60):
                    middle = 0.5 * (inside + outside)
                    if _in_contact(dynamics, _dormand_prince_step(dynamics, y, middle)[0]):
                        inside = middle
                    else:
                        outside = middle
                separation = now + outside
                y = _dormand_prince_step(dynamics, y, outside)[0]
                break
            y = dynamics.project_spring(candidate)
            now += h
        h *= min(5.0, max(0.2, 0.9 * (norm if norm > 0 else 1e-10) ** -0.2))
        if now >= end_time:
            break
    if separation is None:
        raise RuntimeError("the bodies did not separate before end_time")
    after = [y[9] - y[6], y[10] - y[7]]
    direction = case_input["restitution_direction"]
    restitution = -(after[0] * direction[0] + after[1] * direction[1]) / (
        before[0] * direction[0] + before[1] * direction[1])
    if _in_contact(dynamics, _free_flight(y, end_time - separation)):
        raise RuntimeError("the bodies touch again before end_time")
    return {
        "touch_time": touch_time, "contact_time": separation - touch_time, "restitution": restitution,
        "velocity": [[y[6], y[7]], [y[9], y[10]]], "angular_velocity": [y[8], y[11]],
        "evaluations": dynamics.evaluations,
    }


# ------------------------------------------------------------------------ the cases


def _parameters(damping, friction=0.6):
    return {"youngs_modulus": YOUNGS_MODULUS, "damping": damping, "friction": friction,
            "tangential_stiffness": 2.0 / 7.0 * YOUNGS_MODULUS, "tangential_damping": 0.0,
            "characteristic_length": "cluster", "force_point": "centroid", "area_rate": "exact",
            "damping_cap": None}


def _contact_time_scale(bodies):
    """π √(m_rel/Y) with m_rel the reduced mass of the free relative motion [s]."""
    masses = [b["mass"] for b in bodies if b["kind"] == "free"]
    fixed = any(b["kind"] != "free" for b in bodies)
    relative = masses[0] if fixed else masses[0] * masses[1] / (masses[0] + masses[1])
    return math.pi * math.sqrt(relative / YOUNGS_MODULUS)


def _back_off(case_input) -> None:
    """Move body 1 from its aim point (overlapping body 0) back against the relative velocity
    until the bodies just touch (bisection, exact overlap), then a further half contact time
    of flight."""
    bodies = case_input["bodies"]
    scale = case_input["contact_time_scale"]
    relative = [bodies[1]["velocity"][k] - bodies[0]["velocity"][k] for k in range(2)]
    speed = math.hypot(*relative)
    unit = [relative[0] / speed, relative[1] / speed]
    aim = list(bodies[1]["position"])
    dynamics = Dynamics(case_input)

    def touching(distance):
        state = [bodies[0]["position"][0], bodies[0]["position"][1], bodies[0]["angle"],
                 aim[0] - distance * unit[0], aim[1] - distance * unit[1], bodies[1]["angle"]]
        return _in_contact(dynamics, state + [0.0] * 7)

    inside, outside = 0.0, 0.05
    if not touching(inside) or touching(outside):
        raise RuntimeError("the aim point must overlap and 5 cm back must not")
    for _ in range(60):
        middle = 0.5 * (inside + outside)
        inside, outside = (middle, outside) if touching(middle) else (inside, middle)
    distance = outside + 0.5 * speed * scale
    bodies[1]["position"] = [aim[0] - distance * unit[0], aim[1] - distance * unit[1]]
    case_input["end_time"] = 20.0 * scale


def case_inputs() -> list[tuple[str, str, dict]]:
    """(id, description, input) of every case."""
    cases = []
    speed = 0.1
    # half a contact time of flight before first touch
    gap = 0.5 * speed * math.pi * math.sqrt(DENSITY * SIDE**2 / YOUNGS_MODULUS)

    def add(case_id, description, bodies, parameters, direction=(1.0, 0.0), flight=None):
        scale = _contact_time_scale(bodies)
        separation = (bodies[1]["position"][0] - bodies[0]["position"][0]) - SIDE
        closing = bodies[0]["velocity"][0] - bodies[1]["velocity"][0]
        flight = separation / closing if flight is None else flight
        cases.append((case_id, description, {
            "parameters": parameters, "bodies": bodies, "restitution_direction": list(direction),
            "contact_time_scale": scale, "end_time": flight + 20.0 * scale,
        }))

    for damping in (0.0, 0.1, 0.3, 0.5, 0.7, 0.9):
        add(f"squares-immobile-gamma-{damping}",
            f"1 cm square at {speed} m/s face-on into an immobile square (its mass enters m*), γ = {damping}",
            [body("mover", square(), DENSITY, (0.0, 0.0), (speed, 0.0)),
             body("target", square(), DENSITY, (SIDE + gap, 0.0), kind="fixed")],
            _parameters(damping))
    for damping in (0.0, 0.3, 0.9):
        add(f"squares-free-gamma-{damping}",
            f"two free equal 1 cm squares face-on, ±{speed / 2} m/s, γ = {damping}",
            [body("left", square(), DENSITY, (0.0, 0.0), (speed / 2, 0.0)),
             body("right", square(), DENSITY, (SIDE + gap, 0.0), (-speed / 2, 0.0))],
            _parameters(damping))
    for ratio, damping in ((10, 0.3), (100, 0.3), (100, 0.0)):
        add(f"squares-mass-ratio-{ratio}-gamma-{damping}",
            f"free 1 cm squares face-on, the right one {ratio}× denser, γ = {damping}",
            [body("light", square(), DENSITY, (0.0, 0.0), (speed, 0.0)),
             body("heavy", square(), DENSITY * ratio, (SIDE + gap, 0.0))],
            _parameters(damping))

    a_p, b_p = 0.0062, 0.0049
    a_q, b_q = 0.0058, 0.0052
    add("dodecagons-oblique-immobile",
        "dodecagon (spinning, 30° incidence) onto an immobile dodecagon, μ = 0.6, γ = 0.3",
        [body("mover", dodecagon(a_p, b_p), DENSITY, (0.0, 0.0), (0.1 * math.cos(0.5236), 0.1 * math.sin(0.5236)),
              angle=0.3, angular_velocity=5.0),
         body("target", dodecagon(a_q, b_q), DENSITY, (0.0095, 0.005), angle=1.1, kind="fixed")],
        _parameters(0.3), direction=(math.cos(0.48), math.sin(0.48)), flight=0.0)
    add("dodecagons-oblique-free",
        "two free dodecagons, impact parameter 0.4 of the size, μ = 0.6, γ = 0.3",
        [body("left", dodecagon(a_p, b_p), DENSITY, (0.0, 0.0), (0.08, 0.0), angle=0.2),
         body("right", dodecagon(a_q, b_q), DENSITY, (0.0105, 0.0042), (-0.04, 0.0), angle=0.9,
              angular_velocity=-3.0)],
        _parameters(0.3), direction=(0.95, 0.31), flight=0.0)
    add("dodecagon-oblique-wall",
        "dodecagon sliding obliquely into a fixed wall (l = 4 r_particle), μ = 0.6, γ = 0.3",
        [body("wall", [(-0.05, -0.005), (0.05, -0.005), (0.05, 0.005), (-0.05, 0.005)], 5000.0,
              (0.0, 0.0), kind="fixed", wall=True),
         body("particle", dodecagon(a_p, b_p), DENSITY, (0.0, 0.0095), (0.08, -0.06), angle=0.4,
              angular_velocity=2.0)],
        _parameters(0.3), direction=(0.0, 1.0), flight=0.0)
    for _, _, case_input in cases[-3:]:
        _back_off(case_input)
    return cases


def _rounded(value):
    if isinstance(value, dict):
        return {key: _rounded(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_rounded(item) for item in value]
    return float(f"{value:.{STORED_DIGITS}g}")


def face_on_oracle(case_input) -> dict | None:
    """One-dimensional oracle of a face-on square case (``verification/oscillator.py``).

    Equal squares of side a face-on: A = a δ, l = a − δ, so m_rel δ'' = −max(Y a δ + γ √(m* Y)
    a δ', 0)/(a − δ). Undamped: the contact time by energy quadrature (mpmath); damped: the
    restitution by fine RK4 with the cutoff (error ~3e-9). None for other cases.
    """
    from refdem.verification.oscillator import collide_rk4, contact_time_quadrature, square_collision_force, square_elastic

    bodies = case_input["bodies"]
    if any(b["monomers"][0] != [[float(x), float(y)] for x, y in square()] for b in bodies) or any(
            b["angular_velocity"] or b["angle"] or b["velocity"][1] for b in bodies):
        return None
    parameters = case_input["parameters"]
    masses = [b["mass"] for b in bodies]
    free = [b["kind"] == "free" for b in bodies]
    relative = masses[0] if not free[1] else masses[0] * masses[1] / (masses[0] + masses[1])
    reduced = masses[0] * masses[1] / (masses[0] + masses[1])
    speed = bodies[0]["velocity"][0] - bodies[1]["velocity"][0]
    if parameters["damping"] == 0:
        value = contact_time_quadrature(square_elastic(parameters["youngs_modulus"], SIDE), relative, speed)
        return {"quantity": "contact_time", "value": value, "source": "energy quadrature (mpmath)",
                "tolerance": 1e-9 * value}
    force = square_collision_force(parameters["youngs_modulus"], SIDE, parameters["damping"], reduced)
    result = collide_rk4(force, relative, speed, case_input["contact_time_scale"])
    return {"quantity": "restitution", "value": -result.exit_rate / speed,
            "source": "RK4, 20000 steps per contact time, with the cutoff", "tolerance": 1e-7}


def build_reference_set() -> dict:
    """All cases integrated twice (fine and coarse); deterministic."""
    cases = []
    for case_id, description, case_input in case_inputs():
        fine = integrate(case_input, TOLERANCE)
        # the checked code runs until one contact-time scale after separation (the results do
        # not depend on end_time beyond separation: scan spacing and first step use T only)
        case_input["end_time"] = float(f"{fine['touch_time'] + fine['contact_time'] + case_input['contact_time_scale']:.3g}")
        coarse = integrate(case_input, COARSE_TOLERANCE)
        uncertainty = {
            "contact_time": abs(fine["contact_time"] - coarse["contact_time"]),
            "restitution": abs(fine["restitution"] - coarse["restitution"]),
            "velocity": max(abs(a - b) for u, w in zip(fine["velocity"], coarse["velocity"]) for a, b in zip(u, w)),
            "angular_velocity": max(abs(a - b) for a, b in zip(fine["angular_velocity"], coarse["angular_velocity"])),
        }
        oracle = face_on_oracle(case_input)
        if oracle is not None:
            difference = abs(fine[oracle["quantity"]] - oracle["value"])
            if difference > oracle["tolerance"]:
                raise AssertionError(f"{case_id}: {oracle['quantity']} {fine[oracle['quantity']]!r} differs from the "
                                     f"one-dimensional oracle {oracle['value']!r} by {difference:.3g}")
            oracle = {"quantity": oracle["quantity"], "value": oracle["value"], "source": oracle["source"],
                      "difference": difference}
        cases.append({
            "id": case_id, "description": description, "input": case_input, "oracle": oracle,
            "expected": _rounded({key: fine[key] for key in
                                  ("touch_time", "contact_time", "restitution", "velocity", "angular_velocity")}),
            "reference_uncertainty": _rounded(uncertainty),
        })
    return {
        "format": "refdem two-body collision reference set",
        "version": 1,
        "generator": "verification/reference/make_collisions.py",
        "solver": f"Dormand-Prince 5(4), tolerance {TOLERANCE:g} (uncertainty from a {COARSE_TOLERANCE:g} run)",
        "conventions": "verification/reference/README.md",
        "case_count": len(cases),
        "cases": cases,
    }


def serialise(reference_set: dict) -> str:
    return overlaps.serialise(reference_set)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: write collisions.json, or with --check verify it is reproduced byte for byte."""
    return overlaps.generator_main(__doc__.splitlines()[0], OUTPUT_PATH, build_reference_set, argv)


if __name__ == "__main__":
    sys.exit(main())
