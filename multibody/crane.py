"""The planar overhead crane of Ex. 3.11, 3.17 and 3.22: a discrete underactuated system, solved and diagnosed.

A trolley (mass 1, position ``s``) runs on a rail; a pulley (radius 1,
inertia 1) on it winds a massless rope of length ``l`` that carries the
load (mass 1) at ``(x, z)``, ``z`` pointing down, ``g = 1``.  The actuation
``f = (F, M)`` is the force on the trolley and the torque on the pulley; the
servo constraint prescribes the load's path ``(gamma_x, gamma_z)``.

* **Redundant coordinates** ``q = (s, l, x, z)`` (3.64)-(3.66): ``M = I``,
  ``B_f`` picks ``s, l``, ``H`` picks ``x, z``, so
  ``rank(H M^-1 B_f^T) = 0``: tangential, index 5.
* **Generalised coordinates** ``q = (s, l, phi)`` (3.67)-(3.69): the mass
  matrix couples them, ``rank(H M^-1 B_f^T) = 1``: mixed.

The inverse is flat (the load's path is a flat output): the rope pulls the
load along ``g - a``, which fixes the multiplier ``lambda = (1 - z'')/z``,
the trolley ``s = x + x'' / lambda`` and the rope length; the actuation then
follows from the trolley and pulley equations and needs the load path's
fourth derivatives — which CasADi's AD provides exactly.  A forward
simulation in generalised coordinates driven by that actuation (the test)
closes the loop.
"""

from __future__ import annotations

import casadi as ca
import numpy as np


def _lagrangian_terms():
    """Kinetic energy in generalised coordinates and its mass matrix, as CasADi expressions."""
    q, qd = ca.SX.sym("q", 3), ca.SX.sym("qd", 3)
    s, l, phi = q[0], q[1], q[2]
    x, z = s + l * ca.sin(phi), l * ca.cos(phi)
    xd, zd = ca.jtimes(x, q, qd), ca.jtimes(z, q, qd)
    # trolley, pulley (J = r = 1, so its rate is l'), load
    T = 0.5 * (qd[0] ** 2 + qd[1] ** 2 + xd ** 2 + zd ** 2)
    V = -z                                   # g = 1 along +z
    return q, qd, T, V, ca.vertcat(x, z)


def generalised_model():
    """CasADi functions of the crane in ``q = (s, l, phi)``: mass matrix, the rest of the forces, load position."""
    q, qd, T, V, load = _lagrangian_terms()
    M = ca.hessian(T, qd)[0]
    # M q'' = f_rest + B_f^T f with f_rest = dT/dq - d/dt(dT/dqd)|_{q''=0} - dV/dq
    p = ca.gradient(T, qd)
    f_rest = ca.gradient(T, q) - ca.jtimes(p, q, qd) - ca.gradient(V, q)
    return (ca.Function("M", [q], [M]), ca.Function("f_rest", [q, qd], [f_rest]),
            ca.Function("load", [q], [load]), ca.Function("H", [q], [ca.jacobian(load, q)]))


def realisation(coordinates, q=None):
    """``rank(H M^-1 B_f^T)`` and the class of Tab. 3.1 for the crane.

    Parameters
    ----------
    coordinates : {"redundant", "generalised"}
    q : array_like, optional
        Configuration ``(s, l, phi)`` for the generalised coordinates
        (default: rope of length 1, hanging at 0.3 rad).

    Returns
    -------
    rank : int
    realisation : str
    """
    if coordinates == "redundant":
        M, B, H = np.eye(4), np.eye(4)[:2], np.eye(4)[2:]
    elif coordinates == "generalised":
        Mf, _, _, Hf = generalised_model()
        q = np.array([0.0, 1.0, 0.3]) if q is None else np.asarray(q, float)
        M, H, B = np.asarray(Mf(q)), np.asarray(Hf(q)), np.eye(3)[:2]
    else:
        raise ValueError(f"coordinates must be 'redundant' or 'generalised' (got {coordinates!r})")
    P = H @ np.linalg.solve(M, B.T)
    rank = int(np.linalg.matrix_rank(P, tol=1e-10 * max(1.0, np.abs(P).max())))
    return rank, "orthogonal" if rank == 2 else ("tangential" if rank == 0 else "mixed")


def inverse(trajectory, times):
    """Flat inverse of the crane: trolley, rope and actuation for a prescribed load path.

    Parameters
    ----------
    trajectory : ffcontrol.trajectories.Trajectory
        Load position ``(x, z)`` (``z`` down, ``z > 0`` below the rail).
    times : ndarray

    Returns
    -------
    dict
        ``s, l, phi, lam`` (rope force per length), ``F`` (force on the
        trolley), ``M`` (torque on the pulley), each (N,); ``derivatives``:
        the order of the path's derivatives used (4: the index-5 DAE of
        (3.64) needs them).
    """
    t = trajectory.t
    x, z = trajectory.expr[0], trajectory.expr[1]

    def d(e, k=1):
        for _ in range(k):
            e = ca.jacobian(e, t)
        return e

    lam = (1 - d(z, 2)) / z                   # z'' + lam z - 1 = 0
    s = x + d(x, 2) / lam                     # x'' + lam (x - s) = 0
    l = ca.sqrt((x - s) ** 2 + z ** 2)
    F = d(s, 2) + lam * (s - x)               # (3.31)_1
    M = d(l, 2) - lam * l                     # (3.31)_2
    phi = ca.atan2(x - s, z)
    f = ca.Function("crane_inverse", [t], [s, l, phi, lam, F, M])
    out = [np.asarray(v).ravel() for v in f.map(len(times))(np.asarray(times, float)[None, :])]
    if np.any(out[3] <= 0):
        j = int(np.argmax(out[3] <= 0))
        raise ValueError(f"crane: the rope goes slack at t = {times[j]:.4g} s (the load would need to fall "
                         f"faster than gravity)")
    return dict(s=out[0], l=out[1], phi=out[2], lam=out[3], F=out[4], M=out[5], derivatives=4)


def simulate(times, F, M, q0, qd0, rtol=1e-10):
    """Forward simulation in generalised coordinates driven by ``F(t)``, ``M(t)`` (linear interpolation)."""
    from scipy.integrate import solve_ivp
    Mf, rest, load, _ = generalised_model()

    def rhs(t, y):
        q, qd = y[:3], y[3:]
        u = np.array([np.interp(t, times, F), np.interp(t, times, M), 0.0])
        acc = np.linalg.solve(np.asarray(Mf(q)), np.asarray(rest(q, qd)).ravel() + u)
        return np.concatenate([qd, acc])

    sol = solve_ivp(rhs, (times[0], times[-1]), np.concatenate([q0, qd0]), t_eval=times, method="DOP853",
                    rtol=rtol, atol=rtol * 1e-2, max_step=float(times[1] - times[0]))
    return np.asarray(load.map(len(sol.t))(sol.y[:3])).T, sol.y[:3].T
