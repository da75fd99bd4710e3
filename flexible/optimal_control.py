"""The optimal-control baseline: the servo constraint relaxed to a tracking cost, solved by IPOPT (CasADi).

The route of the optimal-control literature for underactuated flexible
systems: keep the semi-discrete model (:func:`flexible.diagnostics.bar_matrices`)
as a dynamic constraint, transcribe it in time with the trapezoidal rule, and
minimise

    w * int (H q - gamma)^2 dt + eps * int u^2 dt

over the whole horizon.  Because the horizon is optimised at once, the
solution is not caught by the unstable internal dynamics that ruin the
forward integration of :mod:`flexible.sequential` — it picks the bounded,
non-causal inverse — but it tracks only approximately (the weights trade
tracking error against effort) and solves one large NLP (here a QP) instead
of marching.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from flexible.diagnostics import bar_matrices


def ocp_bar(p, discretisation, displacement, times, EA=1.0, rhoA=1.0, L=1.0, weight=1e6, effort=1e-4,
            rest_at_end=True):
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
    opti.subject_to(Md @ (V[:, 1:] - V[:, :-1]) == h / 2 * (-Kd @ (Q[:, 1:] + Q[:, :-1])
                                                          + Bd @ (U[:, 1:] + U[:, :-1])))
    if rest_at_end:
        opti.subject_to(V[:, -1] == 0)
        # at rest again, the bar has moved rigidly by the final displacement: H q = gamma and K q = 0
        opti.subject_to(Kd @ Q[:, -1] == 0)
        opti.subject_to(ca.DM(H) @ Q[:, -1] == float(g[-1]))
    miss = ca.DM(H) @ Q - ca.DM(g).T
    opti.minimize(weight * h * ca.sumsqr(miss) + effort * h * ca.sumsqr(U))
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-12})
    try:
        sol = opti.solve()
        status = "Solve_Succeeded"
    except RuntimeError:            # report the last iterate with its status rather than nothing
        sol = opti.debug
        status = opti.stats().get("return_status", "failed")
    u = np.asarray(sol.value(U)).ravel()
    track = np.abs(np.asarray(sol.value(miss)).ravel()).max()
    return u, {"runtime_s": time.perf_counter() - t_wall, "tracking_error": float(track),
               "variables": 2 * n * N + N, "status": status}
