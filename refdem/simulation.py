"""The step loop: predict, detect contacts, evaluate the listed effects, correct, observe.

One step (docs/model.md#time-integration)::

    Gear predictor (free bodies) and kinematic update (driven bodies)
      → world monomers → contacts (vectorised or plain engine)
      → contact forces (listed terms only) + gravity (if listed)
      → Gear corrector → pressure servo (paper eqs. 4–5, if listed)
      → contact memory, energy ledger, checks (NaN, runaway overlap)

The state is replaced, never mutated, at the end of a step, so an interruption at any moment
leaves the last complete step intact for a checkpoint.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from refdem.detection import Contacts, detect_plain, detect_vectorized
from refdem.forces import ContactResult, contact_forces, contact_powers
from refdem.contact import vector_length
from refdem.contact_memory import ContactMemory, pair_keys
from refdem.kinematics import world_points, world_polygons
from refdem.model import Model, build_model
from refdem.scene import Scene
from refdem.state import Ledger, State

ENGINES = ("vectorized", "plain", "compiled")
"""Engines of :class:`Simulation`, the one list that the command line and the checks offer."""
DEFAULT_ENGINE = "vectorized"
"""The engine of a :class:`Simulation` unless it is given; ``"plain"`` is the readable oracle,
``"compiled"`` the fastest (biaxial runs, sweeps and figures use :func:`preferred_engine`)."""


def preferred_engine() -> str:
    """``"compiled"`` when numba can be imported, else ``"vectorized"`` (said once, on stderr).

    Biaxial runs, sweeps and figures use this engine unless told otherwise.
    """
    global _fallback_reported
    try:
        import numba  # noqa: F401
    except ImportError:
        if not _fallback_reported:
            print("[refdem] numba cannot be imported: using the vectorized engine instead of the compiled one",
                  file=sys.stderr)
            _fallback_reported = True
        return "vectorized"
    return "compiled"


_fallback_reported = False


class SimulationError(RuntimeError):
    """A run that cannot go on (NaN in the state, runaway overlap); names step and bodies."""

    def __init__(self, message: str, step: int):
        super().__init__(message, step)
        self.step = step

    def __str__(self) -> str:
        return self.args[0]


@dataclass(frozen=True)
class Evaluation:
    """Accelerations and bookkeeping of one force evaluation."""

    acceleration: np.ndarray  # (F, 3): ax, ay, angular acceleration of the free bodies
    body_force: np.ndarray  # (B, 2) contact forces
    body_torque: np.ndarray  # (B,)
    memory: ContactMemory | None
    contacts: Contacts | None
    result: ContactResult | None


class Simulation:
    """A running simulation of a :class:`~refdem.scene.Scene`.

    Parameters
    ----------
    scene : Scene
    engine : {"vectorized", "plain", "compiled"}
        The vectorised numpy engine, the readable oracle (same law, independent geometry and
        broad phase), or the compiled engine (numba: the same law, the plain engine's
        overlap algorithm and a cell-list broad phase, the whole step in compiled code).

    Examples
    --------
    >>> simulation = Simulation(Scene.from_toml("examples/two_squares.toml"))  # doctest: +SKIP
    >>> simulation.run(steps=1000)                                               # doctest: +SKIP
    >>> simulation.state.position, simulation.energy()                           # doctest: +SKIP
    """

    def __init__(self, scene: Scene, engine: str = DEFAULT_ENGINE):
        if engine not in ENGINES:
            raise ValueError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
        self.scene = scene
        self.engine = engine
        self.model: Model = build_model(scene)
        self._detect = detect_vectorized if engine == "vectorized" else detect_plain
        self._compiled = None
        if engine == "compiled":
            try:
                from refdem.compiled.engine import CompiledEngine
            except ImportError as error:
                raise ValueError(f"the compiled engine needs numba, which cannot be imported ({error}); "
                                 "install it (pip install numba) or use engine 'vectorized'") from None
            self._compiled = CompiledEngine(self.model)
        self._servo_gap_monomers = {}
        if self.model.servo is not None:
            self._servo_gap_monomers = {
                int(body): np.flatnonzero(self.model.monomer_body == body)
                for body in np.unique(self.model.servo.gap_bodies)
            }
        self.state = self._initial_state()

    # ------------------------------------------------------------------ public interface
    @property
    def time(self) -> float:
        return self.state.time

    @property
    def dt(self) -> float:
        return self.model.dt

    def energy(self) -> dict:
        """The energy terms now [J] (docs/model.md#energy-ledger).

        ``kinetic`` and ``gravitational`` of the free bodies; ``elastic``, the energy stored in
        the current overlaps (:meth:`stored_elastic_energy`: zero without contacts, never
        negative); the losses ``damping`` and ``friction`` and the ``wall_work`` integrated
        over the run; ``law_net_work``, the work the normal law has done on the bodies beyond
        what it stored, ``elastic − ∫(−P_el) dt`` (zero for a conservative force; the paper's
        law, eq. 2, is not one); and ``total`` = kinetic + gravitational + elastic + damping +
        friction − wall_work, which changes by ``law_net_work`` (to integrator accuracy).
        """
        model, state = self.model, self.state
        free = model.free
        kinetic = 0.5 * float(
            np.sum(model.mass[free] * np.sum(state.velocity[free] ** 2, axis=1))
            + np.sum(model.inertia[free] * state.angular_velocity[free] ** 2)
        )
        gravitational = 0.0
        if model.gravity is not None:
            gravitational = -float(np.sum(model.mass[free] * (state.position[free] @ model.gravity)))
        ledger = state.ledger
        stored = self.stored_elastic_energy()
        total = kinetic + gravitational + stored + ledger.damping + ledger.friction - ledger.wall_work
        return {
            "kinetic": kinetic,
            "gravitational": gravitational,
            "elastic": stored,
            "damping": ledger.damping,
            "friction": ledger.friction,
            "wall_work": ledger.wall_work,
            "law_net_work": stored - ledger.elastic,
            "total": total,
        }

    def stored_elastic_energy(self) -> float:
        """Elastic energy of the current overlaps [J] (docs/model.md#energy-ledger, eq. M17).

        Σ Y A² / (2 l L) = Σ F_el A / (2 L) over the contacts, with A the overlap area, l the
        characteristic length and L = |∇A| the chord length; zero without contacts, never
        negative. It is the energy of the spring F_el = (Y L / l) δ, δ = A / L, so it is exact
        where l and L do not change with the overlap; in the paper's law l follows the force
        point, and for face-on squares (l = a − δ) it exceeds the work done against the force
        by the fraction δ / (3a) + O(δ²).
        """
        return float(np.sum(stored_elastic_energies(self.contact_evaluation())))

    def contact_evaluation(self) -> Evaluation:
        """The forces at the current state, without advancing or changing it (for pictures and
        diagnostics): contacts, per-contact forces, body forces and accelerations."""
        state = self.state
        return self._evaluate(state.position, state.angle, state.velocity, state.angular_velocity,
                              state.memory, state.step)

    def step(self) -> None:
        """Advance one time step.

        Raises
        ------
        SimulationError
            When the step fails; the state is then the one before it.
        """
        self.state = self._advance(self.state)

    def advance(self, steps: int) -> None:
        """Advance ``steps`` time steps, with the same result as ``steps`` calls of :meth:`step`.

        The compiled engine takes them in one compiled call (no Python between the steps).

        Raises
        ------
        SimulationError
            When a step fails; the state is then the last good one, the state before the
            failing step (for a diagnostic checkpoint).
        """
        remaining = int(steps)
        while remaining > 0:
            if self._compiled is None or remaining == 1:
                self.step()
                remaining -= 1
                continue
            done, state = self._compiled.advance_steps(self.state, remaining)
            if state is not None:
                self.state = state
                return
            # step done + 1 failed: the steps before it again (they repeat bit for bit), then
            # that step alone, which raises its error with the last good state in place
            self.advance(done)
            self.step()
            remaining -= done + 1

    def run(self, steps: int | None = None, until: float | None = None, callback=None) -> None:
        """Advance ``steps`` steps, or until ``time >= until``.

        ``callback(simulation)`` is called after every step if given (observers, progress);
        without one, the steps are taken by :meth:`advance`. For output files, checkpoints and
        resume use :func:`refdem.runner.run_with_output`.
        """
        if (steps is None) == (until is None):
            raise ValueError("give exactly one of steps= or until=")
        if steps is not None:
            target = self.state.step + int(steps)
        else:
            # the first step whose time reaches until - dt/2 (a step's time is step · dt)
            target, time = self.state.step, self.state.time
            while time < until - 0.5 * self.model.dt:
                target += 1
                time = target * self.model.dt
        if callback is None:
            self.advance(target - self.state.step)
            return
        while self.state.step < target:
            self.step()
            callback(self)

    # ------------------------------------------------------------------ internals
    def _initial_state(self) -> State:
        model, scene = self.model, self.scene
        position = np.array([body.position for body in scene.bodies], dtype=float)
        angle = np.array([body.angle for body in scene.bodies], dtype=float)
        velocity = np.array([body.velocity for body in scene.bodies], dtype=float)
        angular_velocity = np.array([body.angular_velocity for body in scene.bodies], dtype=float)
        servo_count = 0 if model.servo is None else len(model.servo.body)
        evaluation = self._evaluate(
            position, angle, velocity, angular_velocity, ContactMemory.empty() if self.model.terms.memory else None, step=0
        )
        free = model.free
        coordinates = np.column_stack([position[free], angle[free]])
        rates = np.column_stack([velocity[free], angular_velocity[free]])
        nordsieck = model.integrator.initial_nordsieck(coordinates, rates, evaluation.acceleration)
        return State(
            step=0,
            time=0.0,
            position=position,
            angle=angle,
            velocity=velocity,
            angular_velocity=angular_velocity,
            nordsieck=nordsieck,
            memory=ContactMemory.empty() if self.model.terms.memory else None,
            ledger=Ledger(previous_power=self._powers(evaluation, position, velocity, angular_velocity)),
            servo_speed=np.zeros(servo_count),
            body_force=evaluation.body_force,
            contact_count=0 if evaluation.contacts is None else evaluation.contacts.count,
            body_contact_count=self._body_contact_count(evaluation.contacts),
        )

    def _advance(self, state: State) -> State:
        if self._compiled is not None:
            return self._advance_compiled(state)
        model = self.model
        integrator = model.integrator
        dt = model.dt
        free, driven = model.free, model.driven
        predicted = integrator.predict(state.nordsieck)
        predicted_coordinates = integrator.position(predicted)
        predicted_rates = integrator.velocity(predicted)

        position = state.position.copy()
        angle = state.angle.copy()
        velocity = state.velocity.copy()
        angular_velocity = state.angular_velocity.copy()
        position[free] = predicted_coordinates[:, :2]
        angle[free] = predicted_coordinates[:, 2]
        velocity[free] = predicted_rates[:, :2]
        angular_velocity[free] = predicted_rates[:, 2]
        if len(driven):
            position[driven] += velocity[driven] * dt
            angle[driven] += angular_velocity[driven] * dt
        servo = model.servo
        if servo is not None:
            velocity[servo.body] = state.servo_speed[:, None] * servo.direction

        step = state.step + 1
        evaluation = self._evaluate(position, angle, velocity, angular_velocity, state.memory, step)
        corrected = integrator.correct(predicted, evaluation.acceleration)
        coordinates = integrator.position(corrected)
        rates = integrator.velocity(corrected)
        position[free] = coordinates[:, :2]
        angle[free] = coordinates[:, 2]
        velocity[free] = rates[:, :2]
        angular_velocity[free] = rates[:, 2]

        # powers with the corrected free-body velocities and the walls' velocities of this step
        ledger = state.ledger.advanced(self._powers(evaluation, position, velocity, angular_velocity), dt)
        servo_speed = state.servo_speed
        if servo is not None:
            servo_speed = self._servo_speed(position, angle, evaluation.body_force)
            position[servo.body] += (servo_speed * dt)[:, None] * servo.direction
            velocity[servo.body] = servo_speed[:, None] * servo.direction

        new_state = State(
            step=step,
            time=step * dt,
            position=position,
            angle=angle,
            velocity=velocity,
            angular_velocity=angular_velocity,
            nordsieck=corrected,
            memory=evaluation.memory,
            ledger=ledger,
            servo_speed=servo_speed,
            body_force=evaluation.body_force,
            contact_count=0 if evaluation.contacts is None else evaluation.contacts.count,
            body_contact_count=self._body_contact_count(evaluation.contacts),
        )
        self._check_finite(new_state)
        return new_state

    def _advance_compiled(self, state: State) -> State:
        """The same step by the compiled engine (:mod:`refdem.compiled.step`)."""
        from refdem.compiled.step import STATUS_NOT_FINITE, STATUS_RUNAWAY_OVERLAP

        status, new_state, (ratio, first, second) = self._compiled.advance(state)
        if status == STATUS_RUNAWAY_OVERLAP:
            raise self._runaway_overlap(first, second, ratio, new_state.step)
        if status == STATUS_NOT_FINITE:  # the compiled step checked every pose and velocity
            self._check_finite(new_state)
        return new_state

    def _servo_speed(self, position, angle, body_force) -> np.ndarray:
        """Paper eqs. (4–5): ``dx = dt²/M (p l_y + ΣF)`` along each wall's inward direction.

        ``ΣF`` is the contact force of the particles on the wall projected on the inward
        direction (negative while the particles push the wall out); ``l_y`` the current gap
        between the two named bodies measured perpendicular to that direction. Returns
        ``dx/dt`` (S,).
        """
        servo, dt = self.model.servo, self.model.dt
        gap_direction = np.stack([-servo.direction[:, 1], servo.direction[:, 0]], axis=-1)
        extents = self._extent_along(gap_direction, servo.gap_bodies, position, angle)
        low_first = extents[:, 0, 0] < extents[:, 1, 0]
        gap = np.where(low_first, extents[:, 1, 0] - extents[:, 0, 1], extents[:, 0, 0] - extents[:, 1, 1])
        push = servo.pressure * np.maximum(gap, 0.0)
        load = np.einsum("ij,ij->i", body_force[servo.body], servo.direction)
        return dt / servo.mass * (push + load)

    def _extent_along(self, axis, bodies, position, angle) -> np.ndarray:
        """(S, 2, 2): min and max projection on ``axis[s]`` of the vertices of ``bodies[s, k]``."""
        model = self.model
        extents = np.zeros((len(bodies), 2, 2))
        for row, pair in enumerate(bodies):
            for column, body in enumerate(pair):
                monomers = self._servo_gap_monomers[int(body)]
                vertices = world_polygons(
                    model.body_frame.take(monomers), np.zeros(len(monomers), dtype=np.int64),
                    position[[body]], angle[[body]],
                )
                projection = vertices.x * axis[row, 0] + vertices.y * axis[row, 1]
                extents[row, column] = projection.min(), projection.max()
        return extents

    def _evaluate(self, position, angle, velocity, angular_velocity, memory, step) -> Evaluation:
        """Forces, accelerations, powers and memory at the given (predicted) state."""
        model = self.model
        self._check_finite_arrays(step, position, angle, velocity, angular_velocity)
        free = model.free
        body_force = np.zeros((model.body_count, 2))
        body_torque = np.zeros(model.body_count)
        contacts = result = new_memory = None
        if self._compiled is not None:
            body_force, body_torque, contacts, result, new_memory = self._compiled.evaluate(
                position, angle, velocity, angular_velocity, memory
            )
            if contacts is not None:
                self._check_overlap_depth(contacts, step)
        elif model.terms.contacts:
            world = world_polygons(model.body_frame, model.monomer_body, position, angle)
            world_centroid = world_points(model.monomer_centroid, model.monomer_body, position, angle)
            contacts = self._detect(
                world, world_centroid, model.monomer_body, model.is_free,
                self.scene.contact.force_point == "chord_midpoint",
            )
            self._check_overlap_depth(contacts, step)
            keys = pair_keys(contacts.first, contacts.second, model.monomer_count)
            spring = previous_area = None
            if memory is not None:
                spring, previous_area = memory.recall(keys)
            result = contact_forces(
                model, contacts, (position, velocity, angular_velocity), world_centroid, spring, previous_area
            )
            body_force, body_torque = result.body_force, result.body_torque
            if memory is not None:
                new_memory = ContactMemory.remember(
                    keys, result.spring if result.spring is not None else np.zeros(contacts.count), contacts.area
                )
        acceleration = np.column_stack([
            body_force[free] / model.mass[free, None], body_torque[free] / model.inertia[free]
        ])
        if model.gravity is not None:
            acceleration[:, :2] += model.gravity
        return Evaluation(acceleration, body_force, body_torque, new_memory, contacts, result)

    def _powers(self, evaluation: Evaluation, position, velocity, angular_velocity) -> np.ndarray:
        """(4,) powers [W] of the elastic, damping and friction terms on all pairs and of the
        contact forces on the non-free bodies, with the step's final velocities."""
        power = np.zeros(4)
        if evaluation.result is None:
            return power
        model = self.model
        contacts = evaluation.contacts
        power[:3] = contact_powers(
            evaluation.result,
            model.monomer_body[contacts.first],
            model.monomer_body[contacts.second],
            (position, velocity, angular_velocity),
        )
        kinematic = ~model.is_free
        power[3] = float(
            np.sum(evaluation.body_force[kinematic] * velocity[kinematic])
            + np.sum(evaluation.body_torque[kinematic] * angular_velocity[kinematic])
        )
        return power

    def _check_overlap_depth(self, contacts: Contacts, step: int) -> None:
        """Stop on a runaway overlap: area above ``max_overlap_fraction`` of the smaller monomer."""
        if contacts.count == 0:
            return
        model = self.model
        ratios = contacts.area / np.minimum(model.monomer_area[contacts.first], model.monomer_area[contacts.second])
        worst = int(np.argmax(ratios))
        if ratios[worst] > self.scene.max_overlap_fraction:
            raise self._runaway_overlap(contacts.first[worst], contacts.second[worst], ratios[worst], step)

    def _runaway_overlap(self, first: int, second: int, ratio: float, step: int) -> "SimulationError":
        """The error for an overlap of monomers ``first`` and ``second`` above the limit."""
        model = self.model
        names = [model.names[model.monomer_body[monomer]] for monomer in (first, second)]
        return SimulationError(
            f"step {step}: runaway overlap between bodies {names[0]!r} and {names[1]!r}: "
            f"overlap area {ratio:.3g} of the smaller monomer exceeds max_overlap_fraction = "
            f"{self.scene.max_overlap_fraction} (time step too large, bodies set up overlapping, or a load "
            f"larger than a contact of this Young's modulus can carry: the overlap model holds only while "
            f"overlaps stay small)",
            step,
        )

    def _body_contact_count(self, contacts: Contacts | None) -> int:
        """Distinct pairs of free bodies touching (a cluster pair counts once)."""
        if contacts is None or contacts.count == 0:
            return 0
        body_p = self.model.monomer_body[contacts.first]
        body_q = self.model.monomer_body[contacts.second]
        both_free = self.model.is_free[body_p] & self.model.is_free[body_q]
        return len(np.unique(pair_keys(body_p[both_free], body_q[both_free], self.model.body_count)))

    def _check_finite(self, state: State) -> None:
        self._check_finite_arrays(state.step, state.position, state.angle, state.velocity, state.angular_velocity)

    def _check_finite_arrays(self, step, position, angle, velocity, angular_velocity) -> None:
        """SimulationError naming the step and the bodies whose pose or velocity is not finite."""
        bad = ~(
            np.isfinite(position).all(axis=1)
            & np.isfinite(velocity).all(axis=1)
            & np.isfinite(angle)
            & np.isfinite(angular_velocity)
        )
        if bad.any():
            names = [self.model.names[index] for index in np.flatnonzero(bad)[:5]]
            raise SimulationError(
                f"step {step}: non-finite position or velocity of bodies {', '.join(map(repr, names))}",
                step,
            )


def stored_elastic_energies(evaluation: Evaluation) -> np.ndarray:
    """F_el A / (2 L) of every contact of ``evaluation`` [J], shape (C,) (eq. M17; zero where
    the chord length L is zero, an empty array without contacts)."""
    contacts = evaluation.contacts
    if contacts is None or contacts.count == 0:
        return np.zeros(0)
    chord = vector_length(contacts.area_gradient[:, 0], contacts.area_gradient[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(chord > 0.0, evaluation.result.elastic * contacts.area / (2.0 * chord), 0.0)


def simulate(scene: Scene, steps: int, engine: str = DEFAULT_ENGINE) -> Simulation:
    """Build a simulation of ``scene`` and run it ``steps`` steps (convenience for tests)."""
    simulation = Simulation(scene, engine=engine)
    simulation.run(steps=steps)
    return simulation
