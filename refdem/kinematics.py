"""Rigid-body kinematics: world vertices from poses, and velocities of material points.

World vertices are always rebuilt from the body-frame vertices and the current pose, never
rotated incrementally, so that rounding cannot accumulate (docs/model.md#bodies-monomers-and-clusters).
"""

from __future__ import annotations

import numpy as np

from refdem.packed_polygons import PackedPolygons


def world_polygons(body_frame: PackedPolygons, monomer_body, position, angle) -> PackedPolygons:
    """Monomers in world coordinates.

    Parameters
    ----------
    body_frame : PackedPolygons
        Body-frame vertices, arrays (n_max, M).
    monomer_body : ndarray of int, shape (M,)
    position : ndarray, shape (B, 2)
        Centres of mass [m].
    angle : ndarray, shape (B,)
        Orientations [rad], counter-clockwise.

    Returns
    -------
    PackedPolygons
        World vertices ``X_b + R(phi_b) v`` with the same padding as ``body_frame``.
    """
    cosine = np.cos(angle)[monomer_body]
    sine = np.sin(angle)[monomer_body]
    x = position[monomer_body, 0] + cosine * body_frame.x - sine * body_frame.y
    y = position[monomer_body, 1] + sine * body_frame.x + cosine * body_frame.y
    return PackedPolygons(x=x, y=y, count=body_frame.count)


def world_points(points, body, position, angle):
    """Body-frame points (K, 2) of bodies ``body`` (K,) in world coordinates (K, 2)."""
    cosine = np.cos(angle[body])
    sine = np.sin(angle[body])
    return np.stack(
        [
            position[body, 0] + cosine * points[:, 0] - sine * points[:, 1],
            position[body, 1] + sine * points[:, 0] + cosine * points[:, 1],
        ],
        axis=-1,
    )


def point_velocity(velocity, angular_velocity, centre, point):
    """Velocity of a material point of a rigid body, ``V + omega z × (p - X)`` [m/s].

    Parameters
    ----------
    velocity : ndarray, shape (..., 2)
    angular_velocity : ndarray, shape (...)
    centre, point : ndarray, shape (..., 2)
    """
    arm_x = point[..., 0] - centre[..., 0]
    arm_y = point[..., 1] - centre[..., 1]
    return np.stack(
        [velocity[..., 0] - angular_velocity * arm_y, velocity[..., 1] + angular_velocity * arm_x],
        axis=-1,
    )


def cross(first, second):
    """Scalar 2D cross product ``a_x b_y - a_y b_x`` over the last axis."""
    return first[..., 0] * second[..., 1] - first[..., 1] * second[..., 0]
