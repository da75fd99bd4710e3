"""The planar overhead crane of Ex. 3.11, 3.17 and 3.22: a discrete underactuated system, solved and diagnosed.

A trolley (mass ``m1``, position ``s``) runs on a rail; a pulley (radius
``r``, inertia ``J``) on it winds a massless rope of length ``l`` that
carries the load (mass ``m2``) at ``(x, z)``, ``z`` pointing down, gravity
``g`` along ``+z``.  The actuation ``f = (F, M)`` is the force on the trolley
and the torque on the pulley; the servo constraint prescribes the load's
path ``(gamma_x, gamma_z)``.  The thesis takes all parameters equal to 1.

* **Redundant coordinates** ``q = (s, l, x, z)`` (3.31), (3.64)-(3.66):
  ``M`` diagonal, ``B_f`` picks ``s, l``, ``H`` picks ``x, z``, so
  ``rank(H M^-1 B_f^T) = 0``: tangential.
* **Generalised coordinates** ``q = (s, l, phi)`` (3.32), (3.67)-(3.69): the
  mass matrix couples them, ``rank(H M^-1 B_f^T) = 1``: mixed.

The inverse is flat (the load's path is a flat output): the rope pulls the
load along ``g - a``, which fixes the multiplier ``lambda = m2 (g - z'') / z``,
the trolley ``s = x + m2 x'' / lambda`` and the rope length; the actuation
then follows from the trolley and pulley equations.  :func:`flat_inverse`
writes this on a jet of symbols ``(gamma, gamma', ...)``, so that the
highest derivative the actuation needs — and with it the differentiation
index — is *computed*, not asserted; CasADi's AD then evaluates it exactly.

:func:`extended_residual` is the index reduction by minimal extension of
Ex. 3.22 (the servo constraint's second derivative with the dummies
``xi = (x'', z'')``), integrated in time by :func:`flexible.sequential.bdf.bdf_dae` as
the sequential route; :func:`simulate` is the forward check in the other
(generalised) coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

JET = 7  # symbols gamma .. gamma^(6): more than any actuation here needs


@dataclass(frozen=True)
class CraneParameters:
    """Masses, pulley and gravity of the crane (the thesis: all 1).

    Attributes
    ----------
    trolley_mass : float
        Mass ``m1`` of the trolley [kg].
    load_mass : float
        Mass ``m2`` of the load [kg].
    pulley_inertia : float
        Inertia ``J`` of the pulley about its axis [kg m^2].
    pulley_radius : float
        Radius ``r`` of the pulley [m].
    gravity : float
        Gravitational acceleration ``g`` along ``+z`` (down) [m/s^2].
    """

    trolley_mass: float = 1.0
    load_mass: float = 1.0
    pulley_inertia: float = 1.0
    pulley_radius: float = 1.0
    gravity: float = 1.0

    @property
    def rope_inertia(self):
        """The pulley's inertia seen by the rope length, ``J / r^2``."""
        return self.pulley_inertia / self.pulley_radius**2


def generalised_model(p=CraneParameters()):
    """CasADi functions of the crane in ``q = (s, l, phi)``: mass matrix, the other forces, load position, ``H``.

    ``M q'' = f_rest + (F, M / r, 0)`` with ``f_rest = dT/dq - d/dt(dT/dqd)|_{q''=0} - dV/dq``
    from the Lagrangian (3.32).

    Parameters
    ----------
    p : CraneParameters, optional
        The crane's parameters.

    Returns
    -------
    M : casadi.Function
        ``q -> M(q)``, the (3, 3) mass matrix.
    f_rest : casadi.Function
        ``(q, qd) -> f_rest``, shape (3,).
    load : casadi.Function
        ``q -> (x, z)``, the load's position.
    H : casadi.Function
        ``q -> d(x, z)/dq``, shape (2, 3).
    """
    q, qd = ca.SX.sym("q", 3), ca.SX.sym("qd", 3)
    s, l, phi = q[0], q[1], q[2]
    x, z = s + l * ca.sin(phi), l * ca.cos(phi)
    xd, zd = ca.jtimes(x, q, qd), ca.jtimes(z, q, qd)
    T = 0.5 * (p.trolley_mass * qd[0] ** 2 + p.rope_inertia * qd[1] ** 2 + p.load_mass * (xd**2 + zd**2))
    V = -p.load_mass * p.gravity * z
    M = ca.hessian(T, qd)[0]
    mom = ca.gradient(T, qd)
    f_rest = ca.gradient(T, q) - ca.jtimes(mom, q, qd) - ca.gradient(V, q)
    load = ca.vertcat(x, z)
    return (
        ca.Function("M", [q], [M]),
        ca.Function("f_rest", [q, qd], [f_rest]),
        ca.Function("load", [q], [load]),
        ca.Function("H", [q], [ca.jacobian(load, q)]),
    )


def realisation(coordinates, q=None, p=CraneParameters()):
    """``rank(H M^-1 B_f^T)`` and the class of Tab. 3.1 for the crane.

    Parameters
    ----------
    coordinates : {"redundant", "generalised"}
        ``q = (s, l, x, z)`` or ``q = (s, l, phi)``.
    q : array_like, optional
        Configuration ``(s, l, phi)`` for the generalised coordinates
        (default: rope of length 1, hanging at 0.3 rad).
    p : CraneParameters, optional
        The crane's parameters.

    Returns
    -------
    rank : int
        ``rank(H M^-1 B_f^T)``, 0 to 2.
    realisation : {"tangential", "mixed", "orthogonal"}
        The class of Tab. 3.1.

    Raises
    ------
    ValueError
        Unknown ``coordinates``.
    """
    if coordinates == "redundant":
        M = np.diag([p.trolley_mass, p.rope_inertia, p.load_mass, p.load_mass])
        B, H = np.eye(4)[:2], np.eye(4)[2:]
    elif coordinates == "generalised":
        Mf, _, _, Hf = generalised_model(p)
        q = np.array([0.0, 1.0, 0.3]) if q is None else np.asarray(q, float)
        M, H, B = np.asarray(Mf(q)), np.asarray(Hf(q)), np.eye(3)[:2]
    else:
        raise ValueError(f"coordinates must be 'redundant' or 'generalised' (got {coordinates!r})")
    P = H @ np.linalg.solve(M, B.T)
    rank = int(np.linalg.matrix_rank(P, tol=1e-10 * max(1.0, np.abs(P).max())))
    return rank, "orthogonal" if rank == 2 else ("tangential" if rank == 0 else "mixed")


def flat_inverse(p=CraneParameters()):
    """The flat inverse on a jet of the load path, and the derivative order it needs.

    Parameters
    ----------
    p : CraneParameters, optional
        The crane's parameters.

    Returns
    -------
    function : casadi.Function
        ``(jx, jz) -> (s, l, phi, lam, F, M)`` where ``jx, jz`` hold the load
        path's components and their first ``JET - 1`` derivatives.
    order : int
        The highest derivative of the path that ``F`` or ``M`` depends on
        (4: the DAE (3.64) has differentiation index 5, since ``f`` itself
        must be differentiated once more to make it an ODE, cf. Ex. 3.16).
    """
    jx, jz = ca.SX.sym("jx", JET), ca.SX.sym("jz", JET)

    def D(e):
        # total time derivative on the jet: d/dt gamma^(k) = gamma^(k+1)
        shift = lambda j: ca.vertcat(j[1:], 0)
        return ca.jtimes(e, jx, shift(jx)) + ca.jtimes(e, jz, shift(jz))

    x, z = jx[0], jz[0]
    lam = p.load_mass * (p.gravity - jz[2]) / z  # m2 z'' + lam z - m2 g = 0
    s = x + p.load_mass * jx[2] / lam  # m2 x'' + lam (x - s) = 0
    l = ca.sqrt((x - s) ** 2 + z**2)
    F = p.trolley_mass * D(D(s)) + lam * (s - x)  # (3.31)_1
    M = p.pulley_radius * (p.rope_inertia * D(D(l)) - lam * l)  # (3.31)_2, torque = r * rope force
    order = max(k for k in range(JET) if ca.depends_on(ca.vertcat(F, M), ca.vertcat(jx[k], jz[k])))
    if order >= JET - 1:
        raise AssertionError("the jet is too short for the crane's inverse")
    phi = ca.atan2(x - s, z)
    return ca.Function("crane_inverse", [jx, jz], [s, l, phi, lam, F, M]), order


def inverse(trajectory, times, p=CraneParameters()):
    """Flat inverse of the crane: trolley, rope and actuation for a prescribed load path.

    Parameters
    ----------
    trajectory : ffcontrol.trajectories.Trajectory
        Load position ``(x, z)`` (``z`` down, ``z > 0`` below the rail).
    times : ndarray (N,)
        Instants [s].
    p : CraneParameters, optional
        The crane's parameters.

    Returns
    -------
    dict
        ``s, l, phi, lam`` (rope force per length), ``F`` (force on the
        trolley), ``M`` (torque on the pulley), each (N,); ``derivatives``:
        the order of the path's derivatives used; ``index``: the
        differentiation index of (3.64), ``derivatives + 1``.

    Raises
    ------
    ValueError
        The rope would go slack (``lambda <= 0``: the load would have to
        fall faster than gravity) or the load reaches the rail.
    """
    f, order = flat_inverse(p)
    times = np.asarray(times, float)
    jet = np.zeros((len(times), JET, 2))
    jet[:, : order + 1] = trajectory.derivatives(times, order)
    if np.any(jet[:, 0, 1] <= 0):
        j = int(np.argmax(jet[:, 0, 1] <= 0))
        raise ValueError(f"crane: the load reaches the rail at t = {times[j]:.4g} s (it must stay below it)")
    out = [np.asarray(v).ravel() for v in f.map(len(times))(jet[:, :, 0].T, jet[:, :, 1].T)]
    if np.any(out[3] <= 0):
        j = int(np.argmax(out[3] <= 0))
        raise ValueError(
            f"crane: the rope goes slack at t = {times[j]:.4g} s (the load would need to fall faster than gravity)"
        )
    return dict(s=out[0], l=out[1], phi=out[2], lam=out[3], F=out[4], M=out[5], derivatives=order, index=order + 1)


def extended_residual(trajectory, p=CraneParameters(), extended=True):
    """The servo-constrained crane (3.64) in redundant coordinates as a residual for BDF2.

    The residual is what :func:`flexible.sequential.bdf.bdf_dae` integrates.

    Parameters
    ----------
    trajectory : ffcontrol.trajectories.Trajectory
        Load path ``(x, z)``, ``z`` down.
    p : CraneParameters, optional
        The crane's parameters.
    extended : bool
        True: the minimal extension of Ex. 3.22 — the system augmented by
        ``D_t^2 h = 0`` with the dummies ``xi = (x'', z'')`` replacing the
        load's accelerations, index 3, so ``lambda = m2 (g - xi_2) / z``
        (3.78) is algebraic.  False: (3.64) as it stands, index 5.

    Returns
    -------
    residual : casadi.Function
        ``(t, q, q', q'', w) -> R`` with ``q = (s, l, x, z)`` and the
        algebraic unknowns ``w = (lambda, F, M[, xi_1, xi_2])``.
    n_algebraic : int
        Number of algebraic unknowns: 5 extended, 3 otherwise.
    """
    t = ca.SX.sym("t")
    q, qd, qdd = ca.SX.sym("q", 4), ca.SX.sym("qd", 4), ca.SX.sym("qdd", 4)
    na = 5 if extended else 3
    w = ca.SX.sym("w", na)
    s, l, x, z = q[0], q[1], q[2], q[3]
    lam, F, M = w[0], w[1], w[2]
    gamma = ca.substitute(trajectory.expr, trajectory.t, t)
    acc = ca.vertcat(w[3], w[4]) if extended else qdd[2:]
    R = [
        p.trolley_mass * qdd[0] + lam * (s - x) - F,
        p.rope_inertia * qdd[1] - lam * l - M / p.pulley_radius,
        p.load_mass * acc[0] + lam * (x - s),
        p.load_mass * acc[1] + lam * z - p.load_mass * p.gravity,
        0.5 * ((x - s) ** 2 + z**2 - l**2),
        x - gamma[0],
        z - gamma[1],
    ]
    if extended:
        dd = ca.jacobian(ca.jacobian(gamma, t), t)
        R += [w[3] - dd[0], w[4] - dd[1]]
    return ca.Function("crane_dae", [t, q, qd, qdd, w], [ca.vertcat(*R)]), na


def simulate(times, F, M, q0, qd0, p=CraneParameters(), rtol=1e-10):
    """Forward simulation in generalised coordinates driven by ``F(t)``, ``M(t)`` (linear interpolation).

    Parameters
    ----------
    times : ndarray (N,)
        Instants of the actuation samples and of the output [s]; the first interval bounds
        the integrator's step.
    F, M : ndarray (N,)
        Force on the trolley [N] and torque on the pulley [N m] at ``times``.
    q0, qd0 : array_like, shape (3,)
        Initial ``(s, l, phi)`` and its rates.
    p : CraneParameters, optional
        The crane's parameters.
    rtol : float, optional
        Relative tolerance of the DOP853 integrator (the absolute one is a hundredth of it).

    Returns
    -------
    load : ndarray (N, 2)
        Simulated ``(x, z)`` at ``times``.
    q : ndarray (N, 3)
        ``(s, l, phi)``.

    Raises
    ------
    RuntimeError
        The integrator stopped before the end.
    """
    from scipy.integrate import solve_ivp

    Mf, rest, load, _ = generalised_model(p)
    # the state's rate in one CasADi call: the integrator asks for it some 10^4 times, and each call
    # costs far more in its Python wrapping than in its arithmetic
    y, u = ca.SX.sym("y", 6), ca.SX.sym("u", 3)
    ode = ca.Function("crane_ode", [y, u], [ca.vertcat(y[3:], ca.solve(Mf(y[:3]), rest(y[:3], y[3:]) + u))])

    def rhs(t, y):
        u = [np.interp(t, times, F), np.interp(t, times, M) / p.pulley_radius, 0.0]
        return np.array(ca.densify(ode(y, u)).nonzeros())

    sol = solve_ivp(
        rhs,
        (times[0], times[-1]),
        np.concatenate([q0, qd0]),
        t_eval=times,
        method="DOP853",
        rtol=rtol,
        atol=rtol * 1e-2,
        max_step=float(times[1] - times[0]),
    )
    if sol.status != 0 or sol.y.shape[1] != len(times):
        raise RuntimeError(f"crane: the forward simulation stopped at t = {sol.t[-1]:.4g} s ({sol.message})")
    return np.asarray(load.map(len(sol.t))(sol.y[:3])).T, sol.y[:3].T
