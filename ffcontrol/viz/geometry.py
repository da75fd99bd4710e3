"""Geometry of the animation pages: the embedding of a plan's points in meshcat's space, the size of
a scene, and the rotations and transforms that place its parts.

Coordinates: meshcat's up axis is z.  A planar plan (``d = 2``, gravity
along -y, and the centre line of a beam) is embedded as
``(x, y) -> (x, 0, y)`` and a bar (``d = 1``) as ``x -> (x, 0, 0)``;
spatial plans (``d = 3``, gravity along -z) are drawn as they are.  A
rotation by theta in the x-y plane is then a rotation by -theta about
meshcat's y axis.
"""

from __future__ import annotations

import numpy as np


def embed(a):
    """Map d-dimensional points (last axis) to meshcat's z-up space.

    Parameters
    ----------
    a : ndarray (..., d)
        Points with d = 1, 2 or 3 coordinates.

    Returns
    -------
    ndarray (..., 3)
        The embedded points, see the module docstring.
    """
    d = a.shape[-1]
    out = np.zeros(a.shape[:-1] + (3,))
    if d == 3:
        out[...] = a
    else:
        # planar: y (gravity along -y) becomes meshcat's up axis z; a bar
        # keeps its axis x.  Both lie in the x-z plane the camera faces.
        out[..., 0] = a[..., 0]
        if d == 2:
            out[..., 2] = a[..., 1]
    return out


def scene_size(points):
    """Size S of a scene (diagonal of the box around ``points``) and that box.

    Parameters
    ----------
    points : ndarray (n, 3)
        Points the scene spans.

    Returns
    -------
    size : float
        The diagonal, 1 if the points (nearly) coincide.
    lo, hi : ndarray (3,)
        Corners of the box.
    """
    lo, hi = points.min(axis=0), points.max(axis=0)
    size = float(np.linalg.norm(hi - lo))
    return (size if size > 1e-9 else 1.0), lo, hi


def _unit_or_previous(vec, fallback):
    """Unit vectors along the first axis; zero vectors keep the last direction.

    The direction of a vanishing force or element is undefined; holding the
    previous one avoids a spinning arrow when |u| passes through zero.
    """
    n = np.linalg.norm(vec, axis=-1, keepdims=True)
    tiny = 1e-12 * max(float(n.max()), 1.0)
    out = np.empty_like(vec)
    last = np.broadcast_to(np.asarray(fallback, float), vec.shape[1:]).copy()
    for k in range(vec.shape[0]):
        ok = n[k, ..., 0] > tiny
        last = np.where(ok[..., None], vec[k] / np.where(ok[..., None], n[k], 1.0), last)
        out[k] = last
    return out


def _quaternion_y_to(direction):
    """Quaternions (x, y, z, w) turning the +y axis onto unit ``direction``.

    three.js cylinders stand along +y, so this is the rotation that lays a
    cylinder onto an element or force.  The shortest arc is used; it is
    undefined for the exactly opposite direction, where a half turn about x
    is taken instead.
    """
    dx, dy, dz = direction[..., 0], direction[..., 1], direction[..., 2]
    q = np.stack([dz, np.zeros_like(dy), -dx, 1.0 + dy], axis=-1)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    flip = n < 1e-9
    return np.where(flip, [1.0, 0.0, 0.0, 0.0], q / np.where(flip, 1.0, n))


def quaternion_theta(theta):
    """Quaternions (x, y, z, w) of a rotation by ``theta`` in the plan's x-y plane.

    The x-y plane is the viewer's x-z plane, where a turn from +x towards
    +z is one by ``-theta`` about +y.  Local +x then points along the axis
    director d3 and local +z along the cross-section director d1.

    Parameters
    ----------
    theta : array_like
        Angles [rad].

    Returns
    -------
    ndarray (..., 4)
        Unit quaternions, one per angle.
    """
    half = 0.5 * np.asarray(theta, dtype=float)
    zeros = np.zeros_like(half)
    return np.stack([zeros, -np.sin(half), zeros, np.cos(half)], axis=-1)


def _quaternion_product(a, b):
    """Hamilton product ``a * b`` of quaternions (x, y, z, w), i.e. ``b`` first."""
    av, aw = a[..., :3], a[..., 3:]
    bv, bw = b[..., :3], b[..., 3:]
    vec = aw * bv + bw * av + np.cross(av, bv)
    w = aw * bw - np.sum(av * bv, axis=-1, keepdims=True)
    return np.concatenate([vec, w], axis=-1)


def matrix(quaternion, position):
    """Homogeneous 4 x 4 transform of a unit quaternion (x, y, z, w) and a shift.

    Parameters
    ----------
    quaternion : array_like (4,)
        The rotation.
    position : array_like (3,)
        The shift.

    Returns
    -------
    ndarray (4, 4)
        The transform.
    """
    qx, qy, qz, qw = quaternion
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ]
    m[:3, 3] = position
    return m


def translation(p):
    """Homogeneous 4 x 4 translation by ``p``.

    Parameters
    ----------
    p : array_like (3,)
        The shift.

    Returns
    -------
    ndarray (4, 4)
        The transform.
    """
    m = np.eye(4)
    m[:3, 3] = p
    return m
