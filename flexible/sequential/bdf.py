"""Fixed-step BDF for servo-constrained DAEs of second order: the sequential route for discrete systems.

A servo-constrained system ``R(t, q, q', q'', w) = 0`` — equations of motion,
geometric and servo constraints, with algebraic unknowns ``w`` (multipliers,
actuation, dummy variables of a minimal extension) — is integrated forward
in time.  BDF2 replaces both derivatives,

    q'_n  = (3 q_n - 4 q_{n-1} + q_{n-2}) / (2 h),    q''_n = the same formula applied to q',

so each step is a square nonlinear system in ``(q_n, w_n)``, solved by
Newton with CasADi's exact Jacobian.  The history before the first step is
rest (the rest-to-rest paths of ffcontrol start at rest), so no start-up
formula is needed.

For index 3 (Hessenberg) BDF2 converges with order 2 in all unknowns
(Brenan, Campbell and Petzold, Sec. 3.2).  For a higher index the step
matrix is much worse conditioned, and round-off in the actuation grows as
the step shrinks.  The overhead crane shows it (``tests/test_discrete.py``):
the condition number grows like ``h^-4`` for the index-3 minimal extension of
Ex. 3.22 and like ``h^-6`` for the index-5 original (3.64), whose actuation
error then stops falling.  That is what the minimal extension of Rem. 3.18
removes.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np


class DAEError(RuntimeError):
    """A step of the DAE integration failed; the message says when and why."""


def bdf_dae(residual, n_q, n_w, times, q0, w0=None, tol=1e-11, max_iterations=20):
    """Integrate ``R(t, q, q', q'', w) = 0`` from rest with BDF2 on the uniform grid ``times``.

    Parameters
    ----------
    residual : casadi.Function
        ``(t, q (n_q), q' (n_q), q'' (n_q), w (n_w)) -> R (n_q + n_w)``.
    n_q, n_w : int
        Numbers of differential and algebraic unknowns.
    times : ndarray (N,)
        Uniform grid.
    q0 : ndarray (n_q,)
        Rest configuration at ``times[0]``.
    w0 : ndarray (n_w,), optional
        Algebraic unknowns at rest (solved for at ``times[0]`` otherwise,
        starting from zero).
    tol : float
        Newton tolerance on the residual's largest entry.
    max_iterations : int
        Newton iterations per step before giving up.

    Returns
    -------
    q : ndarray (N, n_q)
        Differential unknowns at ``times``.
    w : ndarray (N, n_w)
        Algebraic unknowns at ``times``.
    info : dict
        ``runtime_s``, ``iterations`` (the most in a step), ``step_condition``
        (largest condition number of a step's Jacobian).

    Raises
    ------
    DAEError
        Newton did not converge in a step, or its matrix was singular.
    """
    t_wall = time.perf_counter()
    times = np.asarray(times, float)
    h = float(times[1] - times[0])
    if not np.allclose(np.diff(times), h, rtol=1e-9, atol=0):
        raise ValueError("bdf_dae needs a uniform time grid")
    n = n_q + n_w
    t_s, y_s = ca.SX.sym("t"), ca.SX.sym("y", n)
    hist = ca.SX.sym("hist", 4 * n_q)  # q_{n-1}, q_{n-2}, q'_{n-1}, q'_{n-2}
    q, w = y_s[:n_q], y_s[n_q:]
    qm1, qm2, vm1, vm2 = (hist[k * n_q : (k + 1) * n_q] for k in range(4))
    v = (3 * q - 4 * qm1 + qm2) / (2 * h)
    a = (3 * v - 4 * vm1 + vm2) / (2 * h)
    R = residual(t_s, q, v, a, w)
    step = ca.Function("step", [t_s, y_s, hist], [R, ca.jacobian(R, y_s), v])
    q_out = np.zeros((len(times), n_q))
    w_out = np.zeros((len(times), n_w))
    q_out[0] = q0
    zero = np.zeros(n_q)
    # at rest: solve the algebraic part at t_0 with q fixed (q' = q'' = 0)
    w_cur = np.zeros(n_w) if w0 is None else np.asarray(w0, float)
    rest = ca.Function(
        "rest", [t_s, y_s], [ca.jacobian(residual(t_s, q, zero, zero, w), w), residual(t_s, q, zero, zero, w)]
    )
    for _ in range(max_iterations):
        Jw, R0 = (np.asarray(v_) for v_ in rest(times[0], np.concatenate([q0, w_cur])))
        R0 = R0.ravel()
        if np.abs(R0[:]).max() < tol:
            break
        w_cur = w_cur - np.linalg.lstsq(Jw, R0, rcond=None)[0]
    w_out[0] = w_cur
    qm1_, qm2_, vm1_, vm2_ = np.asarray(q0, float), np.asarray(q0, float), zero, zero
    y = np.concatenate([q0, w_cur])
    worst_iter, worst_cond = 0, 0.0
    for k in range(1, len(times)):
        H = np.concatenate([qm1_, qm2_, vm1_, vm2_])
        y = np.concatenate([2 * qm1_ - qm2_, y[n_q:]])  # extrapolated start
        for it in range(max_iterations):  # noqa: B007 (the last count is kept below)
            R, J, _ = step(times[k], y, H)
            R, J = np.asarray(R).ravel(), np.asarray(J)
            if not np.all(np.isfinite(R)):
                raise DAEError(f"BDF2 step at t = {times[k]:.4g} s: the residual is not finite")
            if np.abs(R).max() < tol * (1.0 + np.abs(y).max()):
                break
            try:
                dy = np.linalg.solve(J, R)
            except np.linalg.LinAlgError:
                raise DAEError(f"BDF2 step at t = {times[k]:.4g} s: the step matrix is singular") from None
            y = y - dy
            if np.abs(dy).max() <= 1e-13 * (1.0 + np.abs(y).max()):
                break  # converged to round-off: the residual's scale is h^-2 q
        else:
            raise DAEError(
                f"BDF2 step at t = {times[k]:.4g} s: Newton did not converge in {max_iterations} "
                f"iterations (residual {np.abs(R).max():.2e})"
            )
        if k == 1:
            worst_cond = float(np.linalg.cond(J))
        worst_iter = max(worst_iter, it)
        v_new = np.asarray(step(times[k], y, H)[2]).ravel()
        qm2_, qm1_, vm2_, vm1_ = qm1_, y[:n_q].copy(), vm1_, v_new
        q_out[k], w_out[k] = y[:n_q], y[n_q:]
    return (
        q_out,
        w_out,
        {"runtime_s": time.perf_counter() - t_wall, "iterations": worst_iter, "step_condition": worst_cond},
    )
