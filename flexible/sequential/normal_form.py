"""The inverse of a linear single-input servo-constraint problem through its normal form (Byrnes–Isidori).

For ``M q'' + K q = B^T f``, ``H q = gamma(t)`` in first-order form ``x' = A x
+ b f``, ``gamma = c x`` (:func:`flexible.sequential.diagnostics.state_space`) with
relative degree ``r`` (``c A^k b = 0`` for ``k < r - 1``), the coordinates

    xi  = (c x, c A x, ..., c A^(r-1) x) = (gamma, gamma', ..., gamma^(r-1)),
    eta = N x   with  N b = 0,

split the state into what the servo constraint prescribes and the internal
dynamics ``eta' = N A x`` (3.89), which do not see ``f``.  The actuation is

    f = (gamma^(r) - c A^r x) / (c A^(r-1) b).

So the inverse needs ``r`` derivatives of the prescribed motion (the index is
``r + 1``), taken exactly from the trajectory by AD, and an integration of
the ``n - r`` internal states — none for a flat output (``r = n``), stable,
marginal or unstable according to the transmission zeros.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np
from scipy.linalg import null_space


def normal_form(A, b, c, r):
    """The transformation ``[xi; eta] = T x`` and the internal dynamics ``eta' = A_eta_xi xi + A_eta eta``.

    Parameters
    ----------
    A : ndarray (n, n)
        System matrix of ``x' = A x + b f``.
    b : ndarray (n,) or (n, 1)
        Input vector.
    c : ndarray (n,) or (1, n)
        Output row, ``gamma = c x``.
    r : int
        Relative degree of ``f -> gamma``.

    Returns
    -------
    T : ndarray (n, n)
        Rows: ``c, c A, ..., c A^(r-1)`` (the ``xi``), then a basis of the internal states
        orthogonal to ``b`` and to the first ``r - 1`` of them.
    A_eta_xi : ndarray (n - r, r)
    A_eta : ndarray (n - r, n - r)
        Its eigenvalues are the transmission zeros.
    """
    n = len(A)
    c = np.asarray(c, float).reshape(1, n)
    rows = [c]
    for _ in range(r - 1):
        rows.append(rows[-1] @ A)
    Xi = np.vstack(rows)  # (r, n)
    # eta spans what is orthogonal to b and to the xi rows that are orthogonal to b
    known = np.vstack([b.reshape(1, n), Xi[: r - 1]]) if r > 1 else b.reshape(1, n)
    N = null_space(known).T  # (n - r, n)
    T = np.vstack([Xi, N])
    Ti = np.linalg.inv(T)
    NAT = N @ A @ Ti
    return T, NAT[:, :r], NAT[:, r:]


def _internal_states(A_ex, A_e, trajectory, r, times, substeps):
    """``eta' = A_ex xi(t) + A_e eta`` from rest, RK4 with the exact jet ``xi(t)`` at every stage (one CasADi call)."""
    t = trajectory.t
    rows, e = [trajectory.expr[0]], trajectory.expr[0]
    for _ in range(r - 1):
        e = ca.jacobian(e, t)
        rows.append(e)
    xi = ca.Function("xi", [t], [ca.vertcat(*rows)])
    m = A_e.shape[0]
    eta, t0, h = ca.SX.sym("eta", m), ca.SX.sym("t0"), ca.SX.sym("h")
    Ae, Ax = ca.DM(A_e), ca.DM(A_ex)

    def f(tt, y):
        return Ax @ xi(tt) + Ae @ y

    y, dt = eta, h / substeps
    for j in range(substeps):
        tj = t0 + j * dt
        k1 = f(tj, y)
        k2 = f(tj + dt / 2, y + dt / 2 * k1)
        k3 = f(tj + dt / 2, y + dt / 2 * k2)
        k4 = f(tj + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    run = ca.Function("step", [eta, t0, h], [y]).mapaccum("run", len(times) - 1)
    E = np.asarray(run(np.zeros(m), times[None, :-1], np.diff(times)[None, :]))
    return np.vstack([np.zeros((1, m)), E.T])


def linear_inverse(M, K, B, H, trajectory, times, substeps=8):
    """Actuation and motion of ``M q'' + K q = B^T f``, ``H q = gamma`` from rest, by the normal form.

    Parameters
    ----------
    M, K : ndarray (n, n)
    B, H : ndarray (1, n)
    trajectory : ffcontrol.trajectories.Trajectory
        ``gamma`` (dim 1), at rest at ``times[0]`` and given relative to the
        rest output ``H q = 0``.
    times : ndarray
    substeps : int
        RK4 steps per interval of ``times`` for the internal dynamics.

    Returns
    -------
    f : ndarray (N,)
    q : ndarray (N, n)
    info : dict
        ``relative_degree``, ``index``, ``internal_dynamics_size``,
        ``derivatives`` (of gamma used), ``runtime_s``.
    """
    from flexible.sequential.diagnostics import state_space

    t_wall = time.perf_counter()
    A, b, c = state_space(M, K, B, H)
    n = len(A)
    r = None
    Akb = b[:, 0]
    for k in range(1, n + 1):
        if abs(c[0] @ Akb) > 1e-12 * np.linalg.norm(c) * np.linalg.norm(Akb):
            r = k
            break
        Akb = A @ Akb
    if r is None:
        raise ValueError("the servo constraint does not see the actuation (no relative degree)")
    T, A_ex, A_e = normal_form(A, b[:, 0], c[0], r)
    Ti = np.linalg.inv(T)
    times = np.asarray(times, float)
    jet = trajectory.derivatives(times, r)[:, :, 0]  # (N, r + 1)
    eta = np.zeros((len(times), n - r))
    if n > r:
        eta = _internal_states(A_ex, A_e, trajectory, r, times, substeps)
    x = np.hstack([jet[:, :r], eta]) @ Ti.T
    cAr = c[0] @ np.linalg.matrix_power(A, r)
    f = (jet[:, r] - x @ cAr) / (c[0] @ np.linalg.matrix_power(A, r - 1) @ b[:, 0])
    return (
        f,
        x[:, : n // 2],
        {
            "relative_degree": r,
            "index": r + 1,
            "internal_dynamics_size": n - r,
            "derivatives": r,
            "runtime_s": time.perf_counter() - t_wall,
        },
    )
