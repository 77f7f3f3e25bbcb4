"""Paper Fig. 1: the overlap of two dodecagons, force point and contact vectors.

A real contact computed by :func:`refdem.geometry.overlap` (docs/model.md#overlap-geometry): outlines of P and Q,
their centres of mass C1, C2 (black ×), the overlap polygon (shaded), the force point F
(overlap centroid, grey ×), the chord through the outline intersection points (dashed: the
tangential direction), the contact vectors r1 = F − C1 and r2 = F − C2 and the normal n
(from P towards Q).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon

from refdem.geometry import Overlap, overlap, polygon_centroid
from refdem.shapes import dodecagon

DEFAULT_CONFIG = {
    "half_axes_p": (0.0060, 0.0048),
    "half_axes_q": (0.0052, 0.0046),
    "orientation_p": 0.25,
    "orientation_q": -0.4,
    "direction": 0.35,
    "penetration": 0.18,
}
"""Half-axes [m] and orientations [rad] of P and Q; Q's centre lies in the direction
``direction`` [rad] from P's at the distance (a_P + a_Q)(1 − penetration); the overlap
is exaggerated so that it is visible."""

FIGURE_SIZE = (6.0, 5.0)
PANEL_COUNT = 1


@dataclass(frozen=True)
class OverlapFigureData:
    """Everything Fig. 1 draws; coordinates in metres, shape (n, 2) or (2,)."""

    polygon_p: np.ndarray
    polygon_q: np.ndarray
    centre_p: np.ndarray
    centre_q: np.ndarray
    contact: Overlap


def _placed(vertices: np.ndarray, orientation: float, centre: np.ndarray) -> np.ndarray:
    cosine, sine = math.cos(orientation), math.sin(orientation)
    return vertices @ np.array([[cosine, sine], [-sine, cosine]]) + centre


def compute(config: dict | None = None) -> OverlapFigureData:
    """Place two dodecagons so that they overlap and compute their contact geometry."""
    settings = {**DEFAULT_CONFIG, **(config or {})}
    unknown = set(settings) - set(DEFAULT_CONFIG)
    if unknown:
        raise ValueError(f"unknown Fig. 1 config keys: {sorted(unknown)}")
    (a_p, b_p), (a_q, b_q) = settings["half_axes_p"], settings["half_axes_q"]
    distance = (a_p + a_q) * (1.0 - settings["penetration"])
    direction = settings["direction"]
    centre_q = distance * np.array([math.cos(direction), math.sin(direction)])
    polygon_p = _placed(dodecagon(a_p, b_p), settings["orientation_p"], np.zeros(2))
    polygon_q = _placed(dodecagon(a_q, b_q), settings["orientation_q"], centre_q)
    contact = overlap(polygon_p, polygon_q)
    if contact.area <= 0.0:
        raise ValueError("Fig. 1 configuration gives no overlap; increase 'penetration'")
    return OverlapFigureData(
        polygon_p=polygon_p,
        polygon_q=polygon_q,
        centre_p=polygon_centroid(polygon_p),
        centre_q=polygon_centroid(polygon_q),
        contact=contact,
    )


def _closed(vertices: np.ndarray) -> np.ndarray:
    return np.vstack((vertices, vertices[:1]))


def plot(data: OverlapFigureData, ax) -> None:
    """Draw Fig. 1 into the matplotlib Axes ``ax`` (lengths in mm)."""
    millimetre = 1e3
    contact = data.contact
    for polygon in (data.polygon_p, data.polygon_q):
        outline = _closed(polygon) * millimetre
        ax.plot(outline[:, 0], outline[:, 1], color="black", linewidth=1.5)
    overlap_polygon = _overlap_polygon(data) * millimetre
    ax.fill(overlap_polygon[:, 0], overlap_polygon[:, 1], color="tab:orange", alpha=0.6,
            label=f"overlap A = {contact.area * 1e6:.2f} mm²")

    force_point = contact.centroid * millimetre
    first, second = contact.points[0] * millimetre, contact.points[-1] * millimetre
    chord = second - first
    extension = 0.6 * chord
    chord_line = np.array([first - extension, second + extension])
    ax.plot(chord_line[:, 0], chord_line[:, 1], linestyle="--", color="tab:blue",
            linewidth=1.2, label="tangential direction (chord)")
    ax.plot(*np.array([first, second]).T, "o", color="tab:blue", markersize=4)

    for centre, name, colour in (
        (data.centre_p, "1", "tab:green"),
        (data.centre_q, "2", "tab:purple"),
    ):
        centre_mm = centre * millimetre
        ax.annotate("", xy=force_point, xytext=centre_mm,
                    arrowprops={"arrowstyle": "->", "color": colour, "linewidth": 1.5})
        middle = 0.5 * (centre_mm + force_point)
        ax.text(middle[0], middle[1], f"  $r_{name}$", color=colour, fontsize=12)
        ax.plot(*centre_mm, marker="x", color="black", markersize=10, markeredgewidth=2)
        ax.text(centre_mm[0], centre_mm[1], f"  $C_{name}$", fontsize=12, va="top")

    # The normal starts at the upper intersection point, clear of the contact vectors.
    normal_base = first if first[1] > second[1] else second
    normal_tip = normal_base + 0.6 * np.linalg.norm(chord) * contact.normal
    ax.annotate("", xy=normal_tip, xytext=normal_base,
                arrowprops={"arrowstyle": "->", "color": "tab:red", "linewidth": 1.5})
    ax.text(normal_tip[0], normal_tip[1], " $n$", color="tab:red", fontsize=12)
    ax.plot(*force_point, marker="x", color="grey", markersize=10, markeredgewidth=2)
    ax.text(force_point[0], force_point[1], "$F$  ", color="dimgrey", fontsize=12,
            ha="right", va="bottom")

    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title("Fig. 1: overlap, force point F and contact vectors")
    ax.legend(loc="lower right", fontsize=8)


def _overlap_polygon(data: OverlapFigureData) -> np.ndarray:
    """Vertices of P ∩ Q for shading (shapely: figures only, never the engine)."""
    intersection = Polygon(data.polygon_p).intersection(Polygon(data.polygon_q))
    return np.asarray(intersection.exterior.coords)
