"""The dynamic state of a simulation, as arrays; everything a checkpoint must hold."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from refdem.contact_memory import ContactMemory


@dataclass(frozen=True)
class Ledger:
    """Integrated energy terms [J] (docs/model.md#energy-ledger).

    Attributes
    ----------
    elastic : float
        Work done against the elastic forces, ``-∫ P_el dt`` (trapezoidal rule). Not the energy
        stored in the overlaps (:meth:`refdem.simulation.Simulation.stored_elastic_energy`):
        the paper's law is not a potential force, and the difference is the law's net work
        (docs/model.md#energy-ledger).
    damping : float
        Energy dissipated by the normal damping, ``-∫ P_diss dt`` (≥ 0 for the exact area rate
        and the chord-midpoint force point).
    friction : float
        Energy taken by friction, ``-∫ P_t dt`` (dissipated plus what the Cundall–Strack
        springs hold at the moment).
    wall_work : float
        Work done by fixed, driven and servo walls on the rest of the system.
    previous_power : ndarray, shape (4,)
        The four powers at the last force evaluation, for the trapezoidal rule.
    """

    elastic: float = 0.0
    damping: float = 0.0
    friction: float = 0.0
    wall_work: float = 0.0
    previous_power: np.ndarray = None

    def advanced(self, power: np.ndarray, dt: float) -> "Ledger":
        """The ledger after one step whose end-of-step powers are ``power`` (trapezoidal rule).

        ``power`` = (elastic, damping, friction, power of contact forces on walls) [W].
        """
        increment = 0.5 * (self.previous_power + power) * dt
        return Ledger(
            elastic=self.elastic - increment[0],
            damping=self.damping - increment[1],
            friction=self.friction - increment[2],
            wall_work=self.wall_work - increment[3],
            previous_power=np.array(power, dtype=float),
        )


@dataclass(frozen=True)
class State:
    """Positions, velocities and memories of B bodies at one step.

    Attributes
    ----------
    step : int
    time : float
        [s]
    position : ndarray, shape (B, 2)
        Centres of mass [m].
    angle : ndarray, shape (B,)
        [rad], counter-clockwise.
    velocity : ndarray, shape (B, 2)
        [m/s]
    angular_velocity : ndarray, shape (B,)
        [rad/s]
    nordsieck : ndarray, shape (values, F, 3)
        Scaled Nordsieck vectors of the F free bodies for (x, y, angle).
    memory : ContactMemory or None
        Springs and previous areas of the current contacts (None if the scene needs none).
    ledger : Ledger
    servo_speed : ndarray, shape (S,)
        Speed of each servo wall along its inward direction in the last step [m/s].
    body_force : ndarray, shape (B, 2)
        Contact force on each body at the last evaluation [N] (for walls: what they measure).
    contact_count : int
        Monomer contacts at the last evaluation.
    body_contact_count : int
        Distinct pairs of free bodies in contact at the last evaluation.
    """

    step: int
    time: float
    position: np.ndarray
    angle: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    nordsieck: np.ndarray
    memory: ContactMemory | None
    ledger: Ledger
    servo_speed: np.ndarray
    body_force: np.ndarray
    contact_count: int
    body_contact_count: int

    def to_arrays(self) -> dict:
        """Flat dict of arrays for ``numpy.savez`` (exact round trip with :meth:`from_arrays`)."""
        arrays = {}
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name == "memory":
                if value is not None:
                    arrays.update(memory_keys=value.keys, memory_spring=value.spring, memory_area=value.area)
            elif item.name == "ledger":
                arrays.update(
                    ledger_terms=np.array([value.elastic, value.damping, value.friction, value.wall_work]),
                    ledger_previous_power=value.previous_power,
                )
            else:
                arrays[item.name] = np.asarray(value)
        return arrays

    @classmethod
    def from_arrays(cls, arrays) -> "State":
        """Inverse of :meth:`to_arrays`."""
        memory = None
        if "memory_keys" in arrays:
            memory = ContactMemory(
                np.array(arrays["memory_keys"]), np.array(arrays["memory_spring"]), np.array(arrays["memory_area"])
            )
        terms = np.array(arrays["ledger_terms"])
        ledger = Ledger(*terms.tolist(), previous_power=np.array(arrays["ledger_previous_power"]))
        return cls(
            step=int(arrays["step"]),
            time=float(arrays["time"]),
            position=np.array(arrays["position"]),
            angle=np.array(arrays["angle"]),
            velocity=np.array(arrays["velocity"]),
            angular_velocity=np.array(arrays["angular_velocity"]),
            nordsieck=np.array(arrays["nordsieck"]),
            memory=memory,
            ledger=ledger,
            servo_speed=np.array(arrays["servo_speed"]),
            body_force=np.array(arrays["body_force"]),
            contact_count=int(arrays["contact_count"]),
            body_contact_count=int(arrays["body_contact_count"]),
        )
