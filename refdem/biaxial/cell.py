"""The biaxial cell: its parameters, their schema, the presets and the wall layout
(docs/biaxial.md §1; paper §3, Tab. 1).

A :class:`BiaxialCell` is a frozen record of everything a run's physics depends on; every
stage of :mod:`refdem.biaxial.pipeline` takes it. :class:`CellLayout` names the four walls
(bodies 0–3 of every cell scene) and their thickness.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace

from refdem import paper_defaults, shapes
from refdem.scene import CHARACTERISTIC_LENGTHS, SceneError, _check_keys, _choice, _integer, _number, _overlap_fraction

PREPARATIONS = ("isotropic", "deposited")
"""The preparation protocols (:mod:`refdem.biaxial.preparation`, docs/biaxial.md §3)."""

@dataclass(frozen=True)
class BiaxialCell:
    """Parameters of a biaxial compression run.

    Attributes
    ----------
    particles : int
        Number of particles (paper: 1400).
    elongation : float
        Ellipse aspect ratio epsilon of paper eqs. (6–7) (1.0, 1.4, 1.8).
    constriction : float
        Non-convexity c-X (0, 0.15, 0.20, 0.30), docs/model.md#particle-shapes.
    monomers : int
        1 (solid dodecagon, only with constriction 0), 2 or 4 convex monomers per particle.
    characteristic_length : {"cluster", "monomer"}
    youngs_modulus : float
        [N/m]; paper Tab. 1: 1e7.
    seed : int
        Seed of the particle sizes and orientations.
    lid_speed : float
        [m/s]; paper: 0.01.
    side_pressure : float
        sigma3 [N/m]; paper: 1e4.
    max_strain : float
        Compression stops at this lid strain.
    dt_fraction : float
        Time step as a fraction of T = pi sqrt(m_min/Y).
    output_every : int
        Steps between samples (paper: 1000).
    max_settle_time : float
        Time budget of the preparation [s]: a preparation that has not met every end
        criterion (:mod:`refdem.biaxial.criteria`) by then has failed.
    preparation : {"isotropic", "deposited"}
        The preparation protocol (:mod:`refdem.biaxial.preparation`).
    gear_values : {3, 5}
        Values of the Gear predictor–corrector (paper: 3).
    tangential_damping : float
        Viscous damping of the Cundall–Strack spring (docs/model.md, contact law); 0 leaves
        the spring undamped.
    max_overlap_fraction : float
        The runaway-overlap guard of both phases (the scene option of the same name): the run
        stops when an overlap exceeds this fraction of its smaller monomer. It changes nothing
        until it fires. Wall contacts are the first to reach it, since they are half as stiff
        as contacts between equal particles (l = 4 r against 2 r, docs/model.md#contact-law).
    """

    particles: int = paper_defaults.PARTICLES
    elongation: float = 1.0
    constriction: float = 0.0
    monomers: int = 1
    characteristic_length: str = "cluster"
    youngs_modulus: float = paper_defaults.YOUNGS_MODULUS
    seed: int = 1
    lid_speed: float = paper_defaults.LID_SPEED
    side_pressure: float = paper_defaults.SIDE_PRESSURE
    max_strain: float = 0.1
    dt_fraction: float = 0.05
    output_every: int = paper_defaults.SAMPLE_EVERY
    max_settle_time: float = 3.0
    gravity: float = paper_defaults.GRAVITY
    density: float = paper_defaults.DENSITY
    wall_density: float = paper_defaults.WALL_DENSITY
    friction: float = paper_defaults.FRICTION
    damping: float = paper_defaults.DAMPING
    servo_mass_factor: float = paper_defaults.SERVO_MASS_FACTOR
    preparation: str = "isotropic"
    gear_values: int = 3
    tangential_damping: float = 0.0
    max_overlap_fraction: float = 0.25

    def __post_init__(self):
        check_cell_values(asdict(self))
        _check_monomers(self.constriction, self.monomers, "monomers")

    @property
    def label(self) -> str:
        """Short name, e.g. ``e1.4-c20-m4-cluster``."""
        return (f"e{self.elongation:g}-c{round(100 * self.constriction):d}-m{self.monomers}"
                f"-{self.characteristic_length}-Y{self.youngs_modulus:g}-n{self.particles}-s{self.seed}")


def _fraction_below_one(value, where: str, *, minimum_included: bool) -> float:
    fraction = _number(value, where, non_negative=minimum_included, positive=not minimum_included)
    if fraction >= 1.0:
        raise SceneError(f"{where}: must be below 1, got {fraction!r}")
    return fraction


CELL_SCHEMA = {
    "particles": lambda value, where: _integer(value, where, minimum=4),
    "elongation": lambda value, where: _number(value, where, positive=True),
    "constriction": lambda value, where: _fraction_below_one(value, where, minimum_included=True),
    "monomers": lambda value, where: _choice(value, (1, 2, 4), where),
    "characteristic_length": lambda value, where: _choice(value, CHARACTERISTIC_LENGTHS, where),
    "youngs_modulus": lambda value, where: _number(value, where, positive=True),
    "seed": lambda value, where: _integer(value, where, minimum=0),
    "lid_speed": lambda value, where: _number(value, where, positive=True),
    "side_pressure": lambda value, where: _number(value, where, positive=True),
    "max_strain": lambda value, where: _fraction_below_one(value, where, minimum_included=False),
    "dt_fraction": lambda value, where: _number(value, where, positive=True),
    "output_every": lambda value, where: _integer(value, where, minimum=1),
    "max_settle_time": lambda value, where: _number(value, where, positive=True),
    "gravity": lambda value, where: _number(value, where, non_negative=True),
    "density": lambda value, where: _number(value, where, positive=True),
    "wall_density": lambda value, where: _number(value, where, positive=True),
    "friction": lambda value, where: _number(value, where, non_negative=True),
    "damping": lambda value, where: _number(value, where, non_negative=True),
    "servo_mass_factor": lambda value, where: _number(value, where, positive=True),
    "preparation": lambda value, where: _choice(value, PREPARATIONS, where),
    "gear_values": lambda value, where: _choice(value, (3, 5), where),
    "tangential_damping": lambda value, where: _number(value, where, non_negative=True),
    "max_overlap_fraction": _overlap_fraction,
}
"""BiaxialCell field -> parser ``(value, where) -> value`` raising SceneError that names
``where`` (the scene's parsers: wrong types, NaN and inf, values out of range)."""


def check_cell_values(values: dict, name=lambda key: key) -> None:
    """Raise SceneError at the first value of ``values`` (BiaxialCell fields, any subset) of
    the wrong type or out of range (:data:`CELL_SCHEMA`).

    Parameters
    ----------
    values : dict
        Field name -> value.
    name : callable, optional
        Field name -> the name of the value in the message: the key as it appears in a file
        (``"biaxial_cell.seed"``) or the command-line flag (``"--seed"``). Default: the field.
    """
    for key, value in values.items():
        CELL_SCHEMA[key](value, name(key))


def _check_monomers(constriction: float, monomers: int, where: str) -> None:
    """SceneError naming ``where`` unless the ``monomers`` of a particle with this
    constriction are convex (docs/model.md#particle-shapes)."""
    if monomers == 1 and constriction > 0.0:
        raise SceneError(f"{where}: a constricted particle (constriction {constriction:g}) needs 4 monomers "
                         f"(or 2 up to {shapes.HALVES_CONVEX_LIMIT:.4f}), got 1")
    if monomers == 2 and constriction > shapes.HALVES_CONVEX_LIMIT:
        raise SceneError(f"{where}: two halves are convex only up to constriction "
                         f"{shapes.HALVES_CONVEX_LIMIT:.4f}, got {constriction:g}; use 4 monomers")


def changed_cell(base: "BiaxialCell", changes: dict, name=lambda key: key) -> "BiaxialCell":
    """``base`` with ``changes`` (BiaxialCell fields) applied, every bad value named by ``name``.

    A value that conflicts with one of ``base`` (a constriction with the base's one monomer) is
    named as the change that causes the conflict. Raises SceneError (see
    :func:`check_cell_values`).
    """
    check_cell_values(changes, name)
    if "constriction" in changes or "monomers" in changes:
        _check_monomers(changes.get("constriction", base.constriction), changes.get("monomers", base.monomers),
                        name("monomers" if "monomers" in changes else "constriction"))
    return replace(base, **changes)


CELL_FIELDS = tuple(field.name for field in fields(BiaxialCell))
"""The keys of a ``[biaxial_cell]`` or ``[[runs]]`` table."""

PAPER_CELL = BiaxialCell()
"""The paper's cell (§3, Tab. 1): 1400 particles, lid 0.01 m/s to 10 % strain, a sample every
1000 steps, dt = T/20 with 3-value Gear, prepared by the default protocol. ``refdem run
biaxial --paper`` and every run of the paper campaign start from this one object."""

QUICK_CELL = replace(PAPER_CELL, particles=150, max_strain=0.06, output_every=200, max_settle_time=1.5)
"""The embedded default of ``refdem run biaxial``: 150 dodecagons compressed to 6 % strain, a
few minutes on two cores, otherwise the paper's settings."""


@dataclass(frozen=True)
class CellLayout:
    """The walls of every cell scene: bodies ``floor``, ``lid``, ``left``, ``right`` (0–3),
    the particles from :attr:`first_particle` on, and the walls' thickness [m]."""

    floor: int = 0
    lid: int = 1
    left: int = 2
    right: int = 3
    first_particle: int = 4
    thickness: float = 4.0 * shapes.BASE_RADIUS
    """Far thicker than any overlap, so nothing tunnels through a wall."""

    @property
    def walls(self) -> tuple[int, int, int, int]:
        return (self.floor, self.lid, self.left, self.right)

    def inner_size(self, position) -> tuple[float, float]:
        """Inner width (left to right wall) and height (floor to lid) [m] of the wall centres
        ``position`` (B, 2) or (4, 2)."""
        return (float(position[self.right][0] - position[self.left][0] - self.thickness),
                float(position[self.lid][1] - position[self.floor][1] - self.thickness))


LAYOUT = CellLayout()




def cell_from_table(table: dict, where: str = "biaxial_cell") -> BiaxialCell:
    """A cell from a table of BiaxialCell fields (the ``[biaxial_cell]`` table of a cell file,
    one ``[[runs]]`` table of a sweep), the paper's cell for the keys not given.

    Raises
    ------
    SceneError
        For a table that is not a table, an unknown key, a value of the wrong type, NaN or
        inf, or out of range; the message names the key as ``where.key``.
    """
    _check_keys(table, set(CELL_FIELDS), where)
    return changed_cell(PAPER_CELL, table, lambda key: f"{where}.{key}")
