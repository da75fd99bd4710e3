"""Trajectories built on a time profile: the paths of a point and the pose of a body.

The line (4.102), helix (4.103) and arc (4.104) of a point, the rest-to-rest
pose of a rigid body (5.11), a point at rest and the perturbed data of
Rem. 4.28; each returns a :class:`~ffcontrol.trajectory.Trajectory`.
"""

import re

import casadi as ca
import numpy as np

from ffcontrol.time_profiles import _interval, _profile, composite_step
from ffcontrol.trajectory import Trajectory


def pose(
    start,
    displacement,
    axis=(0, 0, 1),
    angle=0.0,
    profile="composite_step",
    translation_profile=None,
    t0=0.0,
    tf=1.0,
    smoothness=3,
    orientation=None,
    t=None,
):
    """Rest-to-rest pose of a rigid body: ``(x, d1, d2, d3)``, 12 components (thesis (5.11)).

    Parameters
    ----------
    start, displacement : array_like, shape (3,)
        Initial centre of mass and its total displacement.
    axis : array_like, shape (3,)
        Fixed world axis of the rotation.
    angle : float
        Total rotation about ``axis`` [rad].
    profile : str
        Time profile of the rotation (key of `PROFILES`).
    translation_profile : str, optional
        Profile of the translation; default ``profile``.  Ex. 5.3 uses the
        composite step for the angle and ``double_composite_step`` for the
        position.
    t0, tf : float, optional
        Start and end of the motion [s].
    smoothness : int, optional
        k of a polynomial profile.
    orientation : array_like, shape (3, 3), optional
        Initial rotation matrix (columns are the directors); default identity.
    t : casadi.SX, optional
        Time symbol; created if None.

    Returns
    -------
    Trajectory
        Directors ``d_i = R(t) R0 e_i`` with ``R(t)`` the rotation by
        ``angle y(t)`` about ``axis``; accelerations are exact by AD.  The frame's motion of
        :func:`ffcontrol.rigid_motion.frame_motion` (which also gives the rotation vector form).
    """
    from ffcontrol.rigid_motion import frame_motion

    return frame_motion(
        start,
        displacement,
        axis=axis,
        angle=angle,
        orientation=orientation,
        profile=profile,
        translation_profile=translation_profile,
        t0=t0,
        tf=tf,
        smoothness=smoothness,
        t=t,
        name=f"pose/{profile}",
    )


def _vector(value, name, dim=None):
    value = np.asarray(value, dtype=float).reshape(-1)
    if value.size == 0 or (dim is not None and value.size != dim):
        raise ValueError(f"{name} must have {dim or 'at least 1'} components")
    return value


def line(start, displacement, profile="smooth_step", t0=0.0, tf=1.0, smoothness=3, t=None):
    """Straight rest-to-rest line start + y(t) displacement, eq. (4.102).

    Parameters
    ----------
    start, displacement : array_like
        Initial point and total displacement, both of shape (dim,).
    profile : str, optional
        Key of `PROFILES` giving y on [t0, tf].
    t0, tf : float, optional
        Start and end of the motion [s].
    smoothness : int, optional
        k of the polynomial profile.
    t : casadi.SX, optional
        Time symbol; created if None.

    Returns
    -------
    Trajectory
    """
    t = ca.SX.sym("t") if t is None else t
    start = _vector(start, "start")
    displacement = _vector(displacement, "displacement", start.size)
    y = _profile(profile, t, t0, tf, smoothness)
    return Trajectory(ca.DM(start) + y * ca.DM(displacement), t, t0=t0, tf=tf, name=f"line/{profile}")


def helix(
    start,
    radius=1.0,
    turns=1.0,
    height=5.0,
    axis=(0, 0, 1),
    profile="composite_step",
    t0=2.0,
    tf=8.0,
    smoothness=3,
    t=None,
):
    """Helix about an axis through the start point, thesis eq. (4.103).

    Parameters
    ----------
    start : array_like
        Initial point, shape (3,).
    radius, turns, height : float, optional
        Radius, number of revolutions and rise along the axis.
    axis : array_like, optional
        Axis direction, shape (3,), normalised internally.
    profile, t0, tf, smoothness, t
        As in `line`; the profile is the phase phi.

    Returns
    -------
    Trajectory
        start + radius ((cos(2 pi turns phi) - 1) e1 + sin(2 pi turns phi) e2)
        + height phi a.

    Notes
    -----
    a is the normalised axis, e1 the first of the unit vectors x, y, z not
    nearly parallel to a, projected orthogonally to a and normalised, and
    e2 = a x e1.  For the z axis this is (4.103), whose phase
    -1/2 cos(pi y) + 1/2 (y the smooth step) is the composite step.
    """
    t = ca.SX.sym("t") if t is None else t
    start, a = _vector(start, "start", 3), _vector(axis, "axis", 3)
    if not np.linalg.norm(a) > 0:
        raise ValueError("axis must be non-zero")
    a = a / np.linalg.norm(a)
    for e in np.eye(3):
        e1 = e - (e @ a) * a
        # A tiny projection would make e1 hypersensitive to the axis.
        if np.linalg.norm(e1) > 1e-6:
            break
    e1 /= np.linalg.norm(e1)
    phi = _profile(profile, t, t0, tf, smoothness)
    angle = 2 * ca.pi * turns * phi
    expr = (
        ca.DM(start)
        + radius * (ca.cos(angle) - 1) * ca.DM(e1)
        + radius * ca.sin(angle) * ca.DM(np.cross(a, e1))
        + height * phi * ca.DM(a)
    )
    return Trajectory(expr, t, t0=t0, tf=tf, name=f"helix/{profile}")


def arc(start, center, sweep, profile="composite_step", t0=0.0, tf=1.0, smoothness=3, t=None):
    """Circular arc about ``center``, turning by ``sweep`` radians (thesis (4.104)).

    Parameters
    ----------
    start : array_like
        Initial point: (x, y) or (x, y, theta); a third component is an
        orientation that turns with the arc (a beam end that keeps its
        angle to the radius).
    center : array_like, shape (2,)
        Centre of the circle.
    sweep : float
        Angle travelled [rad]; positive counter-clockwise.
    profile, t0, tf, smoothness, t
        As in `line`.

    Returns
    -------
    Trajectory
        ``center + R (cos(a0 + sweep y), sin(a0 + sweep y))`` with ``R`` and
        ``a0`` from ``start``, plus ``theta0 + sweep y`` as third component.
        For ``start = (1, 0, 0)``, ``center = 0``, ``sweep = pi/2`` this is
        (4.104) with its first component corrected to ``cos(phi y)`` (the
        thesis prints ``1 - cos``, contradicting its start point (1, 0)).
    """
    t = ca.SX.sym("t") if t is None else t
    start = _vector(start, "start")
    if start.size not in (2, 3):
        raise ValueError("an arc needs a start point with 2 or 3 components")
    center = _vector(center, "center", 2)
    rel = start[:2] - center
    radius = float(np.hypot(*rel))
    if not radius > 0:
        raise ValueError("the start point of an arc must differ from its centre")
    a0 = float(np.arctan2(rel[1], rel[0]))
    y = _profile(profile, t, t0, tf, smoothness)
    angle = a0 + sweep * y
    parts = [center[0] + radius * ca.cos(angle), center[1] + radius * ca.sin(angle)]
    if start.size == 3:
        parts.append(start[2] + sweep * y)
    return Trajectory(ca.vertcat(*parts), t, t0=t0, tf=tf, name=f"arc/{profile}")


def constant(point, t=None):
    """Trajectory resting at `point`; its t0 and tf are None.

    Parameters
    ----------
    point : array_like, shape (dim,)
        The position.
    t : casadi.SX, optional
        Time symbol; created if None.

    Returns
    -------
    Trajectory
    """
    t = ca.SX.sym("t") if t is None else t
    return Trajectory(ca.SX(ca.DM(_vector(point, "point"))), t, name="constant")


def with_noise(traj, amplitude, seed=0, spacing=0.5, t0=None, tf=None):
    """Trajectory perturbed by smooth random noise, thesis Rem. 4.28.

    Parameters
    ----------
    traj : Trajectory
        Unperturbed trajectory.
    amplitude : float or array_like
        Bound of the random knot values, scalar or shape (dim,).
    seed : int, optional
        Seed of ``numpy.random.default_rng``; equal seeds give equal noise.
    spacing : float, optional
        Target knot distance (at least 4 knots are used).
    t0, tf : float, optional
        Perturbed interval; ``traj.t0`` and ``traj.tf`` by default.

    Returns
    -------
    Trajectory
        traj + w(t) n(t), n a cubic B-spline interpolant (one per component)
        of uniform random knot values in [-amplitude, amplitude], w a window.
        Its t0/tf span both motions if ``traj``'s are known, else are None.

    Notes
    -----
    w = c(t; t0, t0 + h) (1 - c(t; tf - h, tf)), c the composite step and
    h = min((tf - t0)/4, 10 spacing): the perturbation is exactly zero
    outside [t0, tf] and joins with three vanishing derivatives.  Clipping is
    not differentiable, so the spline may overshoot the knot values: the
    bound is its Lebesgue constant (about 1.55 for uniform knots) times
    `amplitude`; the tests check 1.5 `amplitude`.
    """
    t0 = traj.t0 if t0 is None else t0
    tf = traj.tf if tf is None else tf
    if t0 is None or tf is None:
        raise ValueError(f"trajectory '{traj.name}' has no known t0/tf; pass them to with_noise")
    t0, tf = _interval(t0, tf)
    if not spacing > 0:
        raise ValueError("spacing must be positive")
    amplitude = np.broadcast_to(np.asarray(amplitude, float), (traj.dim,))
    knots = np.linspace(t0, tf, max(int(round((tf - t0) / spacing)), 3) + 1)
    values = np.random.default_rng(seed).uniform(-1, 1, (traj.dim, knots.size))
    values *= amplitude[:, None]
    t = traj.t
    # A clamped argument keeps the spline within its knots, whatever
    # extrapolation CasADi would use.
    tc = ca.fmin(ca.fmax(t, t0), tf)
    base = re.sub(r"\W", "_", traj.name)
    noise = ca.vertcat(
        *[ca.interpolant(f"{base}_noise{i}", "bspline", [knots], values[i])(tc) for i in range(traj.dim)]
    )
    h = min(0.25 * (tf - t0), 10 * spacing)
    window = composite_step(t, t0, t0 + h) * (1 - composite_step(t, tf - h, tf))
    # Unknown limits of traj stay unknown: its motion may extend anywhere.
    known = traj.t0 is not None and traj.tf is not None
    return Trajectory(
        traj.expr + window * noise,
        t,
        t0=min(traj.t0, t0) if known else None,
        tf=max(traj.tf, tf) if known else None,
        name=f"{traj.name}+noise",
    )
