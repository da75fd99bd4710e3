"""The equations of one slab of the space stepping, one time element at a time, as one CasADi function.

The slab that finds line ``i`` (:mod:`flexible.spacetime.recursive`) has, at every time node
``t_j``, the momentum balance of line ``i + 1`` and the kinematics of line ``i``.  Both are sums of
contributions of the time elements ``[t_k, t_k+1]``: the space-time element between lines ``i`` and
``i + 1`` gives the internal force at its two upper corners, and the time stencils ``C_t`` and
``M_t`` are assembled from the same elements.  :class:`SlabKernel` writes one time element's share
— residual rows at ``t_k`` and ``t_k+1`` and their derivatives with respect to the unknown line's
positions and velocities at both nodes — as CasADi expressions of the model's energies, so that a
Newton step of a slab is one call of this function mapped over the time elements and a few array
additions, instead of many small array operations.  Compiled, the whole Newton iteration of a slab,
these functions included, runs in C (:mod:`flexible.spacetime.compiled_slab`).

The internal force of an element at corner ``a`` is ``F_a = sum_r w_r (G_a n + N_a m)`` at the Gauss
points ``r`` (thesis (4.82)_3), with the stresses ``n = dW/dp`` and ``m = dW/dx`` by AD; its tangent
contracts the pointwise Hessian of ``W`` with the shape functions, as (4.85) does.  The parts of the momentum balance that do not depend on the unknown
line (the lines above, the body force, the end body) are added by the caller.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.pointwise import PointwiseFunction
from flexible.spacetime.elements import gauss_01


def slab_kernel(model, nq_s, nq_t):
    """The :class:`SlabKernel` of a model and quadrature, built once per model object.

    Parameters
    ----------
    model : flexible.models.base.Continuum1D
    nq_s, nq_t : int

    Returns
    -------
    SlabKernel
    """
    kernels = model.__dict__.setdefault("_slab_kernels", {})
    if (nq_s, nq_t) not in kernels:
        kernels[nq_s, nq_t] = SlabKernel(model, nq_s, nq_t)
    return kernels[nq_s, nq_t]


class SlabKernel:
    """One time element's share of a slab's residual and Jacobian, for N elements per call.

    Parameters
    ----------
    model : flexible.models.base.Continuum1D
        The continuum: its ``energy``, and ``kinetic_energy`` if its inertia is not constant.
    nq_s, nq_t : int
        Gauss points of the space-time element along ``s`` and ``t``.

    Notes
    -----
    Per element the inputs are the unknown line's positions and velocities at ``t_k`` (``lo``,
    shape ``2m``) and ``t_k+1`` (``hi``), the known line above at both nodes (``up``: positions,
    ``2m``) and ``(h_s, h_t, b)`` with ``b`` the space mass coefficient between the two lines.  The
    outputs are the element's residual rows at ``t_k`` and ``t_k+1`` (momentum of the line above,
    then kinematics of the unknown line, ``2m`` each), their Jacobian with respect to ``(lo, hi)``
    (``4m x 4m``, rows and columns in that order), and the element's internal force at its two lower
    corners (``2m``: the force on line ``i`` that the next slab needs).
    """

    def __init__(self, model, nq_s, nq_t):
        m = model.n_fields
        self.m = m
        lo, hi, up, par = ca.SX.sym("lo", 2 * m), ca.SX.sym("hi", 2 * m), ca.SX.sym("up", 2 * m), ca.SX.sym("par", 3)
        h_s, h_t, below = par[0], par[1], par[2]
        q0, v0, q1, v1 = lo[:m], lo[m:], hi[:m], hi[m:]
        corners = [q0, up[:m], q1, up[m:]]  # (s0, t0), (s1, t0), (s0, t1), (s1, t1)
        xs, ps = ca.SX.sym("x", m), ca.SX.sym("p", m)
        w = model.energy(xs, ps)
        n, mx = ca.gradient(w, ps), ca.gradient(w, xs)
        hessian = [ca.jacobian(n, ps), ca.jacobian(n, xs), ca.jacobian(mx, ps), ca.jacobian(mx, xs)]
        point = ca.Function("point", [xs, ps], [n, mx, *hessian])
        xi, w_s = gauss_01(nq_s)
        tau, w_t = gauss_01(nq_t)
        force = [0, 0, 0, 0]
        stiffness = {}  # (upper corner, lower corner) -> d force / d position
        nodes = ((0, 0), (1, 0), (0, 1), (1, 1))
        for a_s, wa in zip(xi, w_s):
            for a_t, wb in zip(tau, w_t):
                ls, lt = (1 - a_s, a_s), (1 - a_t, a_t)
                N = [ls[i] * lt[j] for i, j in nodes]
                G = [(-1 if i == 0 else 1) * lt[j] / h_s for i, j in nodes]
                x = sum(Na * c for Na, c in zip(N, corners))
                p = sum(Ga * c for Ga, c in zip(G, corners))
                n_r, m_r, n_p, n_x, m_p, m_x = point(x, p)
                weight = wa * wb * h_s * h_t
                for a in range(4):
                    force[a] += weight * (G[a] * n_r + N[a] * m_r)
                # the pointwise Hessian contracted with the shape functions: only the rows of the upper
                # corners against the unknown lower ones, far cheaper than differentiating the element
                for a in (1, 3):
                    for b in (0, 2):
                        block = G[a] * G[b] * n_p + G[a] * N[b] * n_x + N[a] * G[b] * m_p + N[a] * N[b] * m_x
                        stiffness[a, b] = stiffness.get((a, b), 0) + weight * block
        lower = ca.vertcat(force[0], force[2])  # forces on line i at t_k, t_k+1
        upper = (force[1], force[3])  # forces on line i + 1 at t_k, t_k+1
        if model.constant_inertia:
            rho = ca.DM(np.asarray(model.inertia, float))
            pi0, pi1, tx0, tx1 = rho * v0, rho * v1, ca.SX.zeros(m), ca.SX.zeros(m)
        else:
            vs = ca.SX.sym("v", m)
            kinetic = model.kinetic_energy(xs, vs)
            momenta = ca.Function("pi", [xs, vs], [ca.gradient(kinetic, vs), ca.gradient(kinetic, xs)])
            (pi0, tx0), (pi1, tx1) = momenta(q0, v0), momenta(q1, v1)
        # C_t = 1/2 [[-1, 1], [-1, 1]] and M_t = h_t/6 [[2, 1], [1, 2]] of the time element
        rate = 0.5 * (pi1 - pi0)
        mom = (
            below * (rate - h_t / 6 * (2 * tx0 + tx1)) + upper[0],
            below * (rate - h_t / 6 * (tx0 + 2 * tx1)) + upper[1],
        )
        slope_t = 0.5 * (q1 - q0)
        kin = (slope_t - h_t / 6 * (2 * v0 + v1), slope_t - h_t / 6 * (v0 + 2 * v1))
        rows = ca.vertcat(mom[0], kin[0], mom[1], kin[1])
        # inertia and kinematics by AD; the internal force's part from the contracted stiffness
        jacobian = ca.jacobian(ca.vertcat(mom[0] - upper[0], kin[0], mom[1] - upper[1], kin[1]), ca.vertcat(lo, hi))
        for a, row in ((1, 0), (3, 2 * m)):
            for b, col in ((0, 0), (2, 2 * m)):
                jacobian[row : row + m, col : col + m] += stiffness[a, b]
        inputs = [lo, hi, up, par]
        # not compiled on their own: the compiled slab iteration (flexible.spacetime.compiled_slab) holds
        # their C code, and once it is there the kernel is no longer called from Python
        self.residual = PointwiseFunction("slab_residual", inputs, [rows, lower], compiled=False)
        self.tangent = PointwiseFunction("slab_tangent", inputs, [rows, jacobian, lower], compiled=False)

    def __call__(self, X, V, up, h_s, h_t, below, with_tangent):
        """The slab's residual rows ``t_1 .. t_n`` (without the known terms), and its band blocks.

        Parameters
        ----------
        X, V : ndarray, shape (n_t + 1, m)
            The unknown line's positions and velocities at the time nodes.
        up : ndarray, shape (n_t + 1, m)
            The positions of the line above.
        h_s, h_t, below : float
            Element sizes and the space mass coefficient between the lines.
        with_tangent : bool
            Also return the blocks of the slab matrix.

        Returns
        -------
        rows : ndarray, shape (n_t, 2m)
            Per time node ``t_1 .. t_n``: momentum of the line above, kinematics of the unknown line.
        blocks : ndarray, shape (n_t, 3, 2m, 2m) or None
            Row node ``j`` against the column nodes ``j - 1, j, j + 1`` (the column ``t_0`` zero).
        lower : ndarray, shape (n_t, m)
            The internal force of the element row on the unknown line at ``t_1 .. t_n``.
        """
        m = self.m
        nt = len(X) - 1
        lo = np.concatenate([X[:-1], V[:-1]], axis=1)
        hi = np.concatenate([X[1:], V[1:]], axis=1)
        upper = np.concatenate([up[:-1], up[1:]], axis=1)
        par = np.broadcast_to(np.array([h_s, h_t, below]), (nt, 3))
        out = (self.tangent if with_tangent else self.residual)(lo, hi, upper, par, exact=True)
        r, f = out[0][:, :, 0], out[-1][:, :, 0]
        m2 = 2 * m
        rows = r[:, m2:].copy()  # row t_k+1 of element k
        rows[:-1] += r[1:, :m2]  # row t_k+1 of element k + 1
        lower = f[:, m:].copy()
        lower[:-1] += f[1:, :m]
        if not with_tangent:
            return rows, None, lower
        J = out[1]
        blocks = np.zeros((nt, 3, m2, m2))
        blocks[1:, 0] = J[1:, m2:, :m2]
        blocks[:, 1] = J[:, m2:, m2:]
        blocks[:-1, 1] += J[1:, :m2, :m2]
        blocks[:-1, 2] = J[1:, :m2, m2:]
        return rows, blocks, lower
