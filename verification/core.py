"""Common pieces of the verification checks: the result record, scene builders, trajectory
recording, penetration measurement and power-law fits.

Every check module exposes ``run(mode, out_dir, engine) -> list[CheckResult]``; ``mode`` is
``"quick"`` (CI: a few seconds per check) or ``"full"`` (the committed report).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from refdem.paper_defaults import DENSITY, YOUNGS_MODULUS
from refdem.io import write_figure_png
from refdem.scene import Scene
from refdem.simulation import DEFAULT_ENGINE, Simulation

MODES = ("quick", "full")
SIDE = 0.01
"""Side of the test squares [m] (1 cm, the particles' size scale)."""


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one verification check.

    Attributes
    ----------
    name : str
        Identifier, e.g. ``"contact_time.gear3_order"``.
    measured, expected : float
        The measured quantity and the value it is compared with.
    tolerance : float
        Allowed ``|measured - expected|`` (or the bound described in ``comparison``).
    tolerance_reason : str
        One line: why this tolerance (theory, rounding, measured convergence).
    passed : bool
    comparison : str
        How ``passed`` was decided: ``"abs"`` (|m - e| <= tol), ``"at_least"`` (m >= e - tol),
        ``"at_most"`` (m <= e + tol).
    details : dict
        Further numbers (JSON-compatible) and tables.
    figures : tuple of str
        Paths of the PNG files of this check.
    seconds : float
        Wall-clock time of the check.
    precondition : bool
        True for a guard that the thing under test happened (a lid did work, a sequence
        converges), not a tolerance on an error: the report lists it without a ratio.
    """

    name: str
    measured: float
    expected: float
    tolerance: float
    tolerance_reason: str
    passed: bool
    comparison: str = "abs"
    details: dict = field(default_factory=dict)
    figures: tuple[str, ...] = ()
    seconds: float = 0.0
    precondition: bool = False

    def margin(self) -> tuple[float, float, float]:
        """(measured error, allowed, allowed / error) as the report lists them.

        ``abs``: the error is |measured − expected|, allowed the tolerance; ``at_most``: the
        error is the measured value, allowed ``expected + tolerance``; ``at_least``: the
        "error" is the measured value (an order, a fraction), allowed ``expected − tolerance``,
        and the ratio is measured / allowed (how far above the requirement).
        """
        if self.comparison == "abs":
            error, allowed = abs(self.measured - self.expected), self.tolerance
        elif self.comparison == "at_most":
            error, allowed = abs(self.measured), self.expected + self.tolerance
        else:
            error, allowed = self.measured, self.expected - self.tolerance
            return error, allowed, (error / allowed if allowed else math.inf)
        return error, allowed, (allowed / error if error else math.inf)

    def as_dict(self) -> dict:
        error, allowed, ratio = self.margin()
        return {
            "name": self.name,
            "measured": self.measured,
            "expected": self.expected,
            "tolerance": self.tolerance,
            "tolerance_reason": self.tolerance_reason,
            "passed": self.passed,
            "comparison": self.comparison,
            "error": error,
            "allowed": allowed,
            "ratio": None if self.precondition else ratio,
            "precondition": self.precondition,
            "details": _jsonable(self.details),
            "figures": list(self.figures),
            "seconds": self.seconds,
        }


def make_result(name, measured, expected, tolerance, reason, comparison="abs", details=None, figures=(),
                seconds=0.0, precondition=False) -> CheckResult:
    """Build a :class:`CheckResult`, deciding ``passed`` from ``comparison``."""
    if comparison not in ("abs", "at_least", "at_most"):
        raise ValueError(f"comparison must be 'abs', 'at_least' or 'at_most', got {comparison!r}")
    measured, expected, tolerance = float(measured), float(expected), float(tolerance)
    if comparison == "abs":
        passed = abs(measured - expected) <= tolerance
    elif comparison == "at_least":
        passed = measured >= expected - tolerance
    else:
        passed = measured <= expected + tolerance
    passed = passed and math.isfinite(measured)
    return CheckResult(name, measured, expected, tolerance, reason, bool(passed), comparison,
                       dict(details or {}), tuple(str(path) for path in figures), float(seconds), bool(precondition))


def check_mode(mode: str) -> None:
    if mode not in MODES:
        raise ValueError(f"mode must be 'quick' or 'full', got {mode!r}")


def _jsonable(value):
    if isinstance(value, dict):
        return {str(key): _jsonable(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(item) for item in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


# ---------------------------------------------------------------------------- scene building
def body(name, shape, position, velocity=(0.0, 0.0), kind="free", angle=0.0, angular_velocity=0.0, wall=False):
    """One ``[[bodies]]`` table of the scene format."""
    table = {
        "name": name, "shape": shape, "position": [float(position[0]), float(position[1])],
        "velocity": [float(velocity[0]), float(velocity[1])], "kind": kind, "angle": float(angle),
        "angular_velocity": float(angular_velocity),
    }
    if wall:
        table["wall"] = True
    return table


def scene(bodies, effects, **parameters) -> Scene:
    """A Scene from bodies and effects; ``parameters`` go to ``[parameters]`` (Tab. 1 defaults)."""
    values = {"youngs_modulus": YOUNGS_MODULUS, "density": DENSITY}
    values.update(parameters)
    return Scene.from_dict({"effects": list(effects), "parameters": values, "bodies": list(bodies)})


def square_shape(side=SIDE) -> dict:
    return {"rectangle": [side, side]}


# ---------------------------------------------------------------------------- trajectories
class Trajectory(NamedTuple):
    """Per-step record of a run (index 0 = initial state), K samples.

    Attributes
    ----------
    time : ndarray, shape (K,)
    position, velocity : ndarray, shape (K, B, 2)
    angle, angular_velocity : ndarray, shape (K, B)
    contact_count : ndarray of int, shape (K,)
    seconds : float
        Wall-clock time of the stepping.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    angle: np.ndarray
    angular_velocity: np.ndarray
    contact_count: np.ndarray
    seconds: float


def record(simulation: Simulation, steps: int, stop=None) -> Trajectory:
    """Step ``simulation`` up to ``steps`` times, recording every state.

    ``stop(simulation) -> bool`` ends the run early (checked after each step).
    """
    states = [simulation.state]
    start = time.perf_counter()
    for _ in range(int(steps)):
        simulation.step()
        states.append(simulation.state)
        if stop is not None and stop(simulation):
            break
    seconds = time.perf_counter() - start
    return Trajectory(
        time=np.array([state.time for state in states]),
        position=np.array([state.position for state in states]),
        velocity=np.array([state.velocity for state in states]),
        angle=np.array([state.angle for state in states]),
        angular_velocity=np.array([state.angular_velocity for state in states]),
        contact_count=np.array([state.contact_count for state in states]),
        seconds=seconds,
    )


def extent_along(template, position, angle, direction) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest projection on ``direction`` (2,) of a body's world vertices.

    ``position`` (K, 2) and ``angle`` (K,) give K poses; returns two arrays (K,).
    """
    vertices = np.concatenate(template.monomers)
    cosine, sine = np.cos(angle)[:, None], np.sin(angle)[:, None]
    x = position[:, 0:1] + cosine * vertices[None, :, 0] - sine * vertices[None, :, 1]
    y = position[:, 1:2] + sine * vertices[None, :, 0] + cosine * vertices[None, :, 1]
    projection = x * direction[0] + y * direction[1]
    return projection.min(axis=1), projection.max(axis=1)


def penetration(simulation: Simulation, trajectory: Trajectory, first: int, second: int, direction) -> np.ndarray:
    """Penetration depth (K,) [m] of body ``first`` into ``second`` along ``direction``.

    ``max(direction · x)`` over the vertices of ``first`` minus ``min(direction · x)`` over
    those of ``second``; positive while the bodies overlap face-on (for the flat faces and the
    polygons of these checks, the overlap depth measured normal to the contact face).
    """
    direction = np.asarray(direction, dtype=float)
    templates = [body.template for body in simulation.scene.bodies]
    _, high = extent_along(templates[first], trajectory.position[:, first], trajectory.angle[:, first], direction)
    low, _ = extent_along(templates[second], trajectory.position[:, second], trajectory.angle[:, second], direction)
    return high - low


class ContactWindow(NamedTuple):
    """Start and end time [s] of the first contact, refined to the zero of the penetration."""

    start: float
    end: float

    @property
    def duration(self) -> float:
        return self.end - self.start


def contact_window(times: np.ndarray, depth: np.ndarray) -> ContactWindow:
    """The first contact episode: from the first step with ``depth > 0`` to the last one.

    Both ends are refined by linear interpolation of the depth to zero between the
    bracketing steps, using the two bracketing samples on the free-flight side (the motion
    is force-free there, so the straight line through them is the exact trajectory up to
    the integrator's free-flight error): start from the two samples before the first
    positive depth, end from the two samples after the last.

    Raises ``ValueError`` when the contact does not begin and end inside the record.
    """
    inside = depth > 0
    if not inside.any():
        raise ValueError("contact_window: the bodies never touch in the record")
    first = int(np.argmax(inside))
    after = first + int(np.argmax(~inside[first:])) if (~inside[first:]).any() else -1
    if first < 2 or after < 0 or after + 1 >= len(depth):
        raise ValueError("contact_window: the contact does not start and end inside the record "
                         "(with two free-flight samples on each side)")
    start = _zero_of_line(times[first - 2], depth[first - 2], times[first - 1], depth[first - 1])
    end = _zero_of_line(times[after], depth[after], times[after + 1], depth[after + 1])
    return ContactWindow(start, end)


def _zero_of_line(t0, y0, t1, y1) -> float:
    if y1 == y0:
        raise ValueError("contact_window: free-flight samples with no relative motion")
    return float(t0 - y0 * (t1 - t0) / (y1 - y0))


# ---------------------------------------------------------------------------- fits
class PowerFit(NamedTuple):
    """``error ≈ constant · x**order`` fitted by least squares on log-log axes."""

    order: float
    constant: float

    def __call__(self, x):
        return self.constant * np.asarray(x, dtype=float) ** self.order


def fit_power_law(x, error) -> PowerFit:
    """Least-squares fit of ``log|error| = log C + p log x``; needs at least two points."""
    x = np.asarray(x, dtype=float)
    error = np.abs(np.asarray(error, dtype=float))
    if len(x) < 2 or np.any(error <= 0) or np.any(x <= 0):
        raise ValueError("fit_power_law: need at least two points with positive x and non-zero error")
    slope, intercept = np.polyfit(np.log(x), np.log(error), 1)
    return PowerFit(float(slope), float(math.exp(intercept)))


# ---------------------------------------------------------------------------- figures
def new_figure(*args, **kwargs):
    """A matplotlib figure on the non-interactive backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as pyplot

    return pyplot.subplots(*args, **kwargs)


def save_figure(figure, out_dir, filename) -> Path:
    """Write ``figure`` to ``out_dir/filename`` (atomically, :func:`refdem.io.write_figure_png`) and close it."""
    import matplotlib.pyplot as pyplot

    figure.tight_layout()
    path = write_figure_png(Path(out_dir) / filename, figure, dpi=110)
    pyplot.close(figure)
    return path
