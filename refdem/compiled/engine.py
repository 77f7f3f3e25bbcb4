"""The compiled engine's Python side: model arrays packed once, the state in and out.

:class:`CompiledEngine` turns a :class:`~refdem.model.Model` into the flat arrays and switches
of :mod:`refdem.compiled.step` when a simulation is built, and converts between the
:class:`~refdem.state.State` the rest of the program uses and the compiled step's arrays. The
first engine built in a process loads (or, on a fresh machine, compiles and caches) the
machine code and says so in one line.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numba
import numpy as np

from refdem.compiled import step as compiled_step
from refdem.compiled.overlap import HINT_FIELDS
from refdem.contact_memory import ContactMemory
from refdem.detection import Contacts
from refdem.forces import ContactResult
from refdem.integrate import pascal_matrix
from refdem.state import Ledger, State

_machine_code = {"ready": False, "seconds": 0.0}
#: The compiled functions that take steps (one, or many in one call).
_STEP_FUNCTIONS = (compiled_step.advance, compiled_step.advance_steps)


def _machine_code_cached() -> bool:
    """Whether the steps' machine code is in numba's on-disk cache (their index files exist)."""
    try:
        return all(Path(function._cache._cache_file._index_path).is_file() for function in _STEP_FUNCTIONS)
    except AttributeError:
        return False


def _timed_first_call(function, *arguments):
    """``function(*arguments)``; until the first step of a process is done, the calls (which
    load or compile the machine code) are timed: a compilation is announced before it
    starts, and the total is said in one line after the first step."""
    if _machine_code["ready"]:
        return function(*arguments)
    if _machine_code["seconds"] == 0.0 and not _machine_code_cached():
        print("[refdem] compiled engine: compiling machine code (first use on this machine; "
              "one to three minutes on two cores, cached for later runs)...", file=sys.stderr)
    started = time.perf_counter()
    result = function(*arguments)
    _machine_code["seconds"] += time.perf_counter() - started
    if function in _STEP_FUNCTIONS:
        _machine_code["ready"] = True
        compiled = any(any(dispatcher.stats.cache_misses.values())
                       for dispatcher in (*_STEP_FUNCTIONS, compiled_step.evaluate))
        how = "compiled and cached for later runs" if compiled else "loaded from the on-disk cache"
        print(f"[refdem] compiled engine: machine code {how} in {_machine_code['seconds']:.1f} s", file=sys.stderr)
    return result


def set_threads(count: int) -> None:
    """Threads that share the overlaps of one step (at most the machine's cores).

    The pairs are split into fixed chunks, so results do not depend on ``count``; a sweep
    running several simulations side by side gives each ``cores // workers``.
    """
    numba.set_num_threads(max(1, min(int(count), numba.config.NUMBA_NUM_THREADS)))


class CompiledEngine:
    """Steps and force evaluations of one model by compiled code.

    Parameters
    ----------
    model : refdem.model.Model
        Its ``terms`` say which contact terms run and whether a contact memory is kept.
    """

    def __init__(self, model):
        scene = model.scene
        law = scene.contact
        terms = model.terms
        self.model = model
        self.needs_memory = terms.memory
        self.switches = compiled_step.Switches(
            contacts=bool(terms.contacts),
            normal_damping=terms.damping is not None,
            friction=terms.friction is not None,
            exact_area_rate=law.area_rate == "exact",
            chord_midpoint=law.force_point == "chord_midpoint",
            monomer_length=law.characteristic_length == "monomer",
            memory=bool(terms.memory),
            gravity=model.gravity is not None,
            pressure_servo=model.servo is not None,
            threaded=False,
        )
        gravity = model.gravity if model.gravity is not None else np.zeros(2)
        servo = model.servo
        self.parameters = compiled_step.Parameters(
            youngs_modulus=float(law.youngs_modulus), damping=float(law.damping), friction=float(law.friction),
            tangential_stiffness=float(law.effective_tangential_stiffness),
            tangential_damping=float(law.tangential_damping), dt=float(model.dt),
            damping_cap=np.nan if law.damping_cap is None else float(law.damping_cap),
            gravity_x=float(gravity[0]), gravity_y=float(gravity[1]),
            servo_mass=float(servo.mass) if servo is not None else 1.0,
            max_overlap_fraction=float(scene.max_overlap_fraction),
        )
        frame = model.body_frame
        integers = lambda values: np.ascontiguousarray(values, dtype=np.int64)  # noqa: E731
        floats = lambda values: np.ascontiguousarray(values, dtype=np.float64)  # noqa: E731
        self._geometry = (
            floats(frame.x.T), floats(frame.y.T), integers(frame.count), integers(model.monomer_body),
            floats(model.monomer_centroid), floats(model.monomer_area),
        )
        body_monomers = np.bincount(model.monomer_body, minlength=model.body_count)
        self._monomer_offsets = integers(np.concatenate(([0], np.cumsum(body_monomers))))
        self._bodies = (
            floats(model.mass), floats(model.inertia), np.ascontiguousarray(model.is_free, dtype=np.bool_),
            np.ascontiguousarray(model.is_wall, dtype=np.bool_), integers(model.free), integers(model.driven),
        )
        integrator = model.integrator
        self._gear = (floats(pascal_matrix(integrator.values)), floats(integrator.coefficients))
        if servo is not None:
            self._servo = (integers(servo.body), floats(servo.pressure), floats(servo.direction),
                           integers(servo.gap_bodies))
        else:
            self._servo = (np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2), dtype=np.int64))
        self._empty_memory = (np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0))
        # the broad phase's neighbour list with the overlap kernel's hints: a cache that only
        # saves work (the candidate pairs and every overlap are the same with or without it),
        # so it is not part of the state
        self._neighbour_list = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 2)),
                                np.zeros((0, 2)), np.zeros((0, HINT_FIELDS), dtype=np.int64))

    def _current_switches(self) -> compiled_step.Switches:
        """The switches, with ``threaded`` as ``numba.set_num_threads`` left it."""
        threaded = numba.get_num_threads() > 1
        if threaded != self.switches.threaded:
            self.switches = self.switches._replace(threaded=threaded)
        return self.switches

    def _memory_arrays(self, memory):
        if memory is None:
            return self._empty_memory
        return (np.ascontiguousarray(memory.keys, dtype=np.int64), np.ascontiguousarray(memory.spring, dtype=np.float64),
                np.ascontiguousarray(memory.area, dtype=np.float64))

    def evaluate(self, position, angle, velocity, angular_velocity, memory):
        """Forces at a state, as the other engines' ``Contacts`` and ``ContactResult``.

        Returns
        -------
        body_force : ndarray, shape (B, 2); body_torque : ndarray, shape (B,)
        contacts : Contacts or None
        result : ContactResult or None
            None when the scene lists no contact effect.
        memory : ContactMemory or None
            The memory after this evaluation (None when the scene keeps none).
        """
        mass, inertia, is_free, is_wall, free, driven = self._bodies
        (body_force, body_torque, first, second, overlap, point, elastic, damping, tangential, spring,
         _, _, self._neighbour_list) = _timed_first_call(
            compiled_step.evaluate, np.ascontiguousarray(position, dtype=np.float64), np.ascontiguousarray(angle, dtype=np.float64),
            np.ascontiguousarray(velocity, dtype=np.float64), np.ascontiguousarray(angular_velocity, dtype=np.float64),
            *self._memory_arrays(memory), self._neighbour_list, *self._geometry, mass, is_free, is_wall,
            self.parameters, self._current_switches(),
        )
        if not self.switches.contacts:
            return body_force, body_torque, None, None, None
        normal = overlap[:, 3:5].copy()
        contacts = Contacts(
            first=first, second=second, area=overlap[:, 0].copy(), centroid=overlap[:, 1:3].copy(), normal=normal,
            area_gradient=overlap[:, 5:7].copy(), area_rate_moment=overlap[:, 7].copy(),
            chord_midpoint=overlap[:, 8:10].copy() if self.switches.chord_midpoint else None,
        )
        forces = (elastic + damping)[:, None] * normal + tangential[:, None] * np.column_stack([-normal[:, 1], normal[:, 0]])
        result = ContactResult(
            body_force=body_force, body_torque=body_torque, force=forces, point=point, normal=normal,
            tangent=np.column_stack([-normal[:, 1], normal[:, 0]]), elastic=elastic, damping=damping,
            tangential_force=tangential, spring=spring if self.switches.friction else None,
        )
        new_memory = None
        if self.needs_memory:
            new_memory = ContactMemory.remember(first * self.model.monomer_count + second, spring, contacts.area)
        return body_force, body_torque, contacts, result, new_memory

    def _step_arguments(self, state: State) -> tuple:
        """The arguments of :func:`refdem.compiled.step.advance` at ``state``."""
        return (state.position, state.angle, state.velocity, state.angular_velocity, state.nordsieck,
                *self._memory_arrays(state.memory), self._neighbour_list, state.servo_speed, *self._geometry,
                self._monomer_offsets, *self._bodies, *self._gear, *self._servo, self.parameters,
                self._current_switches())

    def _state_after(self, state: State, steps: int, outputs: tuple, ledger: Ledger) -> State:
        """The :class:`State` ``steps`` steps after ``state`` from the outputs of its last step."""
        (_, position, angle, velocity, angular_velocity, nordsieck, keys, spring, area, servo_speed,
         body_force, contact_count, body_contact_count, *_) = outputs
        step = state.step + steps
        return State(
            step=step,
            time=step * self.model.dt,
            position=position,
            angle=angle,
            velocity=velocity,
            angular_velocity=angular_velocity,
            nordsieck=nordsieck,
            memory=ContactMemory(keys, spring, area) if self.needs_memory else None,
            ledger=ledger,
            servo_speed=servo_speed,
            body_force=body_force,
            contact_count=int(contact_count),
            body_contact_count=int(body_contact_count),
        )

    def advance(self, state: State):
        """The state one step later, and what went wrong if anything.

        Returns
        -------
        status : int
            ``STATUS_OK``, ``STATUS_NOT_FINITE`` or ``STATUS_RUNAWAY_OVERLAP``.
        state : State
            The new state (when the status is not OK: the arrays where the step stopped, for
            the error message).
        worst : tuple
            (ratio, first monomer, second monomer) of the deepest overlap.
        """
        outputs = _timed_first_call(compiled_step.advance, *self._step_arguments(state))
        status, *_, power, worst_ratio, worst_first, worst_second, self._neighbour_list = outputs
        new_state = self._state_after(state, 1, outputs, state.ledger.advanced(power, self.model.dt))
        return int(status), new_state, (float(worst_ratio), int(worst_first), int(worst_second))

    def advance_steps(self, state: State, count: int):
        """Up to ``count`` steps in one compiled call (:func:`refdem.compiled.step.advance_steps`),
        the same bits as ``count`` calls of :meth:`advance`; it stops at the first step that fails.

        Returns
        -------
        done : int
            Steps completed (``count`` unless one failed).
        state : State or None
            The state after them (None when a step failed: :meth:`advance` from the last good
            state gives the failing step's arrays and error).
        """
        ledger = state.ledger
        recorded = np.array([ledger.elastic, ledger.damping, ledger.friction, ledger.wall_work,
                             *ledger.previous_power], dtype=np.float64)
        done, outputs, summed = _timed_first_call(compiled_step.advance_steps, int(count), recorded,
                                                  *self._step_arguments(state))
        self._neighbour_list = outputs[17]
        if done < count:
            return int(done), None
        new_ledger = Ledger(*summed[:4].tolist(), previous_power=summed[4:].copy())
        return int(done), self._state_after(state, int(done), outputs, new_ledger)
