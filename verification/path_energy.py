"""The elastic energy of a packing's overlaps along a reference path, and what the law's net
work is once the stored energy (M17) no longer falsifies it (docs/model.md#energy-ledger).

The paper's law is not the gradient of a potential, so "the energy stored in an overlap"
needs a path. This module takes the simplest: for every contact, the work done against the
elastic force F_el = Y A / l (paper eqs. 1–2) while the body Q of the contact comes from
touching to where it is, translated along the contact's present normal n, both bodies
keeping their orientation and every other contact ignored,

    W_path = ∫_0^{u_t} F_el(u) n(u) · n du                                          (M20)

with u the distance Q is moved back along n and u_t = max_P n·x − min_Q n·x the distance at
which it only touches. Along that path the force is what the law gives at each
configuration (its overlap area, its force point, its characteristic length), so W_path is
exact for face-on squares and for a corner on a face, where (M17) gives 3/4 of it.

In a biaxial compression,

    law's own net work = Δ law_net_work + Δ (Σ W_path − E_el)

over the run: the ledger's column corrected by how far (M17) misses the path energy at the
start and at the end. It still depends on the path chosen (the law is not conservative),
but not on the corner shortfall of (M17), which dominates the column itself.

Run ``python -m refdem.verification.path_energy RUN_FOLDER ...`` on finished biaxial runs
(their ``prepared.npz`` and ``compression/checkpoint.npz``, which are not committed) to print
the budget; ``--csv FILE`` also writes it.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from refdem.biaxial.cell import BiaxialCell
from refdem.biaxial.compression import compression_simulation
from refdem.biaxial.preparation import PREPARED, Prepared
from refdem.biaxial.summary import read_summary
from refdem.contact import characteristic_length, elastic_force, vector_length
from refdem.io import atomic_write_text, load_npz, read_csv
from refdem.kinematics import world_points, world_polygons
from refdem.overlap_batch import overlap_packed
from refdem.packed_polygons import PackedPolygons
from refdem.simulation import stored_elastic_energies
from refdem.state import State

GAUSS_POINTS = 24
"""Gauss–Legendre points on [0, u_t] for (M20). The integrand has kinks where a vertex
crosses an edge, so the rule converges slowly but enough: on the final states of two paper
compressions the sums with 24 and 48 points agree to 2e-6 relative (12 points: 2e-5)."""


@dataclass(frozen=True)
class ContactEnergies:
    """Stored energies of the C contacts of one state [J].

    Attributes
    ----------
    model_energy : ndarray, shape (C,)
        F_el A / (2 L), the ledger's ``elastic`` term of each contact (M17).
    path_energy : ndarray, shape (C,)
        W_path of (M20).
    """

    model_energy: np.ndarray
    path_energy: np.ndarray


def _columns(packed: PackedPolygons, index: np.ndarray) -> PackedPolygons:
    return PackedPolygons(x=packed.x[:, index], y=packed.y[:, index], count=packed.count[index])


def contact_energies(simulation, points: int = GAUSS_POINTS) -> ContactEnergies:
    """(M17) and (M20) for every contact of ``simulation``'s current state.

    The force point is the overlap's centroid and the characteristic length that of the
    scene (cluster or monomer reference centres, walls as infinitely long bodies), chosen as
    :func:`refdem.forces.contact_forces` chooses them; a scene with the chord-midpoint force
    point is refused (ValueError).
    """
    scene, model, state = simulation.scene, simulation.model, simulation.state
    law = scene.contact
    if law.force_point != "centroid":
        raise ValueError(f"path energies use the centroid force point; the scene has {law.force_point!r}")
    evaluation = simulation.contact_evaluation()
    contacts = evaluation.contacts
    if contacts is None or contacts.count == 0:
        return ContactEnergies(np.zeros(0), np.zeros(0))

    world = world_polygons(model.body_frame, model.monomer_body, state.position, state.angle)
    first, second, normal = contacts.first, contacts.second, contacts.normal
    body_p, body_q = model.monomer_body[first], model.monomer_body[second]
    p, q = _columns(world, first), _columns(world, second)
    # padded vertex slots repeat vertex 0, so the extremes of all slots are the polygons'
    touching_distance = ((normal[:, 0] * p.x + normal[:, 1] * p.y).max(axis=0)
                         - (normal[:, 0] * q.x + normal[:, 1] * q.y).min(axis=0))
    if law.characteristic_length == "cluster":
        reference_p, reference_q = state.position[body_p], state.position[body_q]
    else:
        world_centroid = world_points(model.monomer_centroid, model.monomer_body, state.position, state.angle)
        reference_p, reference_q = world_centroid[first], world_centroid[second]

    nodes, weights = np.polynomial.legendre.leggauss(points)
    path_energy = np.zeros(contacts.count)
    for node, weight in zip(nodes, weights):
        distance = 0.5 * (node + 1.0) * touching_distance
        shift = distance[:, None] * normal
        moved = PackedPolygons(x=q.x + shift[:, 0], y=q.y + shift[:, 1], count=q.count)
        overlap = overlap_packed(p, moved)
        length = characteristic_length(vector_length(*(overlap.centroid - reference_p).T),
                                       vector_length(*(overlap.centroid - reference_q - shift).T),
                                       model.is_wall[body_p], model.is_wall[body_q])
        with np.errstate(divide="ignore", invalid="ignore"):
            force = np.where(overlap.area > 0.0, elastic_force(law.youngs_modulus, overlap.area, length), 0.0)
        along = np.sum(overlap.normal * normal, axis=1)
        path_energy += 0.5 * touching_distance * weight * force * along
    return ContactEnergies(stored_elastic_energies(evaluation), path_energy)


@dataclass(frozen=True)
class CompressionBudget:
    """The law's net work over one compression [J], with and without the path correction."""

    run: str
    losses: float
    """Δ(damping + friction)."""
    ledger_net_work: float
    """Δ law_net_work, the ledger's column (M18)."""
    model_energy: tuple[float, float]
    """Σ (M17) at the start and the end."""
    path_energy: tuple[float, float]
    """Σ (M20) at the start and the end."""

    @property
    def own_net_work(self) -> float:
        """Δ law_net_work + Δ(Σ W_path − E_el)."""
        shortfall = [path - model for path, model in zip(self.path_energy, self.model_energy)]
        return self.ledger_net_work + shortfall[1] - shortfall[0]


def compression_budget(folder: str | Path) -> CompressionBudget:
    """The budget of the finished biaxial run in ``folder`` (its prepared packing and the last
    checkpoint of its compression must be there)."""
    folder = Path(folder)
    summary = read_summary(folder)
    if summary is None:
        raise ValueError(f"{folder} has no summary.json: not a finished biaxial run")
    checkpoint = folder / "compression" / "checkpoint.npz"
    for needed in (folder / PREPARED, checkpoint):
        if not needed.exists():
            raise ValueError(f"{needed} is missing: the path energies need the run's states (rerun it to make them)")
    cell = BiaxialCell(**summary["cell"])
    simulation = compression_simulation(cell, Prepared.load(folder / PREPARED), engine="vectorized")
    start = contact_energies(simulation)
    simulation.state = State.from_arrays(load_npz(checkpoint))
    end = contact_energies(simulation)
    columns = read_csv(folder / "compression" / "timeseries.csv")
    change = {key: float(columns[key][-1] - columns[key][0]) for key in ("damping", "friction", "law_net_work")}
    return CompressionBudget(folder.name, change["damping"] + change["friction"], change["law_net_work"],
                             (float(start.model_energy.sum()), float(end.model_energy.sum())),
                             (float(start.path_energy.sum()), float(end.path_energy.sum())))


FIELDS = ("run", "losses_J", "ledger_net_work_J", "model_energy_start_J", "model_energy_end_J",
          "path_energy_start_J", "path_energy_end_J", "own_net_work_J", "own_net_work_over_losses")


def budget_row(budget: CompressionBudget) -> dict:
    return dict(zip(FIELDS, (budget.run, budget.losses, budget.ledger_net_work, *budget.model_energy,
                             *budget.path_energy, budget.own_net_work, budget.own_net_work / budget.losses)))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m refdem.verification.path_energy", description=__doc__.split("\n")[0])
    parser.add_argument("folders", nargs="+", type=Path, help="finished biaxial run folders")
    parser.add_argument("--csv", type=Path, help="also write the budgets to this CSV file")
    arguments = parser.parse_args(argv)
    rows = []
    for folder in arguments.folders:
        try:
            rows.append(budget_row(compression_budget(folder)))
        except ValueError as error:
            print(f"[refdem] {error}", file=sys.stderr)
            continue
        row = rows[-1]
        print(f"{row['run']}: losses {row['losses_J']:.1f} J, ledger net work {row['ledger_net_work_J']:+.2f} J, "
              f"stored (M17) {row['model_energy_start_J']:.2f} -> {row['model_energy_end_J']:.2f} J, "
              f"path (M20) {row['path_energy_start_J']:.2f} -> {row['path_energy_end_J']:.2f} J, "
              f"own net work {row['own_net_work_J']:+.2f} J = {100 * row['own_net_work_over_losses']:+.2f} % of the losses")
    if arguments.csv is not None and rows:
        text = io.StringIO()
        writer = csv.DictWriter(text, fieldnames=FIELDS)
        writer.writeheader()
        writer.writerows(rows)
        atomic_write_text(arguments.csv, text.getvalue())
    return 0 if rows else 1


if __name__ == "__main__":
    sys.exit(main())
