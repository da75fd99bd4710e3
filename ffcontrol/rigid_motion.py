"""The prescribed rest-to-rest motion of a rigid frame: one implementation for every kind that moves a pose.

A frame (a body's centre and directors, a beam's tip and its cross-section) starts at a point with an
orientation ``R0``, turns by ``angle y(t)`` about a fixed world axis through a centre, and translates by
``displacement y_tr(t)``:

    x(t) = c + Rot(n, angle y(t)) (x0 - c) + y_tr(t) displacement,    R(t) = Rot(n, angle y(t)) R0.

Without a centre the frame turns about its own point (the rigid body of Ex. 5.3, thesis (5.11)); with a
centre the point travels on an arc (4.104), and with a displacement along the axis on a helix.
:func:`frame_motion` returns the position with the directors (12 components) or with the rotation
vector ``psi`` of ``R(t)`` (6 components, ``R = exp(psi x)``), whose derivatives are exact by AD.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ffcontrol.time_profiles import _profile
from ffcontrol.trajectory import Trajectory

FORMS = ("directors", "rotation_vector")
#: the largest rotation from identity a rotation-vector path may reach [rad]: psi is singular at a full turn
ROTATION_LIMIT = 1.9 * np.pi


def rotation(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues' formula) by a CasADi angle.

    Parameters
    ----------
    axis : array_like, shape (3,)
        The axis; it is normalised.
    angle : casadi.SX or float
        The angle [rad].

    Returns
    -------
    casadi.SX or casadi.DM, shape (3, 3)
    """
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    K = ca.DM([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return ca.DM.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * (K @ K)


def quaternion(R):
    """The unit quaternion ``(w, x, y, z)`` of a rotation matrix, with ``w >= 0`` (Shepperd's method).

    Parameters
    ----------
    R : array_like, shape (3, 3)

    Returns
    -------
    ndarray, shape (4,)
    """
    R = np.asarray(R, float)
    trace = np.trace(R)
    # the largest of the four squares is the one to take the root of, for accuracy
    squares = np.array([1 + trace, 1 + 2 * R[0, 0] - trace, 1 + 2 * R[1, 1] - trace, 1 + 2 * R[2, 2] - trace])
    k = int(np.argmax(squares))
    q = np.empty(4)
    q[k] = 0.5 * np.sqrt(squares[k])
    f = 0.25 / q[k]
    if k == 0:
        q[1:] = f * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    elif k == 1:
        q[0], q[2], q[3] = f * (R[2, 1] - R[1, 2]), f * (R[0, 1] + R[1, 0]), f * (R[0, 2] + R[2, 0])
    elif k == 2:
        q[0], q[1], q[3] = f * (R[0, 2] - R[2, 0]), f * (R[0, 1] + R[1, 0]), f * (R[1, 2] + R[2, 1])
    else:
        q[0], q[1], q[2] = f * (R[1, 0] - R[0, 1]), f * (R[0, 2] + R[2, 0]), f * (R[1, 2] + R[2, 1])
    return q if q[0] >= 0 else -q


def _atan_ratio(s2, w):
    """``atan2(sqrt(s2), w) / sqrt(s2)``, smooth at ``s2 = 0`` for ``w > 0`` (the rotation vector's scale)."""
    r2 = s2 / (w * w)
    series = (1 - r2 / 3 + r2**2 / 5 - r2**3 / 7 + r2**4 / 9 - r2**5 / 11) / w
    # the unselected branch is 0/0 at s2 = 0: if_else evaluates only the selected one
    return ca.if_else(ca.logic_and(w > 0, r2 < 1e-3), series, ca.atan2(ca.sqrt(s2), w) / ca.sqrt(s2), True)


def frame_motion(
    start,
    displacement=(0.0, 0.0, 0.0),
    axis=(0.0, 0.0, 1.0),
    angle=0.0,
    center=None,
    orientation=None,
    profile="composite_step",
    translation_profile=None,
    t0=0.0,
    tf=1.0,
    smoothness=3,
    form="directors",
    t=None,
    name=None,
):
    """Rest-to-rest motion of a frame: a turn about a fixed axis (through ``center``) and a translation.

    Parameters
    ----------
    start : array_like, shape (3,)
        The frame's point at rest before the motion [m].
    displacement : array_like, shape (3,)
        Translation added along ``translation_profile`` [m].
    axis : array_like, shape (3,)
        Fixed world axis of the turn.
    angle : float
        Total turn about ``axis`` [rad]; below one full turn for ``form = "rotation_vector"``.
    center : array_like, shape (3,), optional
        A point of the axis: the frame's point turns about it (an arc); None: about the frame's own point.
    orientation : array_like, shape (3, 3), optional
        Initial rotation matrix (columns are the directors); default identity.
    profile : str
        Time profile of the turn (key of :data:`ffcontrol.time_profiles.PROFILES`).
    translation_profile : str, optional
        Time profile of the translation; default ``profile``.
    t0, tf : float
        Start and end of the motion [s].
    smoothness : int
        ``k`` of a polynomial profile.
    form : {"directors", "rotation_vector"}
        12 components ``(x, d1, d2, d3)`` or 6 components ``(x, psi)``.
    t : casadi.SX, optional
        Time symbol; created if None.
    name : str, optional
        The trajectory's name; default ``frame/<profile>``.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        A zero axis, an orientation that is no rotation, an unknown form, or for the rotation vector a turn
        that reaches a full turn away from the start (where ``psi`` is singular).
    """
    t = ca.SX.sym("t") if t is None else t
    start = _vector(start, "start")
    displacement = _vector(displacement, "displacement")
    R0 = np.eye(3) if orientation is None else np.asarray(orientation, float)
    if R0.shape != (3, 3) or not np.allclose(R0.T @ R0, np.eye(3), atol=1e-9) or np.linalg.det(R0) < 0:
        raise ValueError("orientation must be a rotation matrix")
    n = np.asarray(axis, float)
    if n.shape != (3,) or not np.linalg.norm(n) > 0:
        raise ValueError("axis: must be a non-zero 3-vector")
    if form not in FORMS:
        raise ValueError(f"form must be one of {FORMS} (got {form!r})")
    y_rot = _profile(profile, t, t0, tf, smoothness)
    y_tr = _profile(translation_profile or profile, t, t0, tf, smoothness)
    turn = rotation(n, angle * y_rot)
    if center is None:
        x = ca.DM(start) + y_tr * ca.DM(displacement)
    else:
        c = ca.DM(_vector(center, "center"))
        x = c + turn @ (ca.DM(start) - c) + y_tr * ca.DM(displacement)
    name = name or f"frame/{profile}"
    if form == "directors":
        R = turn @ ca.DM(R0)
        return Trajectory(ca.vertcat(x, R[:, 0], R[:, 1], R[:, 2]), t, t0=t0, tf=tf, name=name)
    _check_below_a_full_turn(n, angle, R0)
    return Trajectory(ca.vertcat(x, _rotation_vector(n, angle * y_rot, R0)), t, t0=t0, tf=tf, name=name)


def _check_below_a_full_turn(axis, angle, R0):
    """Refuse a turn whose orientation comes near a full turn from identity, where psi is singular."""
    q0 = quaternion(R0)
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    beta = np.linspace(0.0, angle, 2001)  # the profiles run from 0 to 1
    w = np.cos(beta / 2) * q0[0] - np.sin(beta / 2) * float(n @ q0[1:])
    v = np.cos(beta / 2)[:, None] * q0[1:] + np.sin(beta / 2)[:, None] * (q0[0] * n + np.cross(n, q0[1:]))
    reached = 2 * np.arctan2(np.linalg.norm(v, axis=1), w)
    if reached.max() > ROTATION_LIMIT:
        raise ValueError(
            f"angle: the orientation turns {np.degrees(reached.max()):.0f} deg away from identity, beyond the "
            f"{np.degrees(ROTATION_LIMIT):.0f} deg a rotation vector describes smoothly; split the motion or "
            f"turn the other way"
        )


def _rotation_vector(axis, beta, R0):
    """The rotation vector of ``Rot(axis, beta) R0`` as a CasADi expression of ``beta``."""
    n = np.asarray(axis, float) / np.linalg.norm(axis)
    q0 = quaternion(R0)
    # the composed quaternion q(beta) = (cos beta/2, sin beta/2 n) * q0
    c, s = ca.cos(beta / 2), ca.sin(beta / 2)
    w0, v0 = q0[0], ca.DM(q0[1:])
    nv = ca.DM(n)
    w = c * w0 - s * float(n @ q0[1:])
    v = c * v0 + s * w0 * nv + s * ca.cross(nv, v0)
    # psi = 2 atan2(|v|, w) v / |v|; keep w > 0 (the shorter of the two equal rotations) where it can be
    # kept continuously: the composed rotation passes w = 0 only at a half turn from identity, and the path is
    # refused before it comes near the full turn where psi has no smooth continuation
    return 2 * _atan_ratio(ca.dot(v, v), w) * v


def _vector(value, name):
    value = np.asarray(value, dtype=float).reshape(-1)
    if value.size != 3:
        raise ValueError(f"{name} must have 3 components")
    return value
