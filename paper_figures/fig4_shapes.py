"""Paper Fig. 4: composite particles c-0 %, c-15 %, c-20 %, c-30 % at elongations 1.0–1.8.

Rows: constriction (docs/model.md#particle-shapes); columns: elongation. Every particle has the mean half-axes of
eqs. 6–7 (rand_a = rand_b = 0.5): a = r √ε, b = r / √ε. Monomers are filled, the seams
between them drawn thin, the outline of the union thick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from refdem.shapes import (
    BASE_RADIUS,
    CONSTRICTIONS,
    ELONGATIONS,
    constricted_monomers,
    constricted_outline,
)

DEFAULT_CONFIG = {
    "constrictions": CONSTRICTIONS,
    "elongations": ELONGATIONS,
    "base_radius": BASE_RADIUS,
}

FIGURE_SIZE = (7.0, 8.5)
PANEL_COUNT = 1

ROW_COLOURS = ("tab:blue", "tab:green", "tab:orange", "tab:red", "tab:purple", "tab:brown")


@dataclass(frozen=True)
class ShapeGridData:
    """Particle-frame shapes: ``monomers[row][column]`` is a list of (n, 2) arrays [m]."""

    constrictions: tuple[float, ...]
    elongations: tuple[float, ...]
    monomers: tuple[tuple[list[np.ndarray], ...], ...]
    outlines: tuple[tuple[np.ndarray, ...], ...]
    spacing: float


def compute(config: dict | None = None) -> ShapeGridData:
    """Build the monomers and outlines of every (constriction, elongation) pair."""
    settings = {**DEFAULT_CONFIG, **(config or {})}
    unknown = set(settings) - set(DEFAULT_CONFIG)
    if unknown:
        raise ValueError(f"unknown Fig. 4 config keys: {sorted(unknown)}")
    radius = settings["base_radius"]
    half_axes = [(radius * math.sqrt(e), radius / math.sqrt(e)) for e in settings["elongations"]]
    monomers = tuple(
        tuple(constricted_monomers(a, b, constriction) for a, b in half_axes)
        for constriction in settings["constrictions"]
    )
    outlines = tuple(
        tuple(constricted_outline(a, b, constriction) for a, b in half_axes)
        for constriction in settings["constrictions"]
    )
    spacing = 2.3 * max(max(a, b) for a, b in half_axes)
    return ShapeGridData(
        constrictions=tuple(settings["constrictions"]),
        elongations=tuple(settings["elongations"]),
        monomers=monomers,
        outlines=outlines,
        spacing=spacing,
    )


def _closed(vertices: np.ndarray) -> np.ndarray:
    return np.vstack((vertices, vertices[:1]))


def plot(data: ShapeGridData, ax) -> None:
    """Draw the grid of shapes into one matplotlib Axes (all at the same scale, mm)."""
    millimetre = 1e3
    spacing = data.spacing * millimetre
    for row, constriction in enumerate(data.constrictions):
        colour = ROW_COLOURS[row % len(ROW_COLOURS)]
        for column, _ in enumerate(data.elongations):
            offset = np.array([column * spacing, -row * spacing])
            for monomer in data.monomers[row][column]:
                closed = _closed(monomer) * millimetre + offset
                ax.fill(closed[:, 0], closed[:, 1], color=colour, alpha=0.35, linewidth=0)
                ax.plot(closed[:, 0], closed[:, 1], color="dimgrey", linewidth=0.5)
            outline = _closed(data.outlines[row][column]) * millimetre + offset
            ax.plot(outline[:, 0], outline[:, 1], color="black", linewidth=1.8)
        ax.text(-0.75 * spacing, -row * spacing, f"c-{round(100 * constriction)}%",
                ha="right", va="center", fontsize=12)
    for column, elongation in enumerate(data.elongations):
        ax.text(column * spacing, 0.7 * spacing, f"ε = {elongation:.1f}", ha="center", fontsize=12)
    ax.set_aspect("equal")
    ax.set_xlim(-1.6 * spacing, (len(data.elongations) - 0.4) * spacing)
    ax.set_ylim(-(len(data.constrictions) - 0.5) * spacing, 0.9 * spacing)
    ax.set_axis_off()
    ax.set_title("Fig. 4: composite particles, constriction × elongation")
