"""The Scene: a validated description of a simulation (parameters, bodies, effects, output).

A scene is loaded from TOML (:meth:`Scene.from_toml`) or built from the equivalent Python dict
(:meth:`Scene.from_dict`); the format is documented in ``docs/scene-format.md``. Everything is
checked when the scene is built, so that a bad scene fails with a message that names the key
or the body, never with a traceback from deep inside numpy: unknown keys, wrong types,
non-convex or clockwise monomers, overlapping monomers of one cluster, non-positive masses,
effects that do not fit the bodies, and (in :mod:`refdem.model`) a time step above T/10.

A scene lists the **effects** it uses. An effect that is not listed is not built and costs
nothing (no friction history without ``friction``, no gravity term without ``gravity``, no wall
law without ``walls``).
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from refdem import paper_defaults, shapes
from refdem.bodies import BodyTemplate, make_body_template
from refdem.integrate import GEAR_VALUES

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

EFFECTS = ("gravity", "normal_elastic", "normal_damping", "friction", "walls", "pressure_servo")
BODY_KINDS = ("free", "fixed", "driven", "pressure")
CHARACTERISTIC_LENGTHS = ("cluster", "monomer")
FORCE_POINTS = ("centroid", "chord_midpoint")
AREA_RATES = ("exact", "backward")


class SceneError(ValueError):
    """A scene that cannot be simulated; the message names the key or body at fault."""


@dataclass(frozen=True)
class ContactLaw:
    """Parameters of the contact law (docs/model.md#contact-law; defaults: the paper's Tab. 1,
    :mod:`refdem.paper_defaults`).

    ``tangential_stiffness = None`` means the default ``(2/7) Y``.
    """

    youngs_modulus: float = paper_defaults.YOUNGS_MODULUS
    damping: float = paper_defaults.DAMPING
    friction: float = paper_defaults.FRICTION
    tangential_stiffness: float | None = None
    tangential_damping: float = 0.0
    characteristic_length: str = "cluster"
    force_point: str = "centroid"
    area_rate: str = "exact"
    damping_cap: float | None = None

    @property
    def effective_tangential_stiffness(self) -> float:
        """``k_t`` [N/m]: the given value or ``(2/7) Y``."""
        if self.tangential_stiffness is None:
            return 2.0 / 7.0 * self.youngs_modulus
        return self.tangential_stiffness


@dataclass(frozen=True)
class Integration:
    """Time-integration settings (docs/model.md#time-integration).

    ``dt = None`` selects ``dt_fraction * T`` with ``T = pi sqrt(m_min / Y)``.
    """

    dt: float | None = None
    dt_fraction: float = 0.05
    gear_values: int = 3
    allow_unstable_dt: bool = False


@dataclass(frozen=True)
class Output:
    """How long ``refdem run`` runs and when it reports.

    ``steps`` or ``duration`` [s] (0: not given; the command line may give it) set the length
    of a run; a CSV row is written every ``every`` steps, a checkpoint every
    ``checkpoint_every`` steps (0: every ten rows).
    """

    every: int = 1000
    checkpoint_every: int = 0
    steps: int = 0
    duration: float = 0.0


@dataclass(frozen=True)
class BodySpec:
    """One rigid body of a scene.

    Attributes
    ----------
    name : str
    template : BodyTemplate
        Monomers in the body frame (centre of mass at the origin), mass, inertia.
    position : ndarray, shape (2,)
        World position of the centre of mass [m].
    angle : float
        Rotation of the body frame [rad], counter-clockwise.
    velocity : ndarray, shape (2,)
        Velocity of the centre of mass [m/s]; for ``kind = "driven"`` the prescribed velocity.
    angular_velocity : float
        [rad/s]; prescribed for ``kind = "driven"``.
    kind : {"free", "fixed", "driven", "pressure"}
        Free bodies follow Newton's equations (Gear integrator); fixed ones never move; driven
        ones move at their constant prescribed velocity; pressure-controlled ones are moved
        by the servo of paper eqs. (4–5).
    wall : bool
        Contacts with this body use the infinite-wall limit ``l = 4 r_particle`` (docs/model.md#contact-law).
    pressure : float
        Servo pressure ``p`` [N/m] (``kind = "pressure"`` only).
    direction : ndarray, shape (2,)
        Unit vector along which the servo pushes the wall (inwards).
    length_between : tuple of str
        Two body names; the servo's ``l_y`` is the current gap between them measured
        perpendicular to ``direction`` (e.g. floor and lid).
    """

    name: str
    template: BodyTemplate
    position: np.ndarray
    angle: float = 0.0
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    angular_velocity: float = 0.0
    kind: str = "free"
    wall: bool = False
    pressure: float = 0.0
    direction: np.ndarray = field(default_factory=lambda: np.zeros(2))
    length_between: tuple[str, ...] = ()


@dataclass(frozen=True)
class Scene:
    """A complete, validated simulation description."""

    bodies: tuple[BodySpec, ...]
    effects: frozenset[str]
    contact: ContactLaw = ContactLaw()
    integration: Integration = Integration()
    output: Output = Output()
    gravity: tuple[float, float] = (0.0, -paper_defaults.GRAVITY)
    density: float = paper_defaults.DENSITY
    wall_density: float = paper_defaults.WALL_DENSITY
    servo_mass_factor: float = paper_defaults.SERVO_MASS_FACTOR
    max_overlap_fraction: float = 0.25
    source: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        _check_consistency(self)

    @classmethod
    def from_toml(cls, path: str | Path) -> "Scene":
        """Read and validate a TOML scene file (format: ``docs/scene-format.md``)."""
        return cls.from_dict(read_toml(path))

    @classmethod
    def from_dict(cls, data: dict) -> "Scene":
        """Validate a scene given as a dict of the TOML structure."""
        return _parse_scene(data)

    def to_json(self) -> str:
        """The scene's source dict as JSON (written beside every run's output)."""
        return json.dumps(self.source, indent=2, sort_keys=True, default=_json_default)

    @property
    def body_names(self) -> tuple[str, ...]:
        return tuple(body.name for body in self.bodies)

    def fingerprint(self) -> str:
        """A hash of everything that determines a trajectory (resume refuses a different scene)."""
        digest = hashlib.sha256(json.dumps(scene_parameters_dict(self), sort_keys=True).encode())
        for body in self.bodies:
            digest.update(repr((body.name, body.kind, body.wall, body.angle, body.angular_velocity,
                                body.pressure, body.length_between)).encode())
            for array in (*body.template.monomers, body.position, body.velocity, body.direction):
                digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
            digest.update(np.float64(body.template.mass).tobytes())
        return digest.hexdigest()


def read_toml(path: str | Path, what: str = "scene file") -> dict:
    """The dict of a TOML file; SceneError naming ``what`` and the file if it is missing,
    unreadable or not TOML (binary garbage, bad UTF-8 included)."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise SceneError(f"{what} {path} does not exist") from None
    except OSError as error:
        raise SceneError(f"{what} {path} cannot be read: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise SceneError(f"{what} {path} is not valid TOML: not UTF-8 text ({error.reason})") from None
    except tomllib.TOMLDecodeError as error:
        raise SceneError(f"{what} {path} is not valid TOML: {error}") from None


def _json_default(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


# --------------------------------------------------------------------------------------------
# Parsing with precise error messages
# --------------------------------------------------------------------------------------------

_TOP_KEYS = {"parameters", "effects", "bodies", "particle_grids", "output", "name", "description"}
_BODY_KEYS = {
    "name", "shape", "position", "angle", "velocity", "angular_velocity", "kind", "wall",
    "density", "pressure", "direction", "length_between",
}
_GRID_KEYS = {
    "name", "count", "columns", "origin", "spacing", "elongation", "constriction", "monomers",
    "seed", "base_radius", "velocity", "density",
}
_OUTPUT_KEYS = {"every", "checkpoint_every", "steps", "duration"}


def _check_keys(table: dict, allowed: set, where: str) -> None:
    if not isinstance(table, dict):
        raise SceneError(f"{where}: expected a table, got {type(table).__name__}")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise SceneError(
            f"{where}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})"
        )


def _number(value: Any, where: str, *, positive=False, non_negative=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(f"{where}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise SceneError(f"{where}: must be finite, got {value!r}")
    if positive and value <= 0.0:
        raise SceneError(f"{where}: must be positive, got {value!r}")
    if non_negative and value < 0.0:
        raise SceneError(f"{where}: must not be negative, got {value!r}")
    return value


def _integer(value: Any, where: str, *, minimum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise SceneError(f"{where}: expected an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise SceneError(f"{where}: must be at least {minimum}, got {value!r}")
    return value


def _choice(value: Any, choices: tuple, where: str) -> str:
    # of the same type too: true is not the monomer count 1, nor 4.0 the count 4
    if not any(type(value) is type(choice) and value == choice for choice in choices):
        raise SceneError(f"{where}: expected one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def _of_type(value: Any, kind: type, expected: str, where: str):
    if not isinstance(value, kind):
        raise SceneError(f"{where}: expected {expected}, got {value!r}")
    return value


def _boolean(value: Any, where: str) -> bool:
    return _of_type(value, bool, "true or false", where)


def _text(value: Any, where: str) -> str:
    return _of_type(value, str, "a string", where)


def _vector(value: Any, where: str) -> np.ndarray:
    if (
        not isinstance(value, (list, tuple, np.ndarray))
        or len(value) != 2
        or any(isinstance(item, bool) or not isinstance(item, (int, float, np.floating)) for item in value)
    ):
        raise SceneError(f"{where}: expected two numbers [x, y], got {value!r}")
    vector = np.array(value, dtype=float)
    if not np.all(np.isfinite(vector)):
        raise SceneError(f"{where}: must be finite, got {value!r}")
    return vector


def _vertices(value: Any, where: str) -> np.ndarray:
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) == 0:
        raise SceneError(f"{where}: expected a list of [x, y] vertices, got {value!r}")
    return np.array([_vector(vertex, f"{where}[{index}]") for index, vertex in enumerate(value)])


def _positive(value: Any, where: str) -> float:
    return _number(value, where, positive=True)


def _non_negative(value: Any, where: str) -> float:
    return _number(value, where, non_negative=True)


def _one_of(choices: tuple):
    return lambda value, where: _choice(value, choices, where)


def _time_step(value: Any, where: str) -> float | None:
    """A positive step [s], or None for ``"auto"`` (``dt_fraction * T``)."""
    return None if value == "auto" else _number(value, where, positive=True)


def _gravity(value: Any, where: str) -> tuple[float, float]:
    return tuple(_vector(value, where))


def _overlap_fraction(value: Any, where: str) -> float:
    fraction = _number(value, where, positive=True)
    if fraction >= 1.0:
        # a monomer inside another has its contact vector r = 0, so l = 0 and F = YA/l is infinite
        raise SceneError(
            f"{where}: must be below 1, got {fraction!r} (at full containment the "
            "contained monomer's contact vector vanishes, l = 4 r1 r2/(r1 + r2) = 0 and the force law "
            "of paper eq. (2) is singular)"
        )
    return fraction


_PARAMETER_SCHEMA = {
    "youngs_modulus": ("contact", _positive),
    "damping": ("contact", _non_negative),
    "friction": ("contact", _non_negative),
    "tangential_damping": ("contact", _non_negative),
    "tangential_stiffness": ("contact", _positive),
    "damping_cap": ("contact", _positive),
    "characteristic_length": ("contact", _one_of(CHARACTERISTIC_LENGTHS)),
    "force_point": ("contact", _one_of(FORCE_POINTS)),
    "area_rate": ("contact", _one_of(AREA_RATES)),
    "dt": ("integration", _time_step),
    "dt_fraction": ("integration", _positive),
    "gear_values": ("integration", _one_of(GEAR_VALUES)),
    "allow_unstable_dt": ("integration", _boolean),
    "gravity": ("scene", _gravity),
    "density": ("scene", _positive),
    "wall_density": ("scene", _positive),
    "servo_mass_factor": ("scene", _positive),
    "max_overlap_fraction": ("scene", _overlap_fraction),
}
"""``[parameters]`` key -> (where it goes: ContactLaw, Integration or Scene; its parser). A
parser takes the value and the key's path for the message, and returns the parsed value."""


def _parse_parameters(table: dict) -> dict:
    _check_keys(table, set(_PARAMETER_SCHEMA), "parameters")
    groups = {"contact": {}, "integration": {}, "scene": {}}
    for key, (group, parse) in _PARAMETER_SCHEMA.items():
        if key in table:
            groups[group][key] = parse(table[key], "parameters." + key)
    return {
        "contact": ContactLaw(**groups["contact"]),
        "integration": Integration(**groups["integration"]),
        **groups["scene"],
    }


def _shape_monomers(shape: Any, where: str) -> list[np.ndarray]:
    """Monomer polygons (in the shape's own frame) of a named or explicit shape."""
    if not isinstance(shape, dict) or len(shape) == 0:
        raise SceneError(f"{where}: expected a table such as {{dodecagon = [a, b]}}")
    kinds = {"dodecagon", "rectangle", "regular_polygon", "polygon", "monomers"}
    # "monomers" is both a shape (explicit polygons) and the dodecagon's monomer count
    named = ["dodecagon"] if "dodecagon" in shape else [key for key in shape if key in kinds]
    if len(named) != 1:
        raise SceneError(f"{where}: give exactly one of {', '.join(sorted(kinds))}")
    kind = named[0]
    extra = {"dodecagon": {"constriction", "monomers"}}.get(kind, set())
    _check_keys(shape, {kind} | extra, where)
    value = shape[kind]
    try:
        if kind == "dodecagon":
            if not isinstance(value, (list, tuple)) or len(value) != 2:
                raise SceneError(f"{where}.dodecagon: expected half axes [a, b]")
            a = _number(value[0], f"{where}.dodecagon[0]", positive=True)
            b = _number(value[1], f"{where}.dodecagon[1]", positive=True)
            constriction = _number(shape.get("constriction", 0.0), f"{where}.constriction", non_negative=True)
            count = _choice(shape.get("monomers", 1), (1, 2, 4), f"{where}.monomers")
            return shapes.constricted_monomers(a, b, constriction, monomers=count)
        if kind == "rectangle":
            if not isinstance(value, (list, tuple)) or len(value) != 2:
                raise SceneError(f"{where}.rectangle: expected [width, height]")
            return [shapes.rectangle(
                _number(value[0], f"{where}.rectangle[0]", positive=True),
                _number(value[1], f"{where}.rectangle[1]", positive=True),
            )]
        if kind == "regular_polygon":
            if not isinstance(value, (list, tuple)) or len(value) != 2:
                raise SceneError(f"{where}.regular_polygon: expected [sides, circumradius]")
            sides = _integer(value[0], f"{where}.regular_polygon[0]", minimum=3)
            radius = _number(value[1], f"{where}.regular_polygon[1]", positive=True)
            return [shapes.regular_polygon(sides, radius)]
        if kind == "polygon":
            return [_vertices(value, f"{where}.polygon")]
        if not isinstance(value, (list, tuple)) or len(value) == 0:
            raise SceneError(f"{where}.monomers: expected a list of polygons")
        return [_vertices(item, f"{where}.monomers[{index}]") for index, item in enumerate(value)]
    except SceneError:
        raise
    except ValueError as error:
        raise SceneError(f"{where}: {error}") from None


def _make_template(monomers, density, name) -> tuple[BodyTemplate, np.ndarray]:
    try:
        return make_body_template(monomers, density, name=name)
    except ValueError as error:
        raise SceneError(str(error)) from None


def _parse_body(table: dict, index: int, defaults: dict) -> BodySpec:
    where = f"bodies[{index}]"
    _check_keys(table, _BODY_KEYS, where)
    name = table.get("name", f"body{index}")
    if not isinstance(name, str) or not name:
        raise SceneError(f"{where}.name: expected a non-empty string, got {name!r}")
    where = f"body {name!r}"
    if "shape" not in table:
        raise SceneError(f"{where}: missing key 'shape'")
    kind = _choice(table.get("kind", "free"), BODY_KINDS, f"{where}.kind")
    wall = _boolean(table.get("wall", False), f"{where}.wall")
    default_density = defaults["wall_density"] if wall else defaults["density"]
    density = _number(table.get("density", default_density), f"{where}.density", positive=True)
    monomers = _shape_monomers(table["shape"], f"{where}.shape")
    template, centre = _make_template(monomers, density, name)
    position = _vector(table["position"], f"{where}.position") if "position" in table else centre
    direction = np.zeros(2)
    pressure = 0.0
    length_between: tuple[str, ...] = ()
    if kind == "pressure":
        for key in ("pressure", "direction", "length_between"):
            if key not in table:
                raise SceneError(f"{where}: a pressure-controlled body needs key {key!r}")
        pressure = _number(table["pressure"], f"{where}.pressure", non_negative=True)
        direction = _vector(table["direction"], f"{where}.direction")
        norm = float(np.hypot(*direction))
        if norm == 0.0:
            raise SceneError(f"{where}.direction: must not be the zero vector")
        direction = direction / norm
        between = table["length_between"]
        if (
            not isinstance(between, (list, tuple))
            or len(between) != 2
            or not all(isinstance(item, str) for item in between)
        ):
            raise SceneError(f"{where}.length_between: expected two body names")
        length_between = tuple(between)
    else:
        for key in ("pressure", "direction", "length_between"):
            if key in table:
                raise SceneError(f"{where}.{key}: only a body of kind 'pressure' takes it")
    return BodySpec(
        name=name,
        template=template,
        position=position,
        angle=_number(table.get("angle", 0.0), f"{where}.angle"),
        velocity=_vector(table.get("velocity", [0.0, 0.0]), f"{where}.velocity"),
        angular_velocity=_number(table.get("angular_velocity", 0.0), f"{where}.angular_velocity"),
        kind=kind,
        wall=wall,
        pressure=pressure,
        direction=direction,
        length_between=length_between,
    )


def _parse_grid(table: dict, index: int, defaults: dict) -> list[BodySpec]:
    """A block of the paper's particles (eqs. 6–7) on a loose grid, seeded."""
    where = f"particle_grids[{index}]"
    _check_keys(table, _GRID_KEYS, where)
    for key in ("count", "columns", "origin", "spacing"):
        if key not in table:
            raise SceneError(f"{where}: missing key {key!r}")
    prefix = _text(table.get("name", f"grid{index}_"), f"{where}.name")
    count = _integer(table["count"], f"{where}.count", minimum=1)
    columns = _integer(table["columns"], f"{where}.columns", minimum=1)
    origin = _vector(table["origin"], f"{where}.origin")
    spacing = _number(table["spacing"], f"{where}.spacing", positive=True)
    elongation = _number(table.get("elongation", 1.0), f"{where}.elongation", positive=True)
    constriction = _number(table.get("constriction", 0.0), f"{where}.constriction", non_negative=True)
    monomers = _choice(table.get("monomers", 1 if constriction == 0.0 else 4), (1, 2, 4), f"{where}.monomers")
    seed = _integer(table.get("seed", 1), f"{where}.seed", minimum=0)
    base_radius = _number(table.get("base_radius", shapes.BASE_RADIUS), f"{where}.base_radius", positive=True)
    velocity = _vector(table.get("velocity", [0.0, 0.0]), f"{where}.velocity")
    density = _number(table.get("density", defaults["density"]), f"{where}.density", positive=True)
    draws = shapes.paper_random_draws(count, seed)
    axes = shapes.paper_half_axes(draws, elongation, base_radius=base_radius)
    bodies = []
    for number in range(count):
        name = f"{prefix}{number}"
        try:
            polygons = shapes.constricted_monomers(axes.a[number], axes.b[number], constriction, monomers=monomers)
        except ValueError as error:
            raise SceneError(f"{where}: {error}") from None
        template, centre = _make_template(polygons, density, name)
        row, column = divmod(number, columns)
        bodies.append(BodySpec(
            name=name,
            template=template,
            position=origin + spacing * np.array([column, row], dtype=float),
            angle=float(draws.orientation[number]),
            velocity=velocity.copy(),
        ))
    return bodies


def _parse_effects(value: Any) -> frozenset[str]:
    if not isinstance(value, (list, tuple)) or not all(isinstance(item, str) for item in value):
        raise SceneError("effects: expected a list of effect names")
    for item in value:
        _choice(item, EFFECTS, "effects")
    return frozenset(value)


def _check_consistency(scene: Scene) -> None:
    effects, bodies = scene.effects, scene.bodies
    names = [body.name for body in bodies]
    seen = set()
    for name in names:
        if name in seen:
            raise SceneError(f"body name {name!r} is used twice")
        seen.add(name)
    if not bodies:
        raise SceneError("bodies: the scene has no bodies")
    if not any(body.kind == "free" for body in bodies):
        raise SceneError("bodies: the scene has no free body to simulate")
    for effect in ("normal_damping", "friction"):
        if effect in effects and "normal_elastic" not in effects:
            raise SceneError(f"effects: {effect!r} needs 'normal_elastic' (its force scale)")
    unknown = sorted(set(effects) - set(EFFECTS))
    if unknown:
        raise SceneError(f"effects: unknown effect {unknown[0]!r} (known: {', '.join(EFFECTS)})")
    walls = [body.name for body in bodies if body.wall]
    if walls and "walls" not in effects:
        raise SceneError(f"body {walls[0]!r} is a wall but the effect 'walls' is not listed")
    if "walls" in effects and not walls:
        raise SceneError("effects: 'walls' is listed but no body has wall = true")
    servo = [body for body in bodies if body.kind == "pressure"]
    if servo and "pressure_servo" not in effects:
        raise SceneError(
            f"body {servo[0].name!r} is pressure-controlled but the effect 'pressure_servo' is not listed"
        )
    if "pressure_servo" in effects and not servo:
        raise SceneError("effects: 'pressure_servo' is listed but no body has kind = 'pressure'")
    for body in servo:
        for other in body.length_between:
            if other not in seen:
                raise SceneError(f"body {body.name!r}.length_between: no body named {other!r}")


def _parse_scene(data: dict) -> Scene:
    _check_keys(data, _TOP_KEYS, "scene")
    for key in ("name", "description"):
        if key in data:
            _text(data[key], key)
    parameters = _parse_parameters(data.get("parameters", {}))
    defaults = {
        "density": parameters.get("density", Scene.density),
        "wall_density": parameters.get("wall_density", Scene.wall_density),
    }
    if "effects" not in data:
        raise SceneError(f"scene: missing key 'effects' (a list from {', '.join(EFFECTS)})")
    effects = _parse_effects(data["effects"])
    bodies_data = data.get("bodies", [])
    if not isinstance(bodies_data, list):
        raise SceneError("bodies: expected an array of tables [[bodies]]")
    bodies = [_parse_body(table, index, defaults) for index, table in enumerate(bodies_data)]
    grids = data.get("particle_grids", [])
    if not isinstance(grids, list):
        raise SceneError("particle_grids: expected an array of tables [[particle_grids]]")
    for index, table in enumerate(grids):
        bodies.extend(_parse_grid(table, index, defaults))
    output_table = data.get("output", {})
    _check_keys(output_table, _OUTPUT_KEYS, "output")
    output = Output(
        every=_integer(output_table.get("every", Output.every), "output.every", minimum=1),
        checkpoint_every=_integer(
            output_table.get("checkpoint_every", Output.checkpoint_every), "output.checkpoint_every", minimum=0
        ),
        steps=_integer(output_table.get("steps", 0), "output.steps", minimum=0),
        duration=_number(output_table.get("duration", 0.0), "output.duration", non_negative=True),
    )
    if "gravity" in data.get("parameters", {}) and "gravity" not in effects:
        raise SceneError("parameters.gravity is set but the effect 'gravity' is not listed")
    return Scene(bodies=tuple(bodies), effects=effects, output=output, source=_plain(data), **parameters)


def _plain(data):
    """A JSON-compatible deep copy of the scene's source dict."""
    return json.loads(json.dumps(data, default=_json_default))


def scene_parameters_dict(scene: Scene) -> dict:
    """The resolved parameters of a scene (defaults filled in), for reports."""
    return {
        "contact": asdict(scene.contact),
        "integration": asdict(scene.integration),
        "gravity": list(scene.gravity),
        "density": scene.density,
        "wall_density": scene.wall_density,
        "servo_mass_factor": scene.servo_mass_factor,
        "max_overlap_fraction": scene.max_overlap_fraction,
        "effects": sorted(scene.effects),
    }
