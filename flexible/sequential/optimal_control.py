"""The optimal-control baseline: the servo constraint relaxed to a tracking cost, solved by IPOPT (CasADi).

The route of the optimal-control literature for underactuated flexible
systems: keep the semi-discrete model (:func:`flexible.sequential.diagnostics.bar_matrices`)
as a dynamic constraint, transcribe it in time with the trapezoidal rule, and
minimise

    w * int (H q - gamma)^2 dt + eps * int u^2 dt

over the whole horizon.  Because the horizon is optimised at once, the
solution is not caught by the unstable internal dynamics that ruin the
forward integration of :mod:`flexible.sequential.dae` — it picks the bounded,
non-causal inverse — but it tracks only approximately (the weights trade
tracking error against effort) and solves one large NLP (here a QP) instead
of marching.

:func:`ocp_bar` does this for the linear bar, :func:`ocp_string` for the
geometrically exact string (the semi-discrete model of
:func:`flexible.sequential.dae.sequential_string`, a nonlinear program).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from flexible.sequential.diagnostics import bar_matrices


def _solve(opti):
    """IPOPT's solution and status; a failed solve reports its last iterate rather than nothing."""
    try:
        return opti.solve(), "Solve_Succeeded"
    except RuntimeError:
        return opti.debug, opti.stats().get("return_status", "failed")


def ocp_bar(p, discretisation, displacement, times, EA=1.0, rhoA=1.0, L=1.0, weight=1e6, effort=1e-4, rest_at_end=True):
    """Actuation of the semi-discrete bar by direct transcription and IPOPT.

    Parameters
    ----------
    p : int
        Elements or basis functions of the space discretisation.
    discretisation : {"lumped", "consistent", "trigonometric"}
    displacement : callable
        ``displacement(times) -> (u, u', u'')``: the prescribed displacement
        of ``s = L`` (only ``u`` is used).
    times : ndarray
        Uniform time grid starting at rest.
    EA, rhoA, L : float
        Axial stiffness [N], mass per unit length [kg/m] and length [m] of the bar.
    weight, effort : float
        Weights of the tracking error and of the actuation in the cost.
    rest_at_end : bool
        Require rest at the end of the window (velocities zero, the bar
        moved rigidly with the end).  Without it the optimum stops actuating
        one travel time before the end, where the force no longer reaches
        the tracked point inside the window, and leaves the bar vibrating.

    Returns
    -------
    u : ndarray (N,)
        Force applied at ``s = 0``.
    info : dict
        ``runtime_s``, ``tracking_error`` (max |H q - gamma|), ``variables``,
        ``status`` (IPOPT's return status).
    """
    t_wall = time.perf_counter()
    M, K, B, H = bar_matrices(p, discretisation, EA, rhoA, L)
    n, N = len(M), len(times)
    h = float(times[1] - times[0])
    g, _, _ = displacement(times)
    opti = ca.Opti()
    Q, V, U = opti.variable(n, N), opti.variable(n, N), opti.variable(1, N)
    opti.subject_to(Q[:, 0] == 0)
    opti.subject_to(V[:, 0] == 0)
    Md, Kd, Bd = ca.DM(M), ca.DM(K), ca.DM(B.T)
    # trapezoidal rule for q' = v and M v' = -K q + B^T u, all steps at once
    opti.subject_to(Q[:, 1:] - Q[:, :-1] == h / 2 * (V[:, 1:] + V[:, :-1]))
    opti.subject_to(Md @ (V[:, 1:] - V[:, :-1]) == h / 2 * (-Kd @ (Q[:, 1:] + Q[:, :-1]) + Bd @ (U[:, 1:] + U[:, :-1])))
    if rest_at_end:
        opti.subject_to(V[:, -1] == 0)
        # at rest again, the bar has moved rigidly by the final displacement: H q = gamma and K q = 0
        opti.subject_to(Kd @ Q[:, -1] == 0)
        opti.subject_to(ca.DM(H) @ Q[:, -1] == float(g[-1]))
    miss = ca.DM(H) @ Q - ca.DM(g).T
    opti.minimize(weight * h * ca.sumsqr(miss) + effort * h * ca.sumsqr(U))
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-12})
    sol, status = _solve(opti)
    u = np.asarray(sol.value(U)).ravel()
    track = np.abs(np.asarray(sol.value(miss)).ravel()).max()
    return u, {
        "runtime_s": time.perf_counter() - t_wall,
        "tracking_error": float(track),
        "variables": 2 * n * N + N,
        "status": status,
    }


def string_internal_force(model, n_elements):
    """The semi-discrete internal force of a string as a CasADi function (that of
    :func:`flexible.semidiscrete.internal_force`).

    Linear elements carry one contact force each, ``n_e = N(v_e) p_e / v_e`` with
    ``p_e`` the element's slope and ``v_e = |p_e|``; it acts on node ``e`` with
    ``-n_e`` and on node ``e + 1`` with ``+n_e`` (the sign of ``internal_force``:
    ``M q'' = -F + loads``).

    Parameters
    ----------
    model : flexible.models.string.String
        Any law: its tension as a CasADi expression
        (:meth:`flexible.models.laws.StringLaw.tension_expression`).
    n_elements : int

    Returns
    -------
    casadi.Function
        ``F(x)``: nodal positions ``x`` ((n_elements + 1) d, nodes major) to nodal forces, same layout.
    """
    d, nn = model.n_fields, int(n_elements) + 1
    x = ca.SX.sym("x", nn * d)
    X = ca.reshape(x, d, nn)  # column j = node j
    P = (X[:, 1:] - X[:, :-1]) / (model.length / n_elements)
    v = ca.sqrt(ca.sum1(P**2))
    law = model.constitutive_law
    N = law.tension_expression(v, ca)
    if N is None:  # a tension with a condition in it: CasADi differentiates the energy itself
        w = ca.SX.sym("v", v.shape)
        N = ca.substitute(ca.jacobian(ca.sum2(law.energy(w)), w), w, v)
    n = P * ca.repmat(N / v, d, 1)  # (d, n_elements): contact force of each element
    Z = ca.SX.zeros(d, 1)
    F = ca.horzcat(Z, n) - ca.horzcat(n, Z)
    return ca.Function("string_internal_force", [x], [ca.reshape(F, nn * d, 1)])


def ocp_string(model, n_elements, servo, times, X0, weight=1e6, effort=1e-4, rest_at_end=True, guess=None):
    """Actuation of the semi-discrete geometrically exact string by direct transcription and IPOPT.

    The model is that of :func:`flexible.sequential.dae.sequential_string`:
    linear elements, consistent masses plus the end mass at ``s = L``, the
    consistent body force and end load, and the internal force of
    :func:`flexible.semidiscrete.internal_force` (one tension ``N(v) x_s / v``
    per element, written here in CasADi).  Trapezoidal rule in time; the cost
    is ``w * int |x(L) - gamma|^2 dt + eps * int |u|^2 dt``.

    Parameters
    ----------
    model : flexible.models.string.String
    n_elements : int
        Linear elements along ``s``.
    servo : ffcontrol.trajectories.Trajectory
        Prescribed position of ``s = L``.
    times : ndarray
        Uniform time grid starting at rest.
    X0 : ndarray (n_elements + 1, d)
        Static equilibrium at ``times[0]`` (:func:`flexible.semidiscrete.static_equilibrium`), the rest state.
    weight, effort : float
        Weights of the tracking error and of the actuation in the cost.
    rest_at_end : bool
        Require rest at the end of the window: velocities zero, static
        equilibrium (accelerations zero) with ``x(L)`` at the final
        prescribed position.  The start is a rest state in any case
        (``X0``, zero velocities and the force that holds it).
    guess : (ndarray, ndarray, ndarray), optional
        IPOPT's starting point: nodal positions and velocities, each
        (N, n_elements + 1, d), and the actuation (N, d) — e.g. ``(plan.x,
        plan.v, plan.u)`` of a space-time plan on the same mesh.  Default: the
        rest state carried rigidly along the path (see Notes).

    Returns
    -------
    u : ndarray (N, d)
        Force applied at ``s = 0`` (the project's sign: what the actuator applies).
    info : dict
        ``runtime_s``, ``tracking_error`` (max ``|x(L) - gamma|`` over the time nodes), ``variables``,
        ``status`` (IPOPT's return status), ``iterations``, ``objective``.

    Notes
    -----
    IPOPT starts from the rest state translated rigidly along the path,
    ``x_i(t) = X0_i - X0_n + gamma(t)``, with the force that would carry the
    rope as a rigid body, ``u = m_total (gamma'' - g) - eta``.
    """
    t_wall = time.perf_counter()
    f_int = string_internal_force(model, n_elements)
    times = np.asarray(times, float)
    d, ne, N = model.n_fields, int(n_elements), len(times)
    nn = ne + 1
    n = nn * d
    if N < 2 or not np.allclose(np.diff(times), times[1] - times[0], rtol=1e-9, atol=0):
        raise ValueError("ocp_string needs a uniform time grid of at least two nodes")
    h = float(times[1] - times[0])
    X0 = np.asarray(X0, float)
    if X0.shape != (nn, d):
        raise ValueError(f"X0 must have shape ({nn}, {d}) (got {X0.shape})")

    from flexible.semidiscrete import external_force
    from flexible.sequential.dae import consistent_mass

    # the semi-discrete model of sequential_string: consistent masses with the end mass, consistent loads
    Md = ca.sparsify(ca.DM(consistent_mass(model, ne)))
    s = np.linspace(0.0, model.length, nn)
    Ext = ca.DM(np.stack([external_force(model, s, tt).ravel() for tt in times], axis=1))

    f_int = f_int.map(N)  # all time nodes at once
    Bt = ca.DM.zeros(n, d)
    Bt[:d, :] = ca.DM.eye(d)

    gamma = servo.position(times)  # (N, d)
    opti = ca.Opti()
    Q, V, U = opti.variable(n, N), opti.variable(n, N), opti.variable(d, N)
    R = -f_int(Q) + Ext + Bt @ U  # M q'' at every time node
    opti.subject_to(Q[:, 0] == X0.ravel())
    opti.subject_to(V[:, 0] == 0)
    opti.subject_to(R[:d, 0] == 0)  # at rest: the force holds the rope still (the other
    # rows hold already, X0 being an equilibrium)
    opti.subject_to(Q[:, 1:] - Q[:, :-1] == h / 2 * (V[:, 1:] + V[:, :-1]))
    opti.subject_to(Md @ (V[:, 1:] - V[:, :-1]) == h / 2 * (R[:, 1:] + R[:, :-1]))
    if rest_at_end:
        opti.subject_to(V[:, -1] == 0)
        opti.subject_to(R[:, -1] == 0)
        opti.subject_to(Q[-d:, -1] == gamma[-1])
    miss = Q[-d:, :] - ca.DM(gamma.T)
    opti.minimize(weight * h * ca.sumsqr(miss) + effort * h * ca.sumsqr(U))

    if guess is None:  # the rest state carried rigidly along the path
        Xg = X0[None, :, :] + (gamma - X0[-1])[:, None, :]
        Vg = np.repeat(servo.velocity(times)[:, None, :], nn, axis=1)
        ug = model.total_mass() * (servo.acceleration(times) - np.asarray(model.gravity)[None, :]) - model.end.force(
            times, d
        )
    else:
        Xg, Vg, ug = (np.asarray(a, float) for a in guess)
        if Xg.shape != (N, nn, d) or Vg.shape != (N, nn, d) or ug.shape != (N, d):
            raise ValueError(f"guess must be positions and velocities ({N}, {nn}, {d}) and the actuation ({N}, {d})")
    opti.set_initial(Q, Xg.reshape(N, n).T)
    opti.set_initial(V, Vg.reshape(N, n).T)
    opti.set_initial(U, ug.T)
    # MUMPS' own scaling and weighted-matching permutation wreck the banded structure of this KKT system
    # (20 x 60: 0.5 s per iteration and no convergence in 500, against 7 iterations in 0.4 s without)
    opti.solver(
        "ipopt",
        {"print_time": False},
        {
            "print_level": 0,
            "sb": "yes",
            "tol": 1e-10,
            "max_iter": 500,
            "mumps_scaling": 0,
            "mumps_permuting_scaling": 0,
        },
    )
    sol, status = _solve(opti)
    u = np.asarray(sol.value(U)).reshape(d, N).T
    track = np.linalg.norm(np.asarray(sol.value(miss)).reshape(d, N), axis=0).max()
    return u, {
        "runtime_s": time.perf_counter() - t_wall,
        "tracking_error": float(track),
        "variables": 2 * n * N + d * N,
        "status": status,
        "iterations": int(opti.stats().get("iter_count", -1)),
        "objective": float(sol.value(opti.f)),
    }
