"""Space-time assembly for a spatial finite-element mesh times a 1-D time mesh (thesis (4.76)-(4.85), Ex. 4.31).

The weak form (4.80) of a continuum with positions ``r(s, t)``, ``s`` in a
reference domain of any dimension, written for space-time elements that are
tensor products of a spatial element (:mod:`flexible.spacetime.elements`)
and a linear element in time.  With the test functions ``N_a(s) L_j(t)``,
``j = 1 .. n_t``, and the velocities kept as unknowns (as the thesis's
unknown counts do):

* kinematics, every node ``a``:      ``C_t Q_a - M_t V_a = 0``;
* momentum, every node:              ``rho (C_t (x) M_s) V + F_int(Q) - (M_t (x) M_f) f = F_ext``,
  ``F_int = int int grad(N_a) L_j . P(F) ds dt`` with the first Piola-Kirchhoff
  stress ``P`` of the model, and ``f`` the traction the actuator applies on
  the actuated boundary ``dS_f``, interpolated like the positions;
* servo constraint, imposed weakly on ``dS_eta``: ``(M_t (x) M_eta) Q - int int
  N_a L_j gamma = 0``.

Boundaries that are neither actuated nor prescribed are traction free
(``dS_f u dS_eta != dS`` is allowed).  The Kronecker factors are the same as
in :mod:`flexible.spacetime.assembly`, which keeps a specialised 1-D version
with the block ordering of the space march; this module is the general one.
A 1-D ``Line2`` mesh reproduces the 1-D system (tested), a ``Quad4`` mesh
gives the trilinear hexahedra of the membrane.

The constant part of the Jacobian is built once; each Newton step evaluates
``P`` and ``dP/dF`` at all space-time quadrature points in one call and
gathers the element tangents into a CSR pattern fixed at construction.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from flexible.spacetime.elements import (
    Line2,
    assemble_line,
    band_matrix,
    difference_bands,
    gauss_01,
    line_weights,
    mass_bands,
)


def _time_operators(n_t, h):
    """``C_t`` and ``M_t``: rows test nodes 1..n_t, columns nodes 0..n_t (sparse)."""
    return band_matrix(difference_bands(n_t), first_row=1), band_matrix(mass_bands(h, n_t), first_row=1)


class ProductSystem:
    """Residual and exact tangent of the space-time inverse problem on a product mesh.

    Parameters
    ----------
    model : object
        ``n_fields`` (``m``), ``density`` (per reference volume), ``body_force``
        (m,), ``piola(Fg) -> P`` and ``piola_tangent(Fg) -> (P, A)`` for
        deformation gradients ``Fg`` (N, m, dim), ``P`` (N, m, dim), ``A``
        (N, m, dim, m, dim).
    space : flexible.spacetime.elements.SpaceMesh
        The spatial mesh, with the two named boundaries.
    times : ndarray (n_t + 1,)
        Uniform time nodes.
    x0, v0 : ndarray (n_nodes, m)
        Positions and velocities at ``times[0]`` (given).
    f0 : ndarray (n_act, m)
        Applied traction at ``times[0]`` on the actuated boundary's nodes.
    actuated, prescribed : str
        Names of the actuated and servo-constrained boundaries of ``space``;
        they must have equally many nodes.
    gamma : callable
        ``gamma(s, times) -> (T, P, m)``: prescribed positions of the points
        ``s`` (P, dim) of the prescribed boundary.
    space_quadrature, time_quadrature : int
        Gauss points per direction.
    basis : ndarray (n_b, n_modes), optional
        Interpolation of the traction along the actuated boundary and test
        functions of the servo constraint on the prescribed one, as values at
        the boundaries' nodes (default: the mesh's own nodal functions).  A
        coarser basis than the mesh makes the 2-D problem well posed (see
        :mod:`flexible.models.membrane`); ``f0`` then holds ``n_modes`` rows.
    """

    def __init__(
        self,
        model,
        space,
        times,
        x0,
        v0,
        f0,
        actuated,
        prescribed,
        gamma,
        space_quadrature=2,
        time_quadrature=2,
        basis=None,
    ):
        self.model, self.space = model, space
        self.t = np.asarray(times, float)
        self.n_t = n_t = len(self.t) - 1
        self.h_t = h = float(self.t[1] - self.t[0])
        self.m = m = model.n_fields
        self.n_n = n_n = space.n_nodes
        self.act = np.asarray(space.boundaries[actuated])
        self.pre = np.asarray(space.boundaries[prescribed])
        if len(self.act) != len(self.pre):
            raise ValueError(
                f"the actuated boundary has {len(self.act)} nodes and the prescribed one "
                f"{len(self.pre)}: one basis serves both only with as many"
            )
        self.basis = np.eye(len(self.act)) if basis is None else np.asarray(basis, float)
        self.n_modes = n_f = self.basis.shape[1]
        self.x0 = np.asarray(x0, float).reshape(n_n, m)
        self.v0 = np.asarray(v0, float).reshape(n_n, m)
        self.f0 = np.asarray(f0, float).reshape(n_f, m)
        self.n_field = n_t * n_n * m
        self.size = 2 * self.n_field + n_t * n_f * m
        self._element_data(space_quadrature, time_quadrature)
        self.C_t, self.M_t = _time_operators(n_t, h)
        # traction sum_k f_k phi_k on the actuated boundary, servo tested with the same phi_k
        self.M_f = space.boundary_mass(actuated) @ self.basis  # (n_b, n_modes)
        self.M_eta = self.basis.T @ space.boundary_mass(prescribed)  # (n_modes, n_b)
        self.gamma_load = np.einsum("bk,tbm->tkm", self.basis, self._boundary_load(prescribed, gamma))
        w_t = line_weights(h, n_t)[1:]
        self.f_ext = w_t[:, None, None] * self.node_volume[None, :, None] * np.asarray(model.body_force)[None, None, :]
        self._constant_jacobian()
        self._tangent_pattern()

    # -- geometry ------------------------------------------------------------
    def _element_data(self, nq_s, nq_t):
        sp_el = self.space.element
        xi, w = sp_el.gauss(nq_s)
        N, dN = sp_el.shape(xi)  # (P, k), (P, k, dim)
        X = self.space.nodes[self.space.elements]  # (E, k, dim)
        J = np.einsum("eka,pkb->epab", X, dN)  # dX/dxi
        Jinv = np.linalg.inv(J)
        detJ = np.linalg.det(J)
        if np.any(detJ <= 0):
            raise ValueError("a spatial element is inverted or degenerate")
        self.grad = np.einsum("pkb,epba->epka", dN, Jinv)  # dN/ds (E, P, k, dim)
        self.N = N
        self.w_s = w[None, :] * detJ  # (E, P)
        tau, wt = gauss_01(nq_t)
        self.Lt = Line2.shape(tau[:, None])[0]  # (Q, 2)
        self.w_t = wt * self.h_t
        # consistent spatial mass and nodal volumes, integrated exactly whatever the stiffness rule
        E, k = self.space.elements.shape
        xm, wm = sp_el.gauss(2)
        Nm, dNm = sp_el.shape(xm)
        wm = wm[None, :] * np.linalg.det(np.einsum("eka,pkb->epab", X, dNm))
        Me = np.einsum("ep,pa,pb->eab", wm, Nm, Nm)
        rows = np.repeat(self.space.elements, k, axis=1).ravel()
        cols = np.tile(self.space.elements, (1, k)).ravel()
        self.M_s = sp.coo_matrix((Me.ravel(), (rows, cols)), shape=(self.n_n, self.n_n)).tocsr()
        self.node_volume = np.bincount(
            self.space.elements.ravel(), weights=np.einsum("ep,pa->ea", wm, Nm).ravel(), minlength=self.n_n
        )

    def _boundary_load(self, name, gamma, order=3):
        """``int int N_a L_j gamma`` on a boundary, (n_t, n_b, m)."""
        idx = self.space.boundaries[name]
        tau, wt = gauss_01(order)
        tq = self.t[:-1, None] + self.h_t * tau[None, :]  # (n_t, order)
        Lt = Line2.shape(tau[:, None])[0]
        if self.space.element.dim == 1:
            pts = self.space.nodes[idx]
            g = np.asarray(gamma(pts, tq.ravel()), float).reshape(self.n_t, order, 1, self.m)
            per = np.einsum("kqpc,qd,q->kdpc", g, Lt, wt * self.h_t)  # (n_t, 2, 1, m)
        else:
            xy = self.space.nodes[idx]
            xe, we = gauss_01(2)
            Le = Line2.shape(xe[:, None])[0]  # (2 pts, 2 nodes)
            seg = np.linalg.norm(np.diff(xy, axis=0), axis=1)
            pts = (xy[:-1, None, :] * Le[None, :, 0, None] + xy[1:, None, :] * Le[None, :, 1, None]).reshape(-1, 2)
            g = np.asarray(gamma(pts, tq.ravel()), float).reshape(self.n_t, order, len(seg), 2, self.m)
            # per time interval k, local time node d, segment e, local edge node b
            gb = np.einsum("kqerc,qd,q,rb,er->kdebc", g, Lt, wt * self.h_t, Le, we[None, :] * seg[:, None])
            per = np.zeros((self.n_t, 2, len(idx), self.m))
            per[:, :, :-1] += gb[:, :, :, 0]
            per[:, :, 1:] += gb[:, :, :, 1]
        return assemble_line(per, first_row=1)

    # -- index maps ----------------------------------------------------------
    def _q(self, j, a, c):
        return ((j - 1) * self.n_n + a) * self.m + c

    def _f(self, j, b, c):
        return 2 * self.n_field + ((j - 1) * self.n_modes + b) * self.m + c

    def unpack(self, z):
        """Nodal arrays of an unknown vector, with the known initial time node.

        Parameters
        ----------
        z : ndarray (size,)
            Unknowns: positions, velocities, then the traction, each time node after time node.

        Returns
        -------
        X, V : ndarray (n_t + 1, n_nodes, m)
            Positions and velocities.
        F : ndarray (n_t + 1, n_modes, m)
            Applied traction coefficients on the actuated boundary.
        """
        n_t, n_n, m = self.n_t, self.n_n, self.m
        X = np.concatenate([self.x0[None], z[: self.n_field].reshape(n_t, n_n, m)])
        V = np.concatenate([self.v0[None], z[self.n_field : 2 * self.n_field].reshape(n_t, n_n, m)])
        F = np.concatenate([self.f0[None], z[2 * self.n_field :].reshape(n_t, self.n_modes, m)])
        return X, V, F

    def pack(self, X, V, F):
        """The unknown vector of nodal arrays: the inverse of :meth:`unpack` (time node 0 is dropped).

        Parameters
        ----------
        X, V : ndarray (n_t + 1, n_nodes, m)
            Positions and velocities.
        F : ndarray (n_t + 1, n_modes, m)
            Traction coefficients.

        Returns
        -------
        ndarray (size,)
        """
        return np.concatenate([X[1:].ravel(), V[1:].ravel(), F[1:].ravel()])

    def initial_guess(self, X=None, V=None):
        """Newton's start: the given fields (e.g. the initial state carried with the servo boundary).

        Parameters
        ----------
        X, V : ndarray (n_t + 1, n_nodes, m), optional
            Positions and velocities; by default the initial state at every time node.

        Returns
        -------
        ndarray (size,)
            With the initial traction ``f0`` at every time node.
        """
        n_t = self.n_t
        X = np.repeat(self.x0[None], n_t + 1, axis=0) if X is None else X
        V = np.repeat(self.v0[None], n_t + 1, axis=0) if V is None else V
        return self.pack(X, V, np.repeat(self.f0[None], n_t + 1, axis=0))

    # -- constant part ---------------------------------------------------------
    def _constant_jacobian(self):
        m, n_n, n_t = self.m, self.n_n, self.n_t
        Im = sp.identity(m, format="csr")
        In = sp.identity(n_n * m, format="csr")
        # columns of time node 0 are data: keep nodes 1..n_t
        C1, M1 = self.C_t[:, 1:], self.M_t[:, 1:]
        Ms = sp.kron(self.M_s, Im)
        n_f = self.n_modes
        kin = sp.hstack([sp.kron(C1, In), -sp.kron(M1, In), sp.csr_matrix((self.n_field, n_t * n_f * m))])
        Pa = sp.coo_matrix(
            (np.ones(len(self.act)), (self.act, np.arange(len(self.act)))), shape=(n_n, len(self.act))
        ).tocsr()
        mom = sp.hstack(
            [
                sp.csr_matrix((self.n_field, self.n_field)),
                self.model.density * sp.kron(C1, Ms),
                -sp.kron(M1, sp.kron(Pa @ sp.csr_matrix(self.M_f), Im)),
            ]
        )
        Pe = sp.coo_matrix(
            (np.ones(len(self.pre)), (np.arange(len(self.pre)), self.pre)), shape=(len(self.pre), n_n)
        ).tocsr()
        servo = sp.hstack(
            [
                sp.kron(M1, sp.kron(sp.csr_matrix(self.M_eta) @ Pe, Im)),
                sp.csr_matrix((n_t * n_f * m, self.n_field + n_t * n_f * m)),
            ]
        )
        # equation order: momentum rows share the Q numbering, kinematics the V one, servo the f one
        self.J_const = sp.vstack([mom, kin, servo]).tocsr()
        self._Pa, self._Pe = Pa, Pe

    def _tangent_pattern(self):
        """Global rows/columns of every element-tangent entry and their places in a fixed CSR pattern."""
        n_t, m = self.n_t, self.m
        el = self.space.elements
        E, k = el.shape
        kk = np.arange(n_t)[:, None, None, None, None]  # time interval
        cc = np.arange(2)[None, None, :, None, None]  # local time node
        aa = el[None, :, None, :, None]  # spatial node
        ii = np.arange(m)[None, None, None, None, :]
        jn = np.broadcast_to(kk + cc, (n_t, E, 2, k, m))
        node = np.broadcast_to(aa, (n_t, E, 2, k, m))
        comp = np.broadcast_to(ii, (n_t, E, 2, k, m))
        glob = self._q(jn, node, comp).reshape(n_t, E, 2 * k * m)
        valid = (jn >= 1).reshape(n_t, E, 2 * k * m)
        ok = (valid[:, :, :, None] & valid[:, :, None, :]).ravel()
        self._tan_keep = ok
        Jc = self.J_const.tocoo()
        self._const_vals = Jc.data
        # one key row * size + column per entry, with no separate row and column arrays: this is the set-up's
        # peak of memory
        glob = glob.astype(np.int64)
        key = np.concatenate(
            [
                Jc.row.astype(np.int64) * self.size + Jc.col,
                (glob[:, :, :, None] * self.size + glob[:, :, None, :]).ravel()[ok],
            ]
        )
        del Jc
        uniq, inv = np.unique(key, return_inverse=True)
        del key
        self._slot = inv.astype(np.int32) if len(uniq) < 2**31 else inv
        self._nnz = len(uniq)
        r_u = (uniq // self.size).astype(np.int64)
        self._indices = (uniq % self.size).astype(np.int32)
        self._indptr = np.concatenate([[0], np.cumsum(np.bincount(r_u, minlength=self.size))])

    @property
    def nnz(self):
        """Nonzeros of the Jacobian's fixed CSR pattern."""
        return self._nnz

    # -- internal forces ---------------------------------------------------------
    def gradients(self, X):
        """Deformation gradients at all space-time quadrature points.

        Parameters
        ----------
        X : ndarray (n_t + 1, n_nodes, m)
            Positions.

        Returns
        -------
        ndarray (n_t, E, P, Q, m, dim)
            For every time element, spatial element, spatial and temporal Gauss point.
        """
        Xe = X[:, self.space.elements]  # (n_t + 1, E, k, m)
        G0 = np.einsum("tekm,epkd->tepmd", Xe[:-1], self.grad)
        G1 = np.einsum("tekm,epkd->tepmd", Xe[1:], self.grad)
        return (
            G0[:, :, :, None] * self.Lt[None, None, None, :, 0, None, None]
            + G1[:, :, :, None] * self.Lt[None, None, None, :, 1, None, None]
        )

    def internal_force(self, X, with_tangent=False):
        """The internal forces at all nodes and, optionally, the element tangents.

        Parameters
        ----------
        X : ndarray (n_t + 1, n_nodes, m)
            Positions.
        with_tangent : bool, optional
            Also return the element tangents.

        Returns
        -------
        F : ndarray (n_t + 1, n_nodes, m)
            ``F_int`` tested with ``L_j``.
        Ke : ndarray (n_t, E, 2 k m, 2 k m), if ``with_tangent``
            Tangents of every space-time element (``k`` nodes per spatial element).
        """
        n_t, m = self.n_t, self.m
        E, k = self.space.elements.shape
        dim = self.space.element.dim
        Fg = self.gradients(X)
        shape = Fg.shape
        flat = Fg.reshape(-1, m, dim)
        if with_tangent:
            P, A = self.model.piola_tangent(flat)
            A = A.reshape(shape[:4] + (m, dim, m, dim))
        else:
            P = self.model.piola(flat)
        P = P.reshape(shape)
        W = self.w_s[None, :, :, None] * self.w_t[None, None, None, :]  # (1, E, P, Q)
        # local test functions grad(N_a) L_c: (E, P, Q, 2, k, dim)
        B = self.grad[:, :, None, None, :, :] * self.Lt[None, None, :, :, None, None]
        Fe = np.einsum("tepq,epqcad,tepqid->tecai", np.broadcast_to(W, (n_t,) + W.shape[1:]), B, P)
        out = np.zeros((n_t + 1, self.n_n, m))
        el = self.space.elements
        for c in (0, 1):
            np.add.at(out, (np.arange(c, n_t + c)[:, None, None], el[None, :, :]), Fe[:, :, c])
        if not with_tangent:
            return out
        Ke = np.einsum(
            "tepq,epqcax,tepqixjy,epqdby->tecaidbj", np.broadcast_to(W, (n_t,) + W.shape[1:]), B, A, B, optimize=True
        )
        return out, Ke.reshape(n_t, E, 2 * k * m, 2 * k * m)

    # -- residual and Jacobian -----------------------------------------------------
    def residual(self, z):
        """Residual vector: momentum, kinematics, then the servo constraint.

        Parameters
        ----------
        z : ndarray (size,)
            Unknowns.

        Returns
        -------
        ndarray (size,)
        """
        return self._residual(*self.unpack(z))

    def _residual(self, X, V, F, Fint=None):
        if Fint is None:
            Fint = self.internal_force(X)
        n_t, m = self.n_t, self.m

        def in_time(T, Y):  # T (n_t x n_t + 1) along the time axis of Y (n_t + 1, n, m)
            return (T @ Y.reshape(len(Y), -1)).reshape(n_t, Y.shape[1], m)

        def in_space(S, Y):  # S (n' x n) along the node axis of Y (T, n, m)
            T_, n, _ = Y.shape
            return (S @ Y.transpose(1, 0, 2).reshape(n, -1)).reshape(S.shape[0], T_, m).transpose(1, 0, 2)

        kin = in_time(self.C_t, X) - in_time(self.M_t, V)
        mom = (
            self.model.density * in_space(self.M_s, in_time(self.C_t, V))
            + Fint[1:]
            - in_space(self._Pa @ self.M_f, in_time(self.M_t, F))
            - self.f_ext
        )
        servo = in_space(sp.csr_matrix(self.M_eta), in_time(self.M_t, X[:, self.pre])) - self.gamma_load
        return np.concatenate([mom.ravel(), kin.ravel(), servo.ravel()])

    def jacobian(self, z):
        """Exact tangent as CSR, and the residual at ``z``.

        Parameters
        ----------
        z : ndarray (size,)
            Unknowns.

        Returns
        -------
        J : scipy.sparse.csr_matrix (size, size)
        R : ndarray (size,)
        """
        X, V, F = self.unpack(z)
        Fint, Ke = self.internal_force(X, with_tangent=True)
        vals = np.concatenate([self._const_vals, Ke.ravel()[self._tan_keep]])
        del Ke  # its entries are in vals
        data = np.bincount(self._slot, weights=vals, minlength=self._nnz)
        J = sp.csr_matrix((data, self._indices, self._indptr), shape=(self.size, self.size))
        return J, self._residual(X, V, F, Fint)


class Continuum1DModel:
    """A :class:`flexible.models.base.Continuum1D` whose energy depends on ``p = x_s`` only, seen by :class:`ProductSystem`.

    The string's ``n = dW/dp`` is the first Piola–Kirchhoff stress of a 1-D
    body (``F = p``, one column), so the same product assembly solves it on a
    ``Line2`` mesh.

    Parameters
    ----------
    model : flexible.models.base.Continuum1D
        A continuum whose energy does not depend on ``x`` and whose constant inertia is the same
        for every field.

    Raises
    ------
    ValueError
        The energy depends on ``x``, or the inertia depends on the configuration or differs
        between fields.
    """

    def __init__(self, model):
        if model.uses_fields():
            raise ValueError("the product assembly takes energies of the deformation gradient only")
        if not model.constant_inertia:
            raise ValueError("the product assembly needs a constant inertia")
        inertia = np.asarray(model.inertia, float)
        if not np.allclose(inertia, inertia[0]):
            raise ValueError("the product assembly needs the same inertia for every field")
        self.model, self.n_fields = model, model.n_fields
        self.density, self.body_force = float(inertia[0]), np.asarray(model.body_force, float)

    def piola(self, Fg):
        """The contact force ``n = dW/dp`` as a one-column Piola stress.

        Parameters
        ----------
        Fg : ndarray (N, m, 1)
            Deformation gradients: the slopes ``p``.

        Returns
        -------
        ndarray (N, m, 1)
        """
        p = Fg[:, :, 0]
        return self.model.stress(np.zeros_like(p), p)[0][:, :, None]

    def piola_tangent(self, Fg):
        """The contact force and its tangent ``dn/dp`` in the shapes of :meth:`piola` and ``A``.

        Parameters
        ----------
        Fg : ndarray (N, m, 1)
            Deformation gradients: the slopes ``p``.

        Returns
        -------
        P : ndarray (N, m, 1)
        A : ndarray (N, m, 1, m, 1)
        """
        p = Fg[:, :, 0]
        out = self.model.tangent(np.zeros_like(p), p)
        return out[0][:, :, None], out[2][:, :, None, :, None]
