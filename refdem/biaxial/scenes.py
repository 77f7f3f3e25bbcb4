"""The scene of one stage of a biaxial run (docs/biaxial.md §2–4).

Every stage has the same bodies in the same order: the four walls of
:data:`refdem.biaxial.cell.LAYOUT`, then the particles of :func:`~refdem.biaxial.generation.generate`.
Stages differ only in what :class:`StageSetting` names: whether gravity acts, whether the
cell's friction is on, and how the lid and the side walls move (the floor is always fixed).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from refdem.biaxial.cell import LAYOUT, BiaxialCell
from refdem.biaxial.generation import generate
from refdem.bodies import make_body_template
from refdem import shapes
from refdem.scene import BodySpec, ContactLaw, Integration, Output, Scene

@dataclass(frozen=True)
class StageSetting:
    """What distinguishes one stage's scene from another's.

    Attributes
    ----------
    name : str
        Folder of the stage's output, e.g. ``"preparation/approach"`` or ``"compression"``.
    gravity : bool
        Gravity acts (effect ``gravity``).
    friction : bool
        The cell's Coulomb coefficient μ; False: μ = 0.
    lid, sides : {"fixed", "driven", "pressure"}
        How the lid and the two side walls move: not at all, at the velocity of the state (set
        by the stage's wall control), or by the pressure servo with σ3 (paper eqs. 4–5).
    output_every : int
        Steps between two CSV rows (and between two decisions of a stage's wall control).
    """

    name: str
    gravity: bool
    friction: bool
    lid: str
    sides: str
    output_every: int


def _wall(name, width, height, centre, density, kind, **servo):
    template, _ = make_body_template([shapes.rectangle(width, height)], density, name=name)
    return BodySpec(name=name, template=template, position=np.array(centre, dtype=float), kind=kind, wall=True, **servo)


def cell_scene(cell: BiaxialCell, setting: StageSetting, particle_state: dict, wall_position: np.ndarray,
               wall_length: float) -> Scene:
    """The scene of the stage ``setting`` of ``cell``.

    Parameters
    ----------
    particle_state : dict
        ``position`` (N, 2), ``angle`` (N,), ``velocity`` (N, 2), ``angular_velocity`` (N,).
    wall_position : ndarray, shape (4, 2)
        Wall centres in the order of :data:`~refdem.biaxial.cell.LAYOUT` (floor, lid, left, right).
    wall_length : float
        Length of every wall [m]: long enough that the walls still close the corners after
        they have moved.
    """
    thickness, pressure = LAYOUT.thickness, cell.side_pressure
    lid_servo = {"pressure": pressure, "direction": np.array([0.0, -1.0]), "length_between": ("left", "right")}
    side_servo = {"pressure": pressure, "length_between": ("floor", "lid")}

    def servo(kind, options):
        return options if kind == "pressure" else {}

    walls = [
        _wall("floor", wall_length, thickness, wall_position[LAYOUT.floor], cell.wall_density, "fixed"),
        _wall("lid", wall_length, thickness, wall_position[LAYOUT.lid], cell.wall_density, setting.lid,
              **servo(setting.lid, lid_servo)),
        _wall("left", thickness, wall_length, wall_position[LAYOUT.left], cell.wall_density, setting.sides,
              **servo(setting.sides, {**side_servo, "direction": np.array([1.0, 0.0])})),
        _wall("right", thickness, wall_length, wall_position[LAYOUT.right], cell.wall_density, setting.sides,
              **servo(setting.sides, {**side_servo, "direction": np.array([-1.0, 0.0])})),
    ]
    particles = [
        BodySpec(name=f"p{index}", template=template, position=np.array(particle_state["position"][index]),
                 angle=float(particle_state["angle"][index]), velocity=np.array(particle_state["velocity"][index]),
                 angular_velocity=float(particle_state["angular_velocity"][index]))
        for index, template in enumerate(generate(cell).templates)
    ]
    effects = {"normal_elastic", "normal_damping", "friction", "walls"}
    if setting.gravity:
        effects.add("gravity")
    if "pressure" in (setting.lid, setting.sides):
        effects.add("pressure_servo")
    return Scene(
        bodies=tuple(walls + particles),
        effects=frozenset(effects),
        contact=ContactLaw(youngs_modulus=cell.youngs_modulus, damping=cell.damping,
                           friction=cell.friction if setting.friction else 0.0,
                           tangential_damping=cell.tangential_damping,
                           characteristic_length=cell.characteristic_length),
        integration=Integration(dt_fraction=cell.dt_fraction, gear_values=cell.gear_values),
        output=Output(every=setting.output_every),
        gravity=(0.0, -cell.gravity) if setting.gravity else (0.0, 0.0),
        density=cell.density,
        wall_density=cell.wall_density,
        servo_mass_factor=cell.servo_mass_factor,
        max_overlap_fraction=cell.max_overlap_fraction,
        source={"biaxial_cell": asdict(cell), "stage": asdict(setting)},
    )
