"""The discontinuous Galerkin method in time with the backward servo flux (Rem. 4.22).

A servo-constrained system of second order, ``R(t, q, q', q'', w) = 0`` (its first ``n_q`` rows the
equations of motion, the last ``n_w`` the servo and geometric constraints), is written in first-order
form ``z = (q, v)``, (4.94)-(4.96).  On every time element ``T_A = [t_A, t_A+1]`` the positions, the
velocities and the algebraic unknowns ``w`` are polynomials of degree ``k`` that jump at the nodes,
and the equations are tested with the same polynomials (4.97):

    int_{T_A} phi (D_t q - v) dt + phi(t_A^+) [[q_A]] = 0,
    int_{T_A} phi R_motion dt + phi(t_A^+) M [[v_A]] = 0,
    int_{T_A} phi R_constraint dt + phi(t_A+1^-) (h(q_A+1^+) - h(q_A+1^-)) = 0.

The jumps at an element's start are the upwind fluxes of (4.97): the state flows forward, the
momentum jump weighted by the mass matrix ``M = dR_motion/dq''``.  The constraints are imposed
variationally (4.99), and the jump of ``h`` at the element's *end*, the backward flux (4.100), ties
an element's constraint to the positions of the element after it: the thesis's encoding of the
inverse problem's reach back in time.  (4.100) is read as added to the constraint rows, the only
reading in which its dimensions agree (``H [[q]]`` lives where ``h`` does); the last element has no
element after it and no flux.  The initial state enters as the upwind jump of the first element.

What it converges to.  The positions converge at order ``k + 1``, but the actuation of a system of
index ``nu`` is, through the equations, the ``nu - 1``-th time derivative of the positions, and each
derivative of a piecewise polynomial costs one order: the actuation converges at order
``k + 2 - nu`` and not at all for ``k < nu - 1``.  With ``k = 1`` on an index-3 system the element's
actuation is a linear fit of a distribution (the jumps of the velocity) and keeps an O(1) error under
refinement; the continuous method of :mod:`flexible.sequential.continuous_galerkin`, whose hat
functions span two elements, gets order 2 at ``k = 1``.  ``docs/why_spacetime.md`` has the measured
orders; :func:`lowest_degree` is the rule.
"""

from __future__ import annotations

import time

import numpy as np

from flexible.models.pointwise import PointwiseFunction
from flexible.sequential.continuous_galerkin import global_newton


def lowest_degree(index):
    """The least degree whose actuation converges on a system of index ``index`` (order ``k + 2 - index``).

    Parameters
    ----------
    index : int
        The differentiation index of the servo-constrained equations (at least 2).

    Returns
    -------
    int
    """
    return max(1, int(index) - 1)


def _lagrange(nodes, x):
    """Values and derivatives of the Lagrange polynomials of ``nodes`` at the points ``x``."""
    k1 = len(nodes)
    coeffs = np.linalg.inv(np.vander(nodes, k1, increasing=True))  # column i: polynomial i
    x = np.atleast_1d(np.asarray(x, float))
    powers = np.vander(x, k1, increasing=True)
    slopes = np.zeros_like(powers)
    slopes[:, 1:] = powers[:, :-1] * np.arange(1, k1)
    return powers @ coeffs, slopes @ coeffs


def discontinuous_galerkin(
    residual, n_q, n_w, times, q0, w0=None, degree=1, backward_flux=True, points=None, tol=1e-11, max_iterations=30
):
    """Solve ``R(t, q, q', q'', w) = 0`` from rest by the discontinuous Galerkin method of Rem. 4.22.

    Parameters
    ----------
    residual : casadi.Function
        ``(t, q (n_q), q' (n_q), q'' (n_q), w (n_w)) -> R (n_q + n_w)``: the equations of motion, then
        the constraints.
    n_q, n_w : int
        Numbers of differential and algebraic unknowns.
    times : ndarray (N + 1,)
        Uniform grid.
    q0 : ndarray (n_q,)
        Rest configuration at ``times[0]``.
    w0 : ndarray (n_w,), optional
        Newton's start for the algebraic unknowns.
    degree : int
        Polynomial degree ``k`` on each element (at least 1).
    backward_flux : bool
        Add the jump of the constraints at each element's end (4.100); without it the constraints
        are only tested on each element (4.99).
    points : int, optional
        Gauss points per element (default ``k + 2``).
    tol : float
        Newton tolerance on the residual's largest entry, relative to the first residual's.
    max_iterations : int

    Returns
    -------
    q : ndarray (N + 1, n_q)
        At each node the value the element ending there has (node 0: the start of the first).
    w : ndarray (N + 1, n_w)
        Likewise.
    info : dict
        ``iterations``, ``residual``, ``runtime_s``, ``jump`` (the largest jump of ``q`` at an inner
        node), ``degree``.

    Raises
    ------
    DAEError
        Newton does not converge, or the system matrix is singular.
    ValueError
        A degree below 1.
    """
    import casadi as ca
    import scipy.sparse as sp

    if int(degree) < 1:
        raise ValueError(f"degree: the discontinuous Galerkin method needs degree >= 1 (got {degree!r})")
    t_wall = time.perf_counter()
    k = int(degree)
    t = np.asarray(times, float)
    N, h = len(t) - 1, float(t[1] - t[0])
    n = 2 * n_q + n_w  # unknowns per element node: q, v, w
    nodes = np.linspace(0.0, 1.0, k + 1)
    xi, wg = np.polynomial.legendre.leggauss(points or k + 2)
    xi, wg = 0.5 * (xi + 1.0), 0.5 * wg
    phi, dphi = _lagrange(nodes, xi)
    dphi_start = _lagrange(nodes, [0.0])[1][0]

    # one element, symbolically: its nodal unknowns, the state before it, the positions after it
    Y = ca.SX.sym("Y", n * (k + 1))
    Z = ca.reshape(Y, n, k + 1)  # column j: node j
    before, after = ca.SX.sym("before", 2 * n_q), ca.SX.sym("after", n_q)
    ta, has_next = ca.SX.sym("ta"), ca.SX.sym("has_next")
    kin = [ca.SX.zeros(n_q) for _ in range(k + 1)]
    mot = [ca.SX.zeros(n_q) for _ in range(k + 1)]
    con = [ca.SX.zeros(n_w) for _ in range(k + 1)]
    for g in range(len(xi)):
        z, dz = Z @ ca.DM(phi[g]), Z @ ca.DM(dphi[g]) / h
        r = residual(ta + xi[g] * h, z[:n_q], z[n_q : 2 * n_q], dz[n_q : 2 * n_q], z[2 * n_q :])
        for i in range(k + 1):
            c = wg[g] * h * phi[g, i]
            kin[i] += c * (dz[:n_q] - z[n_q : 2 * n_q])
            mot[i] += c * r[:n_q]
            con[i] += c * r[n_q:]
    start, end = Z[:, 0], Z[:, k]
    kin[0] += start[:n_q] - before[:n_q]
    a = ca.SX.sym("a", n_q)
    mass = ca.jacobian(residual(ta, start[:n_q], start[n_q : 2 * n_q], a, start[2 * n_q :])[:n_q], a)
    mass = ca.substitute(mass, a, Z[n_q : 2 * n_q, :] @ ca.DM(dphi_start) / h)
    mot[0] += mass @ (start[n_q : 2 * n_q] - before[n_q:])
    if backward_flux:
        # the jump of the constraints from the positions' jump alone: H [[q]] for h = H q - gamma
        v_end, a_end, w_end = (
            end[n_q : 2 * n_q],
            Z[n_q : 2 * n_q, :] @ ca.DM(_lagrange(nodes, [1.0])[1][0]) / h,
            end[2 * n_q :],
        )
        jump = (
            residual(ta + h, after, v_end, a_end, w_end)[n_q:] - residual(ta + h, end[:n_q], v_end, a_end, w_end)[n_q:]
        )
        con[k] += has_next * jump
    F = ca.vertcat(*(ca.vertcat(kin[i], mot[i], con[i]) for i in range(k + 1)))
    element = PointwiseFunction(
        "dg_element",
        [Y, before, after, ta, has_next],
        [F, ca.jacobian(F, Y), ca.jacobian(F, before), ca.jacobian(F, after)],
        compiled=False,
    )

    rows = n * (k + 1)  # equations and unknowns of one element
    U = np.zeros((N, k + 1, n))
    U[:, :, :n_q] = q0
    if w0 is not None:
        U[:, :, 2 * n_q :] = w0
    z_rest = np.concatenate([q0, np.zeros(n_q)])
    has_next_e = np.ones(N)
    has_next_e[-1] = 0.0
    e = np.arange(N)
    own_rows = e[:, None, None] * rows + np.arange(rows)[None, :, None]
    own_cols = e[:, None, None] * rows + np.arange(rows)[None, None, :]
    # z_A^-: (q, v) of the previous element's last node; q_{A+1}^+: q of the next element's first node
    before_cols = (e[1:, None, None] - 1) * rows + k * n + np.arange(2 * n_q)[None, None, :]
    after_cols = (e[:-1, None, None] + 1) * rows + np.arange(n_q)[None, None, :]

    def assemble():
        z_before = np.vstack([z_rest, U[:-1, k, : 2 * n_q]])
        q_after = np.vstack([U[1:, 0, :n_q], U[-1:, k, :n_q]])  # the last element's is not used
        out = element(U.reshape(N, -1), z_before, q_after, t[:-1], has_next_e, exact=True)
        J_own, J_before, J_after = out[1:]
        parts = (
            (J_own, own_rows, own_cols),
            (J_before[1:], own_rows[1:], before_cols),
            (J_after[:-1], own_rows[:-1], after_cols),
        )
        data = np.concatenate([b.ravel() for b, _, _ in parts])
        ii = np.concatenate([np.broadcast_to(r, b.shape).ravel() for b, r, _ in parts])
        jj = np.concatenate([np.broadcast_to(c, b.shape).ravel() for b, _, c in parts])
        return out[0].ravel(), sp.csc_matrix((data, (ii, jj)), shape=(N * rows, N * rows))

    def step(dU):
        U[...] -= dU.reshape(U.shape)

    info = global_newton(assemble, step, tol, max_iterations, f"discontinuous Galerkin (degree {k})")
    at_nodes = np.vstack([U[:1, 0], U[:, k]])
    info.update(
        runtime_s=time.perf_counter() - t_wall,
        jump=float(np.abs(U[1:, 0, :n_q] - U[:-1, k, :n_q]).max()) if N > 1 else 0.0,
        degree=k,
    )
    return at_nodes[:, :n_q], at_nodes[:, 2 * n_q :], info
