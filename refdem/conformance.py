"""The conformance kit: check another code's overlap, contact law or collisions against refdem's
high-precision reference data (``verification/reference/*.json``).

Three checks, one per reference file, each taking a plain Python callable:

``check_overlap(fn)``
    ``fn(P, Q) -> dict``: P, Q float64 arrays (n, 2) and (m, 2) of convex CCW polygons in
    world coordinates. Returns ``area`` (float), ``centroid`` (2,), ``normal`` (2,) and
    optionally ``area_gradient`` (2,), ``area_rate_moment``, ``chord_length``,
    ``chord_midpoint`` (2,), ``points`` (k, 2); the optional ones are checked when given.
``check_contact_law(fn)``
    ``fn(case_input) -> dict``: one contact fully specified as a dict (overlap geometry,
    two bodies, contact memory, parameters). Returns ``elastic_force``, ``damping_force``,
    ``normal_force``, ``spring``, ``tangential_force`` (floats [N]), ``force_p``, ``force_q``
    ((2,) [N]) and ``torque_p``, ``torque_q`` (floats [N m]).
``check_collision(fn)``
    ``fn(case_input) -> dict``: two bodies set up before a collision. Returns ``dt`` (the
    time step used [s]; 0 for a method without a fixed step), ``contact_time`` [s],
    ``velocity`` ((2, 2) [m/s]) and ``angular_velocity`` ((2,) [1/s]) after separation.

Each returns a :class:`KitReport`: one :class:`CaseOutcome` per case (the worst quantity,
its error and tolerance), the worst case, and ``passed``. Tolerances are stated per quantity
with their reason in ``docs/conformance.md``; a callable that raises fails that case with the
exception's message. Input and output schemas: ``verification/reference/README.md``.

Example in another code's pytest suite::

    from refdem.conformance import check_contact_law

    def test_contact_law_conforms():
        report = check_contact_law(my_law_adapter)
        assert report.passed, report.table()
"""

from __future__ import annotations

import copy
import importlib.util
import json
import math
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from refdem.geometry import polygon_centroid

KINDS = ("overlap", "contact_law", "collision")
KIT_FILES = {"overlap": "overlaps.json", "contact_law": "contact_law.json", "collision": "collisions.json"}


def kit_directory() -> Path:
    """The folder holding the reference files (the package ``refdem.verification.reference``).

    Located without importing its generators (they set mpmath's global precision).
    """
    spec = importlib.util.find_spec("refdem.verification.reference")
    if spec is None or not spec.submodule_search_locations:
        raise ValueError("the reference data (package refdem.verification.reference) cannot be found")
    return Path(list(spec.submodule_search_locations)[0])


@lru_cache(maxsize=None)
def load_kit(kind: str) -> dict:
    """The parsed reference file of ``kind`` ("overlap", "contact_law" or "collision")."""
    if kind not in KINDS:
        raise ValueError(f"unknown kit {kind!r}: choose one of {', '.join(KINDS)}")
    path = kit_directory() / KIT_FILES[kind]
    if not path.is_file():
        raise ValueError(f"the reference file {path} is missing (its generator make_*.py beside it writes it)")
    return json.loads(path.read_text(encoding="utf-8"))


def conformance_kind(kind: str):
    """Decorator naming the kit a callable is written for (``refdem conformance`` reads it)."""
    if kind not in KINDS:
        raise ValueError(f"unknown kit {kind!r}: choose one of {', '.join(KINDS)}")

    def mark(function):
        function.conformance_kind = kind
        return function

    return mark


# ------------------------------------------------------------------------ reports


@dataclass(frozen=True)
class CaseOutcome:
    """Result of one case.

    Attributes
    ----------
    case_id : str
    passed : bool
    quantity : str
        The quantity with the largest error/tolerance ratio (or the one that failed to
        compute).
    error, tolerance : float
        Its absolute error and tolerance (``nan`` when the callable failed).
    message : str
        Empty, or why the case failed.
    quantities : dict
        ``{quantity: (error, tolerance)}`` for every quantity compared.
    """

    case_id: str
    passed: bool
    quantity: str
    error: float
    tolerance: float
    message: str = ""
    quantities: dict = None

    @property
    def ratio(self) -> float:
        """error / tolerance (inf when the callable failed)."""
        if not math.isfinite(self.error):
            return math.inf
        return self.error / self.tolerance if self.tolerance > 0 else (0.0 if self.error == 0 else math.inf)

    def as_dict(self) -> dict:
        return {"id": self.case_id, "passed": self.passed, "quantity": self.quantity,
                "error": _json_number(self.error), "tolerance": _json_number(self.tolerance),
                "ratio": _json_number(self.ratio), "message": self.message,
                "quantities": {name: {"error": _json_number(error), "tolerance": _json_number(tolerance)}
                               for name, (error, tolerance) in (self.quantities or {}).items()}}


@dataclass(frozen=True)
class KitReport:
    """Outcomes of one kit for one callable."""

    kind: str
    callable_name: str
    outcomes: tuple
    seconds: float

    @property
    def passed(self) -> bool:
        return all(outcome.passed for outcome in self.outcomes)

    @property
    def failures(self) -> list:
        return [outcome for outcome in self.outcomes if not outcome.passed]

    @property
    def worst(self) -> CaseOutcome:
        """The case with the largest error/tolerance ratio."""
        return max(self.outcomes, key=lambda outcome: outcome.ratio)

    def table(self) -> str:
        """A text table: cases, passed, the worst error and the case where it occurs; then the
        failing cases (at most 40)."""
        worst = self.worst
        lines = [
            f"{KIT_FILES[self.kind]} — {self.callable_name}",
            f"  {'cases':>6}  {'passed':>6}  {'worst error/tol':>15}  {'quantity':<18} case",
            f"  {len(self.outcomes):>6}  {len(self.outcomes) - len(self.failures):>6}  "
            f"{_format_ratio(worst.ratio):>15}  {worst.quantity:<18} {worst.case_id}",
            f"  worst: error {worst.error:.3g}, tolerance {worst.tolerance:.3g}"
            + (f" ({worst.message})" if worst.message else ""),
        ]
        failures = self.failures
        if failures:
            lines.append(f"  FAILED {len(failures)} case(s):")
            for outcome in failures[:40]:
                lines.append(f"    {outcome.case_id}: {outcome.quantity} error {outcome.error:.3g} > "
                             f"tolerance {outcome.tolerance:.3g}" + (f" ({outcome.message})" if outcome.message else ""))
            if len(failures) > 40:
                lines.append(f"    … and {len(failures) - 40} more (see the JSON report)")
        return "\n".join(lines)

    def as_dict(self) -> dict:
        worst = self.worst
        return {"kit": KIT_FILES[self.kind], "kind": self.kind, "callable": self.callable_name,
                "cases": len(self.outcomes), "passed": len(self.outcomes) - len(self.failures),
                "all_passed": self.passed, "seconds": self.seconds, "worst": worst.as_dict(),
                "failed_cases": [outcome.case_id for outcome in self.failures],
                "outcomes": [outcome.as_dict() for outcome in self.outcomes]}


def _json_number(value: float):
    return value if math.isfinite(value) else str(value)


def _format_ratio(ratio: float) -> str:
    return "failed" if not math.isfinite(ratio) else f"{ratio:.3g}"


def _name(function) -> str:
    return f"{getattr(function, '__module__', '?')}:{getattr(function, '__qualname__', repr(function))}"


def _run(kind, function, cases, compare) -> KitReport:
    start = time.perf_counter()
    outcomes = []
    for case in cases:
        try:
            outcomes.append(compare(case, function))
        except Exception as error:  # the checked code failed on this case: report it, go on
            outcomes.append(CaseOutcome(case["id"], False, "call", math.nan, math.nan,
                                        f"{type(error).__name__}: {error}"))
    return KitReport(kind, _name(function), tuple(outcomes), time.perf_counter() - start)


def _outcome(case_id, errors: dict, tolerances: dict) -> CaseOutcome:
    """The outcome from per-quantity absolute errors and tolerances."""
    ratios = {name: (errors[name] / tolerances[name] if tolerances[name] > 0
                     else (0.0 if errors[name] == 0 else math.inf)) for name in errors}
    for name, error in errors.items():
        if not math.isfinite(error):
            ratios[name] = math.inf
    quantity = max(ratios, key=ratios.get)
    passed = all(ratio <= 1.0 for ratio in ratios.values())
    return CaseOutcome(case_id, passed, quantity, float(errors[quantity]), float(tolerances[quantity]),
                       quantities={name: (float(errors[name]), float(tolerances[name])) for name in errors})


def _maximum_difference(actual, expected) -> float:
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    if actual.shape != expected.shape:
        raise ValueError(f"shape {actual.shape}, expected {expected.shape}")
    if actual.size == 0:
        return 0.0
    difference = np.abs(actual - expected)
    return float(np.nan_to_num(difference, nan=np.inf).max())


def _selected(kind, cases):
    kit_cases = load_kit(kind)["cases"]
    if cases is None:
        return kit_cases
    wanted = set(cases)
    selected = [case for case in kit_cases if case["id"] in wanted]
    missing = wanted - {case["id"] for case in selected}
    if missing:
        raise ValueError(f"no such {kind} case(s): {', '.join(sorted(missing))}")
    return selected


# ------------------------------------------------------------------------ overlaps

OVERLAP_REQUIRED = ("area", "centroid", "normal")
OVERLAP_OPTIONAL = ("area_gradient", "area_rate_moment", "chord_length", "chord_midpoint", "points")

KERNEL_RELATIVE_TOLERANCE = 1e-12
"""A float64 overlap kernel agrees with the exact overlap to 1e-12 of the pair's scale s;
rounding in a well-conditioned kernel is ~1e-15·s."""

CROSSING_CONDITION_ALLOWANCE = 100.0
"""Tolerances of crossing-dependent fields grow ∝ κ = 1/|sin θ| once κ exceeds 100: a crossing
point of edges at angle θ moves by δ/|sin θ| when a line moves by δ."""


def overlap_tolerances(case) -> dict:
    """Absolute tolerance of each overlap field for a float64 kernel (reasons in the README).

    With s = ``scale``, R = ``max_abs_coordinate``, c = max(1, κ/100): area 1e-12 s²;
    gradient and chord length 1e-12 s c; centroid and points 1e-12 s c + ulp(R); K the
    vector tolerance × (s + R); the normal max(1e-9, 2 tol_G/L) (or, for G = 0, the
    centroid-line direction's sensitivity); the chord midpoint the position tolerance, × s/L
    unless the overlap has exactly one chord.
    """
    scale = case["scale"]
    reach = case["max_abs_coordinate"]
    conditioning = max(1.0, case["crossing_condition"] / CROSSING_CONDITION_ALLOWANCE)
    vector = KERNEL_RELATIVE_TOLERANCE * scale * conditioning
    position = vector + float(np.spacing(reach))
    tolerances = {
        "area": KERNEL_RELATIVE_TOLERANCE * scale**2,
        "centroid": position,
        "area_gradient": vector,
        "chord_length": vector,
        "area_rate_moment": vector * (scale + reach),
        "points": position,
    }
    length = case["float64"]["chord_length"]
    if length > 0:
        tolerances["normal"] = max(1e-9, 2 * vector / length)
        single_chord = case["point_count"] == 2 and case["coincident_edge_count"] == 0
        tolerances["chord_midpoint"] = position * (1.0 if single_chord else max(1.0, scale / length))
    else:
        offset = float(np.linalg.norm(polygon_centroid(case["Q"]) - polygon_centroid(case["P"])))
        tolerances["normal"] = 1e-9 if offset == 0 else max(1e-9, 2 * position / offset)
        tolerances["chord_midpoint"] = position
    return tolerances


def points_error(case, points, tolerance) -> float:
    """Largest deviation of ``points`` (k, 2) from the reference points, in their stored order
    (a cyclic shift is accepted only when a point lies on the sort's branch cut, angle ±π about
    the centroid); inf when the count differs or the order is wrong."""
    reference = np.asarray(case["float64"]["points"], dtype=float).reshape(-1, 2)
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if points.shape != reference.shape:
        return math.inf
    if len(reference) == 0:
        return 0.0
    errors = [float(np.abs(np.roll(points, -shift, axis=0) - reference).max()) for shift in range(len(reference))]
    best_shift = int(np.argmin(errors))
    if best_shift != 0:
        centroid = np.asarray(case["float64"]["centroid"])
        on_cut = (np.abs(reference[:, 1] - centroid[1]) <= tolerance) & (reference[:, 0] < centroid[0])
        if not on_cut.any():
            return math.inf
    return errors[best_shift]


def _compare_overlap(case, function) -> CaseOutcome:
    result = function(np.array(case["P"], dtype=float), np.array(case["Q"], dtype=float))
    missing = [name for name in OVERLAP_REQUIRED if name not in result]
    if missing:
        raise ValueError(f"the result lacks {', '.join(missing)}")
    fields = [name for name in OVERLAP_REQUIRED + OVERLAP_OPTIONAL if name in result]
    if not case["contact"]:
        # conventions: touching or disjoint → every field zero, no points
        errors = {name: (float(np.abs(np.asarray(result[name], dtype=float)).max(initial=0.0))
                         if name != "points" else float(len(np.asarray(result[name]).reshape(-1, 2))))
                  for name in fields}
        outcome = _outcome(case["id"], errors, {name: 0.0 for name in fields})
        if not outcome.passed:
            return CaseOutcome(case["id"], False, outcome.quantity, outcome.error, 0.0,
                               "no contact: every field must be zero and no points", outcome.quantities)
        return outcome
    tolerances = overlap_tolerances(case)
    errors = {}
    for name in fields:
        if name == "points":
            errors[name] = points_error(case, result[name], tolerances["points"])
        else:
            errors[name] = _maximum_difference(result[name], case["float64"][name])
    return _outcome(case["id"], errors, {name: tolerances[name] for name in fields})


def check_overlap(function, cases=None) -> KitReport:
    """Run ``function(P, Q) -> dict`` over ``overlaps.json`` (or the cases with the given ids)."""
    return _run("overlap", function, _selected("overlap", cases), _compare_overlap)


# ------------------------------------------------------------------------ contact law

CONTACT_LAW_OUTPUTS = ("elastic_force", "damping_force", "normal_force", "spring", "tangential_force",
                       "force_p", "force_q", "torque_p", "torque_q")


def _compare_contact_law(case, function) -> CaseOutcome:
    result = function(copy.deepcopy(case["input"]))
    missing = [name for name in CONTACT_LAW_OUTPUTS if name not in result]
    if missing:
        raise ValueError(f"the result lacks {', '.join(missing)}")
    errors = {name: _maximum_difference(result[name], case["float64"][name]) for name in CONTACT_LAW_OUTPUTS}
    return _outcome(case["id"], errors, case["tolerance"])


def check_contact_law(function, cases=None) -> KitReport:
    """Run ``function(case_input) -> dict`` over ``contact_law.json`` (tolerances stored per case)."""
    return _run("contact_law", function, _selected("contact_law", cases), _compare_contact_law)


# ------------------------------------------------------------------------ collisions

COLLISION_OUTPUTS = ("dt", "contact_time", "velocity", "angular_velocity")
REFERENCE_UNCERTAINTY_FACTOR = 10.0
"""The reference's own uncertainty (|fine − coarse| of its two tolerances) enters ×10."""


def collision_tolerances(case, dt: float) -> dict:
    """Tolerances of a collision computed with time step ``dt`` (docs/conformance.md).

    With T the case's ``contact_time_scale``, τ = dt/T, v0 the approach speed, ω0 = v0/a (a the
    largest body-frame vertex distance) and γ the damping:

    * contact time: 2 dt — a code that evaluates contacts once per step knows the start and the
      end of the contact each to within a step;
    * restitution: γ π τ + π² τ² — the damping force jumps to γ √(m* Y) L v/l at first touch;
      a fixed-step method attributes that force to the wrong instant for up to one step
      (a first-order error of at most γ π τ in e for face-on squares, less elsewhere), and a
      second-order integrator leaves (ω dt)² = (π τ)² of the motion's energy;
    * velocities: the restitution tolerance × v0; angular velocities the same × ω0, plus the
      first-order error of the explicit spring update ξ ← ξ − k_t v_t dt, μ π τ × ω0 when
      friction is on.

    Each has the reference's own uncertainty × 10 added.
    """
    parameters = case["input"]["parameters"]
    bodies = case["input"]["bodies"]
    scale = case["input"]["contact_time_scale"]
    ratio = dt / scale
    speed = math.hypot(bodies[1]["velocity"][0] - bodies[0]["velocity"][0],
                       bodies[1]["velocity"][1] - bodies[0]["velocity"][1])
    size = max(math.hypot(*vertex) for body in bodies if body["kind"] == "free" for vertex in body["monomers"][0])
    restitution = parameters["damping"] * math.pi * ratio + (math.pi * ratio) ** 2
    friction = parameters["friction"] * math.pi * ratio
    uncertainty = case["reference_uncertainty"]
    margin = REFERENCE_UNCERTAINTY_FACTOR
    return {
        "contact_time": 2.0 * dt + margin * uncertainty["contact_time"],
        "restitution": restitution + margin * uncertainty["restitution"],
        "velocity": restitution * speed + margin * uncertainty["velocity"],
        "angular_velocity": (restitution + friction) * speed / size + margin * uncertainty["angular_velocity"],
    }


def restitution_of(case, velocity) -> float:
    """e = −(v₁ − v₀)·d after / (v₁ − v₀)·d before, d = ``restitution_direction``."""
    direction = case["input"]["restitution_direction"]
    bodies = case["input"]["bodies"]
    before = [bodies[1]["velocity"][k] - bodies[0]["velocity"][k] for k in range(2)]
    after = [velocity[1][k] - velocity[0][k] for k in range(2)]
    return -(after[0] * direction[0] + after[1] * direction[1]) / (before[0] * direction[0] + before[1] * direction[1])


def _compare_collision(case, function) -> CaseOutcome:
    result = function(copy.deepcopy(case["input"]))
    missing = [name for name in COLLISION_OUTPUTS if name not in result]
    if missing:
        raise ValueError(f"the result lacks {', '.join(missing)}")
    dt = float(result["dt"])
    if not dt >= 0:
        raise ValueError(f"dt must be >= 0, got {result['dt']!r}")
    expected = case["expected"]
    velocity = np.asarray(result["velocity"], dtype=float)
    errors = {
        "contact_time": abs(float(result["contact_time"]) - expected["contact_time"]),
        "restitution": abs(restitution_of(case, velocity) - expected["restitution"]),
        "velocity": _maximum_difference(velocity, expected["velocity"]),
        "angular_velocity": _maximum_difference(result["angular_velocity"], expected["angular_velocity"]),
    }
    return _outcome(case["id"], errors, collision_tolerances(case, dt))


def check_collision(function, cases=None) -> KitReport:
    """Run ``function(case_input) -> dict`` over ``collisions.json``."""
    return _run("collision", function, _selected("collision", cases), _compare_collision)


CHECKS = {"overlap": check_overlap, "contact_law": check_contact_law, "collision": check_collision}


def check(kind: str, function, cases=None) -> KitReport:
    """The check of ``kind`` ("overlap", "contact_law" or "collision")."""
    if kind not in CHECKS:
        raise ValueError(f"unknown kit {kind!r}: choose one of {', '.join(KINDS)}")
    return CHECKS[kind](function, cases)
