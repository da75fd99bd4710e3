"""Space-time finite elements of any degree for the 1-D continua (thesis (4.80)-(4.85), outlook).

The weak form is the one of :mod:`flexible.spacetime.assembly`, written for tensor-product Lagrange
elements of degree ``k_s`` in ``s`` and ``k_t`` in ``t`` (``1 x 1``: the bilinear elements, which this
module reproduces; tested).  The nodes of an element are equispaced, so a mesh of ``n_s x n_t``
elements has ``k_s n_s + 1`` space lines and ``k_t n_t + 1`` time nodes; the unknowns are the positions and
velocities at every space line and every time node after the first, and the actuation at ``s = 0``
at those time nodes.  With ``(x)`` the Kronecker product and the 1-D matrices ``C_t = int L_j L_l'``,
``M_t = int L_j L_l``, ``M_s = int N_a N_b`` of those degrees (rows: the test nodes ``t_1 ..``):

* kinematics, every line ``a``:  ``C_t Q_a - M_t V_a = 0``;
* momentum, every line ``a``:    ``A (M_s (x) C_t) V + F_int(Q) + delta_a0 M_t f
  = F_ext + delta_aN (int L_j eta dt - M_end C_t V_N)``;
* servo at ``s = L``:            ``M_t Q_N - int L_j gamma dt = 0``.

Block triangular.  A line's momentum equation couples the lines of the (one or two) elements it
belongs to.  Marching from the servo end, the momentum equations of an element's last node and of
its interior nodes involve that element's lines and the ones already known: they determine the
element's other ``k_s`` lines.  Ordered line by line from ``s = L`` to ``s = 0``, element by element,
the Jacobian is block lower triangular with one block per element (and one for the servo line and
one for the actuation), which :class:`flexible.spacetime.march.BlockForwardSubstitution` solves in
``O(n_s n_t)``.

Each Newton step evaluates the model's stresses and tangents at all space-time quadrature points
in one call; the element tangents are gathered into a CSR pattern fixed at construction.

The planner keeps the bilinear elements: with these Galerkin weights, degree 2 in time is of order 2
and leaves the end of the window undetermined, degree 3 needs a larger Courant number and stalls
(``docs/solvers.md``, ``tests/test_lagrange_elements.py``).
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.sparse as sp

from flexible.spacetime.elements import gauss_01


@functools.cache
def _lagrange(degree, points):
    """Values and derivatives on [0, 1] of the equispaced Lagrange polynomials of ``degree`` at the
    Gauss points, with the points and weights: ``N (P, k+1), dN (P, k+1), x (P,), w (P,)``."""
    x, w = gauss_01(points)
    return (*lagrange_shape(degree, x), x, w)


def lagrange_shape(degree, x):
    """Equispaced Lagrange polynomials of ``degree`` on [0, 1] and their derivatives at ``x``.

    Parameters
    ----------
    degree : int
        At least 1.
    x : ndarray (P,)
        Points of [0, 1].

    Returns
    -------
    N, dN : ndarray (P, degree + 1)
    """
    nodes = np.linspace(0.0, 1.0, degree + 1)
    coeffs = np.linalg.inv(np.vander(nodes, degree + 1, increasing=True))
    x = np.atleast_1d(np.asarray(x, float))
    powers = np.vander(x, degree + 1, increasing=True)
    slopes = np.zeros_like(powers)
    slopes[:, 1:] = powers[:, :-1] * np.arange(1, degree + 1)
    return powers @ coeffs, slopes @ coeffs


def line_matrices(degree, n, h, points=None):
    """Mass ``int L_a L_b``, difference ``int L_a L_b'`` and weights ``int L_a`` on a uniform line.

    Parameters
    ----------
    degree : int
    n : int
        Elements.
    h : float
        Element length.
    points : int, optional
        Gauss points per element (default ``degree + 1``: exact for both matrices).

    Returns
    -------
    M, C : scipy.sparse.csr_matrix (degree n + 1, degree n + 1)
    weights : ndarray (degree n + 1,)
    """
    N, dN, _, w = _lagrange(degree, points or degree + 1)
    Me = h * np.einsum("q,qa,qb->ab", w, N, N)
    Ce = np.einsum("q,qa,qb->ab", w, N, dN)
    we = h * (w @ N)
    nodes = degree * np.arange(n)[:, None] + np.arange(degree + 1)[None, :]  # (n, k+1)
    rows = np.repeat(nodes, degree + 1, axis=1).ravel()
    cols = np.tile(nodes, (1, degree + 1)).ravel()
    size = degree * n + 1
    M = sp.csr_matrix((np.tile(Me.ravel(), n), (rows, cols)), shape=(size, size))
    C = sp.csr_matrix((np.tile(Ce.ravel(), n), (rows, cols)), shape=(size, size))
    weights = np.bincount(nodes.ravel(), np.tile(we, n), minlength=size)
    return M, C, weights


def line_load(degree, times, f, points):
    """``int L_j f(t) dt`` for every node of a uniform line of ``degree`` by Gauss quadrature.

    Parameters
    ----------
    degree : int
    times : ndarray (degree n + 1,)
        The nodes.
    f : callable
        ``f(times) -> (N, m)``.
    points : int
        Gauss points per element.

    Returns
    -------
    ndarray (degree n + 1, m)
    """
    N, _, x, w = _lagrange(degree, points)
    n = (len(times) - 1) // degree
    h = times[degree] - times[0]
    t0 = times[::degree][:-1]
    vals = np.asarray(f((t0[:, None] + h * x[None, :]).ravel()), float).reshape(n, points, -1)
    per = h * np.einsum("q,qa,eqc->eac", w, N, vals)  # (n, k+1, m)
    nodes = degree * np.arange(n)[:, None] + np.arange(degree + 1)[None, :]
    out = np.zeros((len(times), vals.shape[2]))
    np.add.at(out, nodes, per)
    return out


class LagrangeSystem:
    """Residual and exact tangent of the space-time inverse problem with elements of degree ``k_s x k_t``.

    Parameters
    ----------
    model : flexible.models.base.Continuum1D
        A continuum with constant inertia; its ``end_inertia`` and ``end_load`` describe ``s = L``.
    n_s, n_t : int
        Elements along ``s`` and ``t``.
    t_start, t_end : float
        The time window [s].
    degree : int or (int, int)
        Polynomial degrees ``(k_s, k_t)`` of the elements in ``s`` and in ``t`` (one number: both).
    x0 : ndarray (k_s n_s + 1, m)
        Nodal fields at ``t_start`` (at rest).
    f0 : ndarray (m,)
        Actuation ``f = n(0, t_start)`` (thesis sign).
    servo : callable
        ``servo(times) -> (N, m)``: the prescribed fields at ``s = L``.
    space_quadrature, time_quadrature : int, optional
        Gauss points per element (default ``k_s + 1``, ``k_t + 1``).
    load_quadrature : int, optional
        Gauss points per time element of the servo and end loads (default ``k_t + 2``).

    Attributes
    ----------
    s, t : ndarray
        The node grids, ``k_s n_s + 1`` and ``k_t n_t + 1`` points.
    size : int
        Unknowns.
    """

    def __init__(
        self,
        model,
        n_s,
        n_t,
        t_start,
        t_end,
        degree,
        x0,
        f0,
        servo,
        space_quadrature=None,
        time_quadrature=None,
        load_quadrature=None,
    ):
        if not model.constant_inertia:
            raise ValueError("elements of higher degree need a model with constant inertia")
        self.model = model
        ks, kt = (degree, degree) if np.ndim(degree) == 0 else degree
        self.ks, self.kt = ks, kt = int(ks), int(kt)
        self.m = m = model.n_fields
        self.n_s, self.n_t = int(n_s), int(n_t)
        self.h_s = model.length / n_s
        self.h_t = (t_end - t_start) / n_t
        self.s = np.linspace(0.0, model.length, ks * n_s + 1)
        self.t = np.linspace(t_start, t_end, kt * n_t + 1)
        self.ns, self.nt = len(self.s), len(self.t)  # lines, time nodes
        J = self.nt - 1  # unknown time nodes of a line
        self.x0 = np.asarray(x0, float).reshape(self.ns, m)
        self.f0 = np.asarray(f0, float).reshape(m)
        self.nq_s = int(space_quadrature or ks + 1)
        self.nq_t = int(time_quadrature or kt + 1)
        self.size = 2 * self.ns * J * m + J * m
        M_s, _, w_s = line_matrices(ks, n_s, self.h_s)
        M_t, C_t, w_t = line_matrices(kt, n_t, self.h_t)
        self.M_s, self.M_t, self.C_t = M_s, M_t[1:], C_t[1:]  # time rows: the test nodes 1..
        nq_load = int(load_quadrature or kt + 2)
        self.gamma_load = line_load(kt, self.t, servo, nq_load)[1:]
        self.f_ext = np.asarray(model.body_force, float)[None, None, :] * w_s[:, None, None] * w_t[1:][None, :, None]
        self.f_ext[-1] += line_load(kt, self.t, model.end_load, nq_load)[1:]
        self.A = np.asarray(model.inertia, float)
        self.end_inertia = np.asarray(model.end_inertia(), float)
        self._element_data()
        self._ordering()
        self._pattern()

    # -- unknowns -------------------------------------------------------------------------------
    def unpack(self, z):
        """Nodal fields, rates and actuation of an unknown vector (time node 0 included).

        Parameters
        ----------
        z : ndarray (size,)

        Returns
        -------
        X, V : ndarray (k_s n_s + 1, k_t n_t + 1, m)
        F : ndarray (k_t n_t + 1, m)
            The actuation ``f`` (thesis sign).
        """
        nat = np.empty(self.size)
        nat[self.col_order] = z
        n, J, m = self.ns, self.nt - 1, self.m
        Q = nat[: n * J * m].reshape(n, J, m)
        V = nat[n * J * m : 2 * n * J * m].reshape(n, J, m)
        F = nat[2 * n * J * m :].reshape(J, m)
        X = np.concatenate([self.x0[:, None, :], Q], axis=1)
        Vf = np.concatenate([np.zeros((n, 1, m)), V], axis=1)
        return X, Vf, np.vstack([self.f0, F])

    def pack(self, X, V, F):
        """The unknown vector of nodal fields, rates and actuation (time node 0 dropped).

        Parameters
        ----------
        X, V : ndarray (k_s n_s + 1, k_t n_t + 1, m)
        F : ndarray (k_t n_t + 1, m)

        Returns
        -------
        ndarray (size,)
        """
        nat = np.concatenate([X[:, 1:].ravel(), V[:, 1:].ravel(), F[1:].ravel()])
        return nat[self.col_order]

    def initial_guess(self, pose, rate):
        """The rest configuration carried rigidly with the prescribed end, the actuation at rest.

        Parameters
        ----------
        pose, rate : ndarray (k_t n_t + 1, m)
            The prescribed fields at ``s = L`` and their rates at the time nodes.

        Returns
        -------
        ndarray (size,)
        """
        X, V = self.model.carried(self.x0, pose, rate)
        return self.pack(X, V, np.repeat(self.f0[None, :], self.nt, axis=0))

    # -- geometry and ordering ----------------------------------------------------------------------
    def _element_data(self):
        ks, kt = self.ks, self.kt
        Ns, dNs, _, ws = _lagrange(ks, self.nq_s)
        Nt, _, _, wt = _lagrange(kt, self.nq_t)
        self.Ns, self.Gs, self.Nt = Ns, dNs / self.h_s, Nt
        self.W = np.outer(ws, wt) * self.h_s * self.h_t  # (qs, qt)
        es = ks * np.arange(self.n_s)[:, None] + np.arange(ks + 1)[None, :]  # (n_s, ks+1) lines
        et = kt * np.arange(self.n_t)[:, None] + np.arange(kt + 1)[None, :]  # (n_t, kt+1) time nodes
        self.es, self.et = es, et
        # natural number of the Q unknown of (line a, time node b >= 1, field c); -1 at time node 0
        J = self.nt - 1
        node = es[:, None, :, None] * J + (et[None, :, None, :] - 1)  # (n_s, n_t, k+1, k+1)
        self.q_index = np.where(et[None, :, None, :] >= 1, node, -1)

    def _ordering(self):
        """Block order of unknowns and equations: the servo line, one block per element from ``s = L``,
        the actuation."""
        n, J, m, k = self.ns, self.nt - 1, self.m, self.ks
        per_line = J * m
        q = lambda a: a * per_line + np.arange(per_line)  # noqa: E731 - natural Q numbers of line a
        v = lambda a: (n + a) * per_line + np.arange(per_line)  # noqa: E731
        f_cols = 2 * n * per_line + np.arange(per_line)
        # equations: kinematics rows 0.., momentum rows n J m.., servo rows 2 n J m..
        kin = q  # the kinematics of line a has the rows of its Q
        mom = lambda a: (n + a) * per_line + np.arange(per_line)  # noqa: E731
        servo = 2 * n * per_line + np.arange(per_line)
        cols, rows = [q(n - 1), v(n - 1)], [servo, kin(n - 1)]
        ranges, start = [(0, 2 * per_line)], 2 * per_line
        for e in range(self.n_s - 1, -1, -1):
            lines = range(k * e + k - 1, k * e - 1, -1)  # the element's lines but its last
            for a in lines:
                cols += [q(a), v(a)]
                rows += [mom(a + 1), kin(a)]
            ranges.append((start, start + 2 * k * per_line))
            start += 2 * k * per_line
        cols.append(f_cols)
        rows.append(mom(0))
        ranges.append((start, start + per_line))
        self.col_order = np.concatenate(cols)  # position in z -> natural unknown
        self.row_order = np.concatenate(rows)
        self.col_position = np.empty(self.size, int)
        self.col_position[self.col_order] = np.arange(self.size)
        self.row_position = np.empty(self.size, int)
        self.row_position[self.row_order] = np.arange(self.size)
        self._ranges = ranges

    def block_ranges(self):
        """Row/column ranges of the diagonal blocks of the block lower-triangular Jacobian."""
        return list(self._ranges)

    # -- the constant part of the Jacobian and the pattern -------------------------------------------
    def _constant_coo(self):
        n, J, m = self.ns, self.nt - 1, self.m
        I_m = sp.identity(m, format="csr")
        C1, M1 = self.C_t[:, 1:], self.M_t[:, 1:]  # columns of the unknown time nodes
        I_n = sp.identity(n, format="csr")
        blocks = {}
        # kinematics: rows Q-numbered, C_t on Q and -M_t on V
        blocks[("kin", "q")] = sp.kron(I_n, sp.kron(C1, I_m))
        blocks[("kin", "v")] = -sp.kron(I_n, sp.kron(M1, I_m))
        # momentum: A (M_s (x) C_t) V, the end inertia, the actuation on line 0
        Ms = self.M_s.tolil()
        inert = sp.kron(Ms, sp.kron(C1, sp.diags(self.A)))
        end = sp.csr_matrix(([1.0], ([n - 1], [n - 1])), shape=(n, n))
        inert = inert + sp.kron(end, sp.kron(C1, sp.diags(self.end_inertia)))
        blocks[("mom", "v")] = inert
        first = sp.csr_matrix(([1.0], ([0], [0])), shape=(n, 1))
        blocks[("mom", "f")] = sp.kron(first, sp.kron(M1, I_m))
        last = sp.csr_matrix(([1.0], ([0], [n - 1])), shape=(1, n))
        blocks[("servo", "q")] = sp.kron(last, sp.kron(M1, I_m))
        row0 = {"kin": 0, "mom": n * J * m, "servo": 2 * n * J * m}
        col0 = {"q": 0, "v": n * J * m, "f": 2 * n * J * m}
        r, c, d = [], [], []
        for (eq, un), B in blocks.items():
            B = B.tocoo()
            r.append(B.row + row0[eq])
            c.append(B.col + col0[un])
            d.append(B.data)
        return np.concatenate(r), np.concatenate(c), np.concatenate(d)

    def _pattern(self):
        n, J, m = self.ns, self.nt - 1, self.m
        r_c, c_c, self._d_const = self._constant_coo()
        # element tangents: momentum rows of (line a, time node b >= 1), Q columns of (line a', node b' >= 1)
        qi = self.q_index.reshape(self.n_s, self.n_t, -1)  # (n_s, n_t, (k_s+1)(k_t+1))
        rows = (n * J + qi)[:, :, :, None, None, None] * m + np.arange(m)[None, None, None, :, None, None]
        cols = qi[:, :, None, None, :, None] * m + np.arange(m)[None, None, None, None, None, :]
        shape = (self.n_s, self.n_t, qi.shape[2], m, qi.shape[2], m)
        rows, cols = np.broadcast_to(rows, shape), np.broadcast_to(cols, shape)
        keep = ((rows >= n * J * m) & (cols >= 0)).ravel()  # no test function or unknown at t_0
        valid_rows = np.broadcast_to((qi >= 0)[:, :, :, None, None, None], shape).ravel()
        valid_cols = np.broadcast_to((qi >= 0)[:, :, None, None, :, None], shape).ravel()
        self._keep = keep & valid_rows & valid_cols
        r_e, c_e = rows.ravel()[self._keep], cols.ravel()[self._keep]
        rr = self.row_position[np.concatenate([r_c, r_e])]
        cc = self.col_position[np.concatenate([c_c, c_e])]
        key = rr.astype(np.int64) * self.size + cc
        unique, self._slot = np.unique(key, return_inverse=True)
        self._indices = (unique % self.size).astype(np.int32)
        self._indptr = np.searchsorted(unique // self.size, np.arange(self.size + 1)).astype(np.int32)
        self.nnz = len(unique)

    # -- residual and tangent -------------------------------------------------------------------------
    def _points(self, X):
        """Fields and slopes at every space-time quadrature point: ``(n_s, n_t, qs, qt, m)``."""
        Xe = X[self.es][:, :, self.et]  # (n_s, k+1, n_t, k+1, m)
        x = np.einsum("ia,jb,sanbm->snijm", self.Ns, self.Nt, Xe, optimize=True)
        p = np.einsum("ia,jb,sanbm->snijm", self.Gs, self.Nt, Xe, optimize=True)
        return x, p

    def internal_force(self, X, with_tangent=False):
        """``F_int`` at the test lines and nodes, and its element tangents.

        Parameters
        ----------
        X : ndarray (k_s n_s + 1, k_t n_t + 1, m)
        with_tangent : bool

        Returns
        -------
        F : ndarray (k_s n_s + 1, k_t n_t, m)
        Ke : ndarray or None
            Element tangents ``(n_s, n_t, (k_s+1)(k_t+1), m, (k_s+1)(k_t+1), m)`` (local nodes space-major).
        """
        m = self.m
        x, p = self._points(X)
        shape = x.shape
        flat_x, flat_p = x.reshape(-1, m), p.reshape(-1, m)
        if with_tangent:
            n, mx, n_p, n_x, m_p, m_x = self.model.tangent(flat_x, flat_p)
        else:
            n, mx = self.model.stress(flat_x, flat_p)
        n, mx = n.reshape(shape), mx.reshape(shape)
        W = self.W
        # test function N_a(s_i) L_b(t_j): derivative G_a L_b against n, value against mx
        Fe = np.einsum("ij,ia,jb,snijm->snabm", W, self.Gs, self.Nt, n, optimize=True)
        Fe += np.einsum("ij,ia,jb,snijm->snabm", W, self.Ns, self.Nt, mx, optimize=True)
        out = np.zeros((self.ns, self.nt, m))
        lines = np.broadcast_to(self.es[:, None, :, None], Fe.shape[:4])
        times = np.broadcast_to(self.et[None, :, None, :], Fe.shape[:4])
        np.add.at(out, (lines, times), Fe)
        if not with_tangent:
            return out[:, 1:], None
        tshape = shape[:4] + (m, m)
        n_p, n_x, m_p, m_x = (a.reshape(tshape) for a in (n_p, n_x, m_p, m_x))
        VS = np.einsum("ia,jb->ijab", self.Ns, self.Nt).reshape(self.nq_s, self.nq_t, -1)  # value
        DS = np.einsum("ia,jb->ijab", self.Gs, self.Nt).reshape(self.nq_s, self.nq_t, -1)  # d/ds
        Ke = (
            np.einsum("ij,ija,snijuv,ijc->snaucv", W, DS, n_p, DS, optimize=True)
            + np.einsum("ij,ija,snijuv,ijc->snaucv", W, DS, n_x, VS, optimize=True)
            + np.einsum("ij,ija,snijuv,ijc->snaucv", W, VS, m_p, DS, optimize=True)
            + np.einsum("ij,ija,snijuv,ijc->snaucv", W, VS, m_x, VS, optimize=True)
        )
        return out[:, 1:], Ke

    def _residual(self, X, V, F, Fint):
        Q, Vu = X, V
        kin = (self.C_t @ Q.transpose(1, 0, 2).reshape(self.nt, -1)) - (
            self.M_t @ Vu.transpose(1, 0, 2).reshape(self.nt, -1)
        )
        kin = kin.reshape(self.nt - 1, self.ns, self.m).transpose(1, 0, 2)
        CV = (self.C_t @ V.transpose(1, 0, 2).reshape(self.nt, -1)).reshape(self.nt - 1, self.ns, self.m)
        mom = (self.M_s @ CV.transpose(1, 0, 2).reshape(self.ns, -1)).reshape(self.ns, self.nt - 1, self.m)
        mom = mom * self.A[None, None, :] + Fint - self.f_ext
        mom[-1] += self.end_inertia[None, :] * CV[:, -1]
        mom[0] += self.M_t @ F
        servo = self.M_t @ X[-1] - self.gamma_load
        nat = np.concatenate([kin.ravel(), mom.ravel(), servo.ravel()])
        return nat[self.row_order]

    def residual(self, z):
        """The residual in block order.

        Parameters
        ----------
        z : ndarray (size,)

        Returns
        -------
        ndarray (size,)
        """
        X, V, F = self.unpack(z)
        return self._residual(X, V, F, self.internal_force(X)[0])

    def jacobian(self, z):
        """The exact tangent (CSR, block order) and the residual.

        Parameters
        ----------
        z : ndarray (size,)

        Returns
        -------
        J : scipy.sparse.csr_matrix
        R : ndarray (size,)
        """
        X, V, F = self.unpack(z)
        Fint, Ke = self.internal_force(X, with_tangent=True)
        values = np.concatenate([self._d_const, Ke.ravel()[self._keep]])
        data = np.bincount(self._slot, weights=values, minlength=self.nnz)
        J = sp.csr_matrix((data, self._indices, self._indptr), shape=(self.size, self.size))
        return J, self._residual(X, V, F, Fint)


@functools.cache
def _time_frequencies(degree, elements=64):
    """The discrete frequencies ``w h_t`` of the Galerkin time derivative of ``degree`` on a periodic
    mesh: the moduli of the eigenvalues of ``M_t^-1 C_t`` (all of them imaginary)."""
    M, C, _ = line_matrices(degree, elements, 1.0)
    n = degree * elements
    wrap = sp.vstack([sp.identity(n, format="csr"), sp.csr_matrix(([1.0], ([0], [0])), shape=(1, n))])
    Mp, Cp = ((wrap.T @ A @ wrap).toarray() for A in (M, C))
    w = np.abs(np.linalg.eigvals(np.linalg.solve(Mp, Cp)).imag)
    return np.unique(np.round(w[w > 1e-9], 12))


def _space_ratio(degree, r2):
    """``a / b`` of an element's dynamic stiffness ``K - r^2 M`` (unit length and speed), interior
    nodes condensed: the recursion ``b X_{i-1} + 2 a X_i + b X_{i+1} = 0`` along ``s``."""
    M, _, _ = line_matrices(degree, 1, 1.0)
    N, dN, _, w = _lagrange(degree, degree + 1)
    K = np.einsum("q,qa,qb->ab", w, dN, dN)
    S = K[None] - np.asarray(r2)[:, None, None] * M.toarray()[None]
    ends, inner = [0, degree], list(range(1, degree))
    if inner:
        Sc = S[:, ends][:, :, ends] - S[:, ends][:, :, inner] @ np.linalg.solve(
            S[:, inner][:, :, inner], S[:, inner][:, :, ends]
        )
    else:
        Sc = S
    return Sc[:, 0, 0] / Sc[:, 0, 1]


def march_amplification_of_degree(space_degree, time_degree, courant):
    """Growth per element of the fastest-growing temporal mode when marching in ``s`` (linear wave
    equation, periodic time mesh).

    A temporal mode of discrete frequency ``w`` (the Galerkin time derivative's spectrum) meets along
    ``s`` the recursion ``mu^2 + 2 (a / b) mu + 1 = 0`` of the space element's condensed dynamic
    stiffness at ``r = w h_s / c``; its roots have ``|mu| = 1`` while ``|a / b| <= 1``.  For bilinear
    elements this is :func:`flexible.waves.march_amplification` (tested).

    Parameters
    ----------
    space_degree, time_degree : int
    courant : float
        ``c h_t / h_s`` with the element sizes.

    Returns
    -------
    float
        ``max |mu|`` over the temporal spectrum.
    """
    w = _time_frequencies(int(time_degree))
    rho = _space_ratio(int(space_degree), (w / float(courant)) ** 2)
    grow = np.where(np.abs(rho) > 1.0, np.abs(rho) + np.sqrt(np.clip(rho * rho - 1.0, 0.0, None)), 1.0)
    return float(grow.max())
