"""Paper Fig. 3: two definitions of the contact vectors and the characteristic length.

Two c-20 % clusters (docs/model.md#particle-shapes) touch with one pair of monomers. The contact vectors run from
a centre of mass to the force point F (the overlap centroid, docs/model.md#overlap-geometry):
left, from the centres of mass of the two contacting *monomers*
(``characteristic_length = "monomer"``); right, from the centres of mass of the two
*clusters* (``"cluster"``, the default). Each panel prints l = 4 |r1||r2| / (|r1| + |r2|)
(paper eq. 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon

from refdem.bodies import make_body_template
from refdem.geometry import Overlap, overlap
from refdem.shapes import BASE_RADIUS, constricted_monomers, constricted_outline

DEFAULT_CONFIG = {
    "constriction": 0.20,
    "elongation": 1.4,
    "orientation_1": 0.2,
    "orientation_2": 0.8,
    "direction": 0.45,
    "overlap_fraction": 0.03,
}
"""Both clusters have the mean half-axes of eqs. 6–7 (rand = 0.5) for ``elongation``;
cluster 2 lies in the direction ``direction`` [rad] from cluster 1, at the distance where
the total overlap area is ``overlap_fraction`` of one cluster's area (found by bisection)."""

FIGURE_SIZE = (11.0, 5.0)
PANEL_COUNT = 2


@dataclass(frozen=True)
class ContactVectors:
    """Contact vectors r = F − C of one definition of the centres of mass C (metres)."""

    name: str
    centre_1: np.ndarray
    centre_2: np.ndarray
    force_point: np.ndarray

    @property
    def lever_1(self) -> np.ndarray:
        """r1 = F − C1, shape (2,)."""
        return self.force_point - self.centre_1

    @property
    def lever_2(self) -> np.ndarray:
        """r2 = F − C2, shape (2,)."""
        return self.force_point - self.centre_2

    @property
    def characteristic_length(self) -> float:
        """l = 4 |r1||r2| / (|r1| + |r2|), paper eq. 1 [m]."""
        length_1 = float(np.linalg.norm(self.lever_1))
        length_2 = float(np.linalg.norm(self.lever_2))
        return 4.0 * length_1 * length_2 / (length_1 + length_2)


@dataclass(frozen=True)
class CharacteristicLengthData:
    """Clusters (world monomers and outlines, metres), the contact and both definitions."""

    monomers_1: tuple[np.ndarray, ...]
    monomers_2: tuple[np.ndarray, ...]
    outline_1: np.ndarray
    outline_2: np.ndarray
    contact_pair: tuple[int, int]
    contact_pair_count: int
    contact: Overlap
    definitions: tuple[ContactVectors, ContactVectors]


def _placed(vertices: np.ndarray, orientation: float, centre: np.ndarray) -> np.ndarray:
    cosine, sine = math.cos(orientation), math.sin(orientation)
    return vertices @ np.array([[cosine, sine], [-sine, cosine]]) + centre


def _monomer_overlaps(monomers_1, monomers_2) -> dict[tuple[int, int], Overlap]:
    overlaps = {}
    for first, polygon_1 in enumerate(monomers_1):
        for second, polygon_2 in enumerate(monomers_2):
            contact = overlap(polygon_1, polygon_2)
            if contact.area > 0.0:
                overlaps[(first, second)] = contact
    return overlaps


def compute(config: dict | None = None) -> CharacteristicLengthData:
    """Bring two clusters into contact and evaluate both definitions of l."""
    settings = {**DEFAULT_CONFIG, **(config or {})}
    unknown = set(settings) - set(DEFAULT_CONFIG)
    if unknown:
        raise ValueError(f"unknown Fig. 3 config keys: {sorted(unknown)}")
    stretch = math.sqrt(settings["elongation"])
    a, b = BASE_RADIUS * stretch, BASE_RADIUS / stretch
    template, _ = make_body_template(
        constricted_monomers(a, b, settings["constriction"]), density=1.0, name="fig3"
    )
    outline = constricted_outline(a, b, settings["constriction"])
    direction = np.array([math.cos(settings["direction"]), math.sin(settings["direction"])])
    target_area = settings["overlap_fraction"] * template.area

    def place(distance: float):
        centre_2 = distance * direction
        monomers_1 = tuple(
            _placed(monomer, settings["orientation_1"], np.zeros(2))
            for monomer in template.monomers
        )
        monomers_2 = tuple(
            _placed(monomer, settings["orientation_2"], centre_2) for monomer in template.monomers
        )
        return monomers_1, monomers_2, centre_2

    near, far = 0.0, 2.0 * max(a, b)
    for _ in range(40):
        middle = 0.5 * (near + far)
        monomers_1, monomers_2, _ = place(middle)
        total = sum(c.area for c in _monomer_overlaps(monomers_1, monomers_2).values())
        near, far = (middle, far) if total > target_area else (near, middle)
    monomers_1, monomers_2, centre_2 = place(near)
    overlaps = _monomer_overlaps(monomers_1, monomers_2)
    pair = max(overlaps, key=lambda key: overlaps[key].area)
    contact = overlaps[pair]
    orientation_1, orientation_2 = settings["orientation_1"], settings["orientation_2"]
    centroids = template.monomer_centroids
    monomer_centre_1 = _placed(centroids[pair[0] : pair[0] + 1], orientation_1, np.zeros(2))[0]
    monomer_centre_2 = _placed(centroids[pair[1] : pair[1] + 1], orientation_2, centre_2)[0]
    force_point = contact.centroid
    definitions = (
        ContactVectors("monomer centres of mass", monomer_centre_1, monomer_centre_2, force_point),
        ContactVectors("cluster centres of mass", np.zeros(2), centre_2, force_point),
    )
    return CharacteristicLengthData(
        monomers_1=monomers_1,
        monomers_2=monomers_2,
        outline_1=_placed(outline, orientation_1, np.zeros(2)),
        outline_2=_placed(outline, orientation_2, centre_2),
        contact_pair=pair,
        contact_pair_count=len(overlaps),
        contact=contact,
        definitions=definitions,
    )


def _closed(vertices: np.ndarray) -> np.ndarray:
    return np.vstack((vertices, vertices[:1]))


def _draw_cluster(ax, monomers, outline, contact_monomer: int, colour: str) -> None:
    millimetre = 1e3
    for index, monomer in enumerate(monomers):
        closed = _closed(monomer) * millimetre
        opacity = 0.45 if index == contact_monomer else 0.2
        ax.fill(closed[:, 0], closed[:, 1], color=colour, alpha=opacity)
        ax.plot(closed[:, 0], closed[:, 1], color="grey", linewidth=0.6)
    closed = _closed(outline) * millimetre
    ax.plot(closed[:, 0], closed[:, 1], color="black", linewidth=1.6)


def plot(data: CharacteristicLengthData, axes) -> None:
    """Draw Fig. 3 into a sequence of two matplotlib Axes (monomer, cluster definition)."""
    millimetre = 1e3
    force_point = data.contact.centroid * millimetre
    overlap_polygon = np.asarray(
        Polygon(data.monomers_1[data.contact_pair[0]])
        .intersection(Polygon(data.monomers_2[data.contact_pair[1]]))
        .exterior.coords
    ) * millimetre
    for ax, definition in zip(axes, data.definitions):
        _draw_cluster(ax, data.monomers_1, data.outline_1, data.contact_pair[0], "tab:green")
        _draw_cluster(ax, data.monomers_2, data.outline_2, data.contact_pair[1], "tab:purple")
        ax.fill(overlap_polygon[:, 0], overlap_polygon[:, 1], color="tab:orange", alpha=0.9)
        for centre, colour in (
            (definition.centre_1, "darkgreen"),
            (definition.centre_2, "indigo"),
        ):
            centre_mm = centre * millimetre
            ax.annotate("", xy=force_point, xytext=centre_mm,
                        arrowprops={"arrowstyle": "->", "color": colour, "linewidth": 1.8})
            ax.plot(*centre_mm, marker="x", color="black", markersize=9, markeredgewidth=2)
        ax.plot(*force_point, marker="x", color="grey", markersize=9, markeredgewidth=2)
        ax.text(
            0.03, 0.97,
            f"$|r_1|$ = {np.linalg.norm(definition.lever_1) * millimetre:.2f} mm (green)\n"
            f"$|r_2|$ = {np.linalg.norm(definition.lever_2) * millimetre:.2f} mm (purple)\n"
            f"F: grey ×, centres of mass: black ×",
            transform=ax.transAxes, va="top", fontsize=9,
        )
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_title(
            f"{definition.name}\n$l = 4 r_1 r_2/(r_1 + r_2)$ = "
            f"{definition.characteristic_length * millimetre:.2f} mm",
            fontsize=10,
        )
