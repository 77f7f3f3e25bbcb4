"""One step of the 1400-dodecagon benchmark packing in pymunk (Chipmunk2D, C), beside refdem.

pymunk is a rigid-body engine with impulse contacts, not an overlap-area DEM: the figure is
a reference for what a compiled 2-D polygon engine costs per step on this machine, not a
comparison of physics. It builds the bodies of :func:`test_engine_step.packed_scene`
(the same dodecagons, positions, orientations, masses and moments of inertia, the same four
walls, gravity and μ = 0.6) and times ``Space.step(dt)`` at the scene's dt, then one refdem
step of the same scene with the compiled and the vectorised engine, alternated round by round.

pymunk is not a dependency of refdem: ``pip install pymunk``, then

    python benchmarks/compare_pymunk.py [N]
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

# this checkout's refdem (an installed copy may be older), and the benchmarks' helpers
sys.path[:0] = [str(Path(__file__).resolve().parent.parent), str(Path(__file__).resolve().parent)]

import numpy as np  # noqa: E402

import gates  # noqa: E402
from test_engine_step import check_packing, packed_scene  # noqa: E402
from refdem.simulation import Simulation  # noqa: E402

ROUNDS = 7
STEPS_PER_ROUND = 20


def pymunk_space(simulation: Simulation):
    """A pymunk space holding the bodies of ``simulation`` at its current state.

    Returns
    -------
    pymunk.Space
    """
    import pymunk

    model = simulation.model
    state = simulation.state
    friction = model.scene.contact.friction
    space = pymunk.Space()
    space.gravity = tuple(model.gravity) if model.gravity is not None else (0.0, 0.0)
    frame = model.body_frame
    for body_index in range(model.body_count):
        monomers = np.flatnonzero(model.monomer_body == body_index)
        if model.is_free[body_index]:
            body = pymunk.Body(float(model.mass[body_index]), float(model.inertia[body_index]))
        else:
            body = pymunk.Body(body_type=pymunk.Body.STATIC)
        body.position = tuple(state.position[body_index])
        body.angle = float(state.angle[body_index])
        space.add(body)
        for monomer in monomers:
            count = int(frame.count[monomer])
            vertices = list(zip(frame.x[:count, monomer], frame.y[:count, monomer]))
            shape = pymunk.Poly(body, vertices, radius=0.0)
            shape.friction = friction
            space.add(shape)
    return space


def main(particle_count: int = 1400) -> None:
    import pymunk

    scene = packed_scene(particle_count)
    simulations = {engine: Simulation(scene, engine=engine) for engine in ("compiled", "vectorized")}
    simulations["compiled"].step()  # loads or compiles the machine code
    simulations["vectorized"].step()
    space = pymunk_space(simulations["vectorized"])
    dt = simulations["vectorized"].dt
    space.step(dt)
    steps = {"pymunk": STEPS_PER_ROUND, "compiled": STEPS_PER_ROUND, "vectorized": 3}

    def pymunk_steps():
        for _ in range(steps["pymunk"]):
            space.step(dt)

    workloads = {"pymunk": pymunk_steps,
                 "compiled": lambda: simulations["compiled"].run(steps=steps["compiled"]),
                 "vectorized": lambda: simulations["vectorized"].run(steps=steps["vectorized"])}
    blocks = gates.alternated_seconds(workloads, ROUNDS, clock=time.perf_counter)
    samples = {name: [seconds / steps[name] for seconds in values] for name, values in blocks.items()}
    pymunk_contacts = len(_arbiters(space))
    refdem_contacts = check_packing(simulations["compiled"])
    print(f"N = {particle_count}, pymunk {pymunk.version}: "
          + ", ".join(f"{name} {1e3 * statistics.median(values):.2f} ms/step" for name, values in samples.items())
          + f" (wall clock, median of {ROUNDS} rounds); contacts: pymunk {pymunk_contacts} pairs, "
          f"refdem {refdem_contacts}")


def _arbiters(space):
    """The space's current arbiters (contact pairs), from each body's arbiter list."""
    seen = {}
    for body in space.bodies:
        body.each_arbiter(lambda arbiter: seen.setdefault(frozenset(map(id, arbiter.shapes)), arbiter))
    return list(seen.values())


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1400)
