"""First-order rounding bounds of the polygon formulas (shoelace area, centroid, second moment).

Each bound adds two parts, both derived from the vertices, not from a measured difference:

- the arithmetic: a sum of n terms computed in floating point errs by at most
  ``(depth) u Σ|terms|`` (u = 2⁻⁵³ the unit roundoff, depth the longest chain of roundings from
  the coordinates to the result); ``Σ|terms| / |Σ terms|`` is the sum's cancellation factor;
- the input: vertex coordinates that are themselves off by up to ``input_error`` [m] (their
  own rounding when they were computed), propagated to first order.

The formulas are those of :mod:`refdem.geometry`: coordinates relative to the first vertex for
the area and centroid, relative to the centroid for the second moment.
"""

from __future__ import annotations

import numpy as np

from refdem.geometry import polygon_centroid

UNIT_ROUNDOFF = 2.0**-53
"""u: the relative error of one correctly rounded float64 operation."""


def _terms(polygon, origin):
    relative = np.asarray(polygon, dtype=float) - origin
    x, y = relative[:, 0], relative[:, 1]
    x_next, y_next = np.roll(x, -1), np.roll(y, -1)
    cross = x * y_next - x_next * y
    magnitude = np.abs(x * y_next) + np.abs(x_next * y)
    reach = np.abs(x) + np.abs(y) + np.abs(x_next) + np.abs(y_next)
    return x, y, x_next, y_next, cross, magnitude, reach


def area_relative_bound(polygon, input_error=0.0) -> float:
    """Bound on |fl(A) − A| / |A| of the shoelace area of ``polygon`` (n, 2).

    Depth n + 3: the coordinate differences, the two products and their difference, n − 1
    additions. An input error e per coordinate moves a cross term by at most 2e times the
    sum of its four |coordinates| (each difference of two perturbed coordinates errs by 2e).
    """
    polygon = np.asarray(polygon, dtype=float)
    *_, cross, magnitude, reach = _terms(polygon, polygon[0])
    total = abs(cross.sum())
    return float(((len(polygon) + 3) * UNIT_ROUNDOFF * magnitude.sum() + 2 * input_error * reach.sum()) / total)


def centroid_absolute_bound(polygon, input_error=0.0) -> float:
    """Bound [m] on the error of either coordinate of the centroid of ``polygon`` (n, 2).

    ``c = v0 + Σ (r_i + r_{i+1}) cross_i / (3 Σ cross_i)``: depth n + 5 for the numerator
    (sums of coordinates, product with the cross term), the area's relative bound applied to
    |c − v0|, one rounding each for the division and the shift back, and the input error
    (a rigid shift of all vertices by e moves the centroid by e; the shape's change by e per
    vertex moves it by at most as much again).
    """
    polygon = np.asarray(polygon, dtype=float)
    x, y, x_next, y_next, cross, magnitude, reach = _terms(polygon, polygon[0])
    area_sum = cross.sum()
    worst = 0.0
    for low, high, absolute in ((x, x_next, np.abs(polygon[:, 0])), (y, y_next, np.abs(polygon[:, 1]))):
        numerator = np.abs(low + high) * magnitude
        offset = abs(((low + high) * cross).sum() / (3 * area_sum))
        arithmetic = (len(polygon) + 5) * UNIT_ROUNDOFF * numerator.sum() / (3 * abs(area_sum))
        worst = max(worst, arithmetic + offset * (area_relative_bound(polygon) + 2 * UNIT_ROUNDOFF)
                    + UNIT_ROUNDOFF * absolute.max())
    return float(worst + 2 * input_error)


def second_moment_relative_bound(polygon, input_error=0.0) -> float:
    """Bound on the relative error of the polar second moment about the centroid.

    ``J = Σ cross_i q_i / 12``, ``q_i = x_i² + x_i x_{i+1} + x_{i+1}² + (same in y)``: depth
    n + 10 (difference, cross product, six products summed, product, n − 1 additions,
    division), applied to ``Σ |cross_i| q̄_i`` with q̄ the sum of the absolute products. The
    centroid's own error moves J only at second order (J is stationary at the centroid). An
    input error e per coordinate moves cross_i q_i by at most 2e reach_i (q̄_i + 3 |cross_i|):
    the cross term as in the area, and |Δq_i| <= 6e reach_i (|∂q/∂x_i| + |∂q/∂x_{i+1}| <=
    3 (|x_i| + |x_{i+1}|), each difference off by 2e).
    """
    polygon = np.asarray(polygon, dtype=float)
    centre = polygon_centroid(polygon)
    x, y, x_next, y_next, cross, magnitude, reach = _terms(polygon, centre)
    bracket = x * x + np.abs(x * x_next) + x_next * x_next + y * y + np.abs(y * y_next) + y_next * y_next
    total = abs((cross * (x * x + x * x_next + x_next * x_next + y * y + y * y_next + y_next * y_next)).sum())
    arithmetic = (len(polygon) + 10) * UNIT_ROUNDOFF * (magnitude * bracket).sum()
    perturbation = 2 * input_error * (reach * (bracket + 3 * np.abs(cross))).sum()
    return float((arithmetic + perturbation) / total)
