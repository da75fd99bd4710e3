"""The continuous Galerkin method in time for servo-constrained systems of second order (Rem. 4.21).

A discrete servo-constrained system ``R(t, q, q', q'', w) = 0`` (equations of motion, servo and
geometric constraints, algebraic unknowns ``w``) is discretised in time as the space-time finite
elements discretise a continuum: positions, velocities and algebraic unknowns are continuous and
piecewise linear in time, ``q^h = L_j q_j``, ``v^h = L_j v_j``, ``w^h = L_j w_j`` (4.89), and the
equations are tested with the same hat functions ``L_A`` (4.90 with ``M_A = L_A``):

    int L_A (D_t q^h - v^h) dt = 0,        int L_A R(t, q^h, v^h, D_t v^h, w^h) dt = 0,

for every node ``A = 1 .. N`` (the state at ``t_0`` is the rest it starts from).  Rem. 4.21 shows
that this is the space-time method itself when the system is a continuum discretised in space with
the same linear elements: the method is not a time-stepping scheme, and every equation couples a
node to both its neighbours, so the whole time grid is solved at once, by Newton with the exact
Jacobian (CasADi) and a sparse LU.
"""

from __future__ import annotations

import time

import numpy as np

from flexible.models.pointwise import PointwiseFunction
from flexible.sequential.bdf import DAEError


def continuous_galerkin(residual, n_q, n_w, times, q0, w0=None, tol=1e-11, max_iterations=30, points=2):
    """Solve ``R(t, q, q', q'', w) = 0`` from rest by the continuous Galerkin method on ``times``.

    Parameters
    ----------
    residual : casadi.Function
        ``(t, q (n_q), q' (n_q), q'' (n_q), w (n_w)) -> R (n_q + n_w)``.
    n_q, n_w : int
        Numbers of differential and algebraic unknowns.
    times : ndarray (N + 1,)
        Uniform grid.
    q0 : ndarray (n_q,)
        Rest configuration at ``times[0]``.
    w0 : ndarray (n_w,)
        Algebraic unknowns at rest.
    tol : float
        Newton tolerance on the residual's largest entry, relative to the first residual's.
    max_iterations : int
    points : int
        Gauss points per time element.

    Returns
    -------
    q : ndarray (N + 1, n_q)
    w : ndarray (N + 1, n_w)
    info : dict
        ``iterations``, ``residual`` (largest entry at the end), ``runtime_s``.

    Raises
    ------
    DAEError
        Newton does not converge, or the system matrix is singular.
    """
    import casadi as ca
    import scipy.sparse as sp

    t_wall = time.perf_counter()
    t = np.asarray(times, float)
    N, h = len(t) - 1, float(t[1] - t[0])
    n = 2 * n_q + n_w  # unknowns per node: q, v, w
    xi, wg = np.polynomial.legendre.leggauss(points)
    xi, wg = 0.5 * (xi + 1.0), 0.5 * wg  # on [0, 1]
    # quadrature points of every element: element e, point g
    tq = (t[:-1, None] + h * xi[None, :]).ravel()
    lo = np.repeat(np.arange(N), points)  # the element's first node
    L_lo, L_hi = np.tile(1.0 - xi, N), np.tile(xi, N)
    weight = np.tile(wg, N) * h
    args = [ca.MX.sym(name, k) for name, k in (("t", 1), ("q", n_q), ("v", n_q), ("a", n_q), ("w", n_w))]
    out = residual(*args)
    point = PointwiseFunction("cg_point", args, [out, *(ca.jacobian(out, a) for a in args[1:])], compiled=False)

    Y = np.zeros((N + 1, n))
    Y[:, :n_q] = q0
    if w0 is not None:
        Y[:, 2 * n_q :] = w0

    # the sparsity: every equation of a test node couples the unknowns of the element's two nodes
    m = n_q + n_w  # rows of R
    rows_per_node = n_q + m

    def assemble(Y, with_jacobian):
        q, v, w = Y[:, :n_q], Y[:, n_q : 2 * n_q], Y[:, 2 * n_q :]
        qh = L_lo[:, None] * q[lo] + L_hi[:, None] * q[lo + 1]
        vh = L_lo[:, None] * v[lo] + L_hi[:, None] * v[lo + 1]
        wh = L_lo[:, None] * w[lo] + L_hi[:, None] * w[lo + 1]
        ah = (v[lo + 1] - v[lo]) / h
        qdot = (q[lo + 1] - q[lo]) / h
        res = point(tq, qh, vh, ah, wh, exact=True)
        Rq = res[0][:, :, 0]  # (points, m)
        kin = qdot - vh  # (points, n_q)
        F = np.zeros((N + 1, rows_per_node))
        for Lw, node in ((L_lo, lo), (L_hi, lo + 1)):
            np.add.at(F, node, (weight * Lw)[:, None] * np.hstack([kin, Rq]))
        if not with_jacobian:
            return F[1:].ravel(), None
        # d/d(unknowns of node lo) and of node lo + 1, per quadrature point: (points, rows, n)
        dq, dv, da, dw = res[1:]  # (points, m, n_q or n_w)
        blocks = []
        for L_s, d_dt in ((L_lo, -1.0 / h), (L_hi, 1.0 / h)):
            J = np.zeros((len(tq), rows_per_node, n))
            # kinematics rows: D_t q - v
            J[:, :n_q, :n_q] = (d_dt * np.eye(n_q))[None]
            J[:, :n_q, n_q : 2 * n_q] = -L_s[:, None, None] * np.eye(n_q)[None]
            J[:, n_q:, :n_q] = L_s[:, None, None] * dq[:, :, :n_q]
            J[:, n_q:, n_q : 2 * n_q] = L_s[:, None, None] * dv[:, :, :n_q] + d_dt * da[:, :, :n_q]
            J[:, n_q:, 2 * n_q :] = L_s[:, None, None] * dw[:, :, :n_w]
            blocks.append(J)
        data, ii, jj = [], [], []
        r_idx = np.arange(rows_per_node)
        c_idx = np.arange(n)
        for Lw, test in ((L_lo, lo), (L_hi, lo + 1)):
            for side, node in ((0, lo), (1, lo + 1)):
                vals = (weight * Lw)[:, None, None] * blocks[side]
                keep = (test >= 1) & (node >= 1)
                rr = (test[keep] - 1)[:, None, None] * rows_per_node + r_idx[None, :, None]
                cc = (node[keep] - 1)[:, None, None] * n + c_idx[None, None, :]
                data.append(vals[keep].ravel())
                ii.append(np.broadcast_to(rr, vals[keep].shape).ravel())
                jj.append(np.broadcast_to(cc, vals[keep].shape).ravel())
        size = N * n
        J = sp.csc_matrix((np.concatenate(data), (np.concatenate(ii), np.concatenate(jj))), shape=(size, size))
        return F[1:].ravel(), J

    def step(dY):
        Y[1:] -= dY.reshape(N, n)

    info = global_newton(lambda: assemble(Y, True), step, tol, max_iterations, "continuous Galerkin")
    return Y[:, :n_q], Y[:, 2 * n_q :], {**info, "runtime_s": time.perf_counter() - t_wall}


#: a residual this many times the first one: Newton has diverged
DIVERGED = 1e6


def global_newton(assemble, update, tol, max_iterations, what):
    """Newton on a whole time grid at once, with one sparse LU per step.

    Parameters
    ----------
    assemble : callable
        ``assemble() -> (F, J)``: the residual and its sparse Jacobian at the current unknowns.
    update : callable
        ``update(dY)`` subtracts the step ``dY`` from the unknowns.
    tol : float
        Stop when the residual's largest entry is below ``tol`` times the first residual's.
    max_iterations : int
    what : str
        The method's name, for the error message.

    Returns
    -------
    dict
        ``iterations`` and ``residual`` (the last residual's largest entry).

    Raises
    ------
    DAEError
        Newton does not converge, the matrix is singular or a step is not finite.
    """
    import scipy.sparse.linalg as spla

    F, J = assemble()
    scale = max(np.abs(F).max(), 1e-300)
    it = 0
    while np.abs(F).max() > tol * scale:
        if it >= max_iterations:
            raise DAEError(f"{what}: Newton did not converge in {it} iterations (residual {np.abs(F).max():.3e})")
        if np.abs(F).max() > DIVERGED * scale:  # no use going on: the linear solves are ill-posed
            raise DAEError(
                f"{what}: Newton diverges (residual {np.abs(F).max():.3e} after {it} iterations, from {scale:.3e})"
            )
        try:
            dY = spla.splu(J).solve(F)
        except RuntimeError as exc:
            raise DAEError(f"{what}: the system matrix is singular ({exc})") from None
        if not np.all(np.isfinite(dY)):
            raise DAEError(f"{what}: a Newton step is not finite")
        update(dY)
        F, J = assemble()
        it += 1
    return {"iterations": it, "residual": float(np.abs(F).max())}
