"""Generic space-time assembly of the inverse problem (thesis (4.80)-(4.85)).

Unknowns are the nodal positions ``Q`` and velocities ``V`` at every space
node and every time node after the first, and the actuation ``f`` at
``s = 0`` (the initial line ``t = t_start`` is given).  Velocities stay
unknowns, so the system is sparse; the kinematic equation (4.81)_1 is
premultiplied by the inverse of the spatial mass matrix, which is exact
because ``A`` and ``M`` in (4.82) are tensor products ``M_s (x) C_t`` and
``M_s (x) M_t``: it then holds line by line, ``C_t Q_i = M_t V_i``.

Ordering
--------
Unknowns are grouped per space line, from the servo end ``s = L`` to the
actuated end: block ``b = 0..n_s`` holds ``(Q_i, V_i)`` of line
``i = n_s - b``, and block ``n_s + 1`` holds ``f``.  Equations are grouped
so that block ``b`` pairs the momentum equations of line ``i + 1`` (the
servo constraint for ``b = 0``) with the kinematic equations of line ``i``;
the last block holds the momentum equations of line 0.  Since the momentum
equation of line ``i + 1`` involves lines ``i .. i + 2`` only, the Jacobian
is block *lower triangular* in this ordering: the discrete counterpart of
marching in space from the servo end (Tab. 4.1), which block forward
substitution (:mod:`flexible.spacetime.march`) and the nonlinear space
stepping (:mod:`flexible.spacetime.recursive`) exploit.
"""

from __future__ import annotations

import numpy as np

from flexible.spacetime.elements import difference_bands, mass_bands


class SpaceTimeSystem:
    """Residual and exact tangent of the discrete inverse problem (4.81).

    Parameters
    ----------
    model : flexible.models.base.Continuum1D
        The continuum; its ``end_inertia`` and ``end_load`` describe ``s = L``.
    mesh : flexible.spacetime.mesh.SpaceTimeMesh
        The space-time mesh.
    x0, v0 : ndarray, shape (n_s + 1, m)
        Initial nodal positions and velocities (line ``t = t_start``).
    f0 : ndarray, shape (m,)
        Initial actuation ``f = n(0, t_start)`` (thesis sign, (2.10)).
    servo : callable
        ``servo(times) -> (N, m)`` prescribed positions ``gamma`` at ``s = L``.
    time_quadrature : int
        Gauss points per element along ``t`` (2 is exact for bilinear
        products; the nonlinear stress is then integrated to O(h^4)).
    servo_components, actuated_components : sequence of int, optional
        Fields prescribed at ``s = L`` and fields actuated at ``s = 0``
        (default: all).  Both must have the same length; the other fields are
        free at ``s = L`` and carry no actuation at ``s = 0``.  With all fields
        the Jacobian is block lower triangular (see :meth:`block_ranges`);
        otherwise the problem couples both ends and needs a direct solver.

    Notes
    -----
    Equations, with ``(x)`` the Kronecker product and rows at test nodes
    ``t_1 .. t_{n_t}``:

    * kinematics, every line ``i``: ``C_t Q_i - M_t V_i = 0``
    * momentum (4.81)_2, line ``i``:
      ``A (M_s (x) C_t) V + F_int(Q) + delta_i0 M_t f = F_ext + delta_iN (int L_j eta dt - M_end C_t V_N)``
    * servo (4.81)_3: ``M_t Q_N - Gamma = 0`` with ``Gamma_j = int L_j gamma dt``.

    The point mass of Ex. 4.25 enters the momentum equation only; adding it
    to the matrix of the kinematic equation as well, as the thesis's wording
    could suggest, would break ``v = x_t`` at the end point.

    A model whose inertia depends on its configuration (``constant_inertia``
    False, kinetic energy ``T(x, v)``) has the momentum equation of
    Lagrange's ``d/dt (dT/dv) - dT/dx``:
    ``(M_s (x) C_t) Pi - (M_s (x) M_t) T_x + F_int(Q) + ... = ...``, with the
    nodal momenta ``Pi = dT/dv(Q, V)`` and forces ``T_x = dT/dx(Q, V)`` (and
    likewise ``C_t Pi_end - M_t T_x,end`` of the end body's
    ``end_kinetic_energy`` at ``s = L``); see :meth:`inertia_terms`.  For
    ``T = 1/2 v . A v`` this is the constant-inertia equation above, which
    constant models keep using unchanged.
    """

    def __init__(
        self, model, mesh, x0, v0, f0, servo, time_quadrature=2, servo_components=None, actuated_components=None
    ):
        self.model, self.mesh = model, mesh
        m = self.m = model.n_fields
        ns, nt = mesh.n_s, mesh.n_t
        self.servo_components = list(range(m)) if servo_components is None else sorted(servo_components)
        self.actuated_components = list(range(m)) if actuated_components is None else sorted(actuated_components)
        if len(self.servo_components) != len(self.actuated_components):
            raise ValueError(
                f"{len(self.servo_components)} servo constraints need as many actuated components "
                f"(got {len(self.actuated_components)})"
            )
        self.complete = len(self.servo_components) == m
        self.x0 = np.asarray(x0, float).reshape(ns + 1, m)
        self.v0 = np.asarray(v0, float).reshape(ns + 1, m)
        self.f0 = np.asarray(f0, float).reshape(m)
        self.nq_t = int(time_quadrature)
        self.nq_s = int(model.space_quadrature)
        self.with_fields = model.uses_fields()
        self.N, self.G, self.W = mesh.element_basis(self.nq_s, self.nq_t)
        self.block = 2 * nt * m
        self.size = (ns + 1) * self.block + nt * m
        # data that do not change between Newton steps
        self.gamma_load = mesh.time_load(servo)
        self.f_ext = (
            model.body_force[None, None, :] * mesh.space_weights()[:, None, None] * mesh.time_weights()[None, :, None]
        )
        self.f_ext[-1] += mesh.time_load(model.end_load)
        self.end_inertia = model.end_inertia()
        self.constant_inertia = bool(model.constant_inertia)
        self._pattern_built = False  # the recursive solver never needs the whole matrix
        self.size_full = self.size
        if not self.complete:
            # drop the servo rows of free fields and the actuation columns of unactuated ones
            rows = np.ones(self.size, bool)
            cols = np.ones(self.size, bool)
            for c in range(m):
                if c not in self.servo_components:
                    rows[self._servo(np.arange(1, nt + 1), c)] = False
                if c not in self.actuated_components:
                    cols[self._f(np.arange(1, nt + 1), c)] = False
            self._rows_keep, self._cols_keep = np.flatnonzero(rows), np.flatnonzero(cols)
            self.size = len(self._cols_keep)

    # -- index maps ------------------------------------------------------
    def _q(self, i, j, c):
        return (self.mesh.n_s - i) * self.block + (j - 1) * self.m + c

    def _v(self, i, j, c):
        return self._q(i, j, c) + self.mesh.n_t * self.m

    def _f(self, j, c):
        return (self.mesh.n_s + 1) * self.block + (j - 1) * self.m + c

    def _mom(self, i, j, c):
        i = np.asarray(i)
        return np.where(i >= 1, self._q(i - 1, j, c), self._f(j, c))

    def _kin(self, i, j, c):
        return self._v(i, j, c)

    def _servo(self, j, c):
        return self._q(self.mesh.n_s, j, c)

    # -- packing -----------------------------------------------------------
    def unpack(self, z):
        """Full nodal arrays of an unknown vector, with the known initial line.

        Parameters
        ----------
        z : ndarray, shape (size,)
            Unknowns in the block ordering of this module.

        Returns
        -------
        X, V : ndarray, shape (n_s + 1, n_t + 1, m)
            Nodal fields and rates.
        F : ndarray, shape (n_t + 1, m)
            Actuation ``f = n(0, t)`` (thesis sign).
        """
        ns, nt, m = self.mesh.n_s, self.mesh.n_t, self.m
        if not self.complete:
            full = np.zeros(self.size_full)
            full[self._cols_keep] = z
            z = full
        lines = z[: (ns + 1) * self.block].reshape(ns + 1, 2, nt, m)[::-1]
        X = np.empty((ns + 1, nt + 1, m))
        V = np.empty((ns + 1, nt + 1, m))
        X[:, 0], V[:, 0] = self.x0, self.v0
        X[:, 1:], V[:, 1:] = lines[:, 0], lines[:, 1]
        F = np.empty((nt + 1, m))
        F[0] = self.f0
        F[1:] = z[(ns + 1) * self.block :].reshape(nt, m)
        return X, V, F

    def pack(self, X, V, F):
        """The unknown vector of nodal arrays: the inverse of :meth:`unpack` (the line ``t_0`` is dropped).

        Parameters
        ----------
        X, V : ndarray, shape (n_s + 1, n_t + 1, m)
            Nodal fields and rates.
        F : ndarray, shape (n_t + 1, m)
            Actuation.

        Returns
        -------
        ndarray, shape (size,)
        """
        lines = np.stack([X[:, 1:], V[:, 1:]], axis=1)[::-1]
        z = np.concatenate([lines.ravel(), np.asarray(F)[1:].ravel()])
        return z if self.complete else z[self._cols_keep]

    def initial_guess(self, pose=None, rate=None):
        """Newton's starting point: the initial line over the whole window.

        Parameters
        ----------
        pose, rate : ndarray, shape (n_t + 1, m), optional
            Prescribed fields of ``s = L`` and their rates at the time nodes.
            If given (all fields prescribed), the initial configuration is
            carried rigidly with the end (:meth:`Continuum1D.carried`), a
            better start for large motions of stiff bodies; otherwise it is
            repeated unchanged, as in the thesis (Sec. 4.3).

        Returns
        -------
        ndarray, shape (size,)
        """
        nt = self.mesh.n_t
        F = np.repeat(self.f0[None, :], nt + 1, axis=0)
        if pose is not None and self.complete:
            X, V = self.model.carried(self.x0, pose, rate)
            X[:, 0], V[:, 0] = self.x0, self.v0
        else:
            X = np.repeat(self.x0[:, None, :], nt + 1, axis=1)
            V = np.repeat(self.v0[:, None, :], nt + 1, axis=1)
        return self.pack(X, V, F)

    # -- element quadrature --------------------------------------------------
    def _corners(self, X):
        """Nodal values of every element, shape (n_s * n_t, 4, m)."""
        c = np.stack([X[:-1, :-1], X[1:, :-1], X[:-1, 1:], X[1:, 1:]], axis=2)
        return c.reshape(-1, 4, self.m)

    def _scatter(self, Fe):
        """Sum element contributions (rows * n_t, 4, m) onto the nodes of those rows (and one more line)."""
        nt = self.mesh.n_t
        ns = Fe.shape[0] // nt
        Fe = Fe.reshape(ns, nt, 4, -1)
        out = np.zeros((ns + 1, nt + 1, Fe.shape[-1]))
        out[:-1, :-1] += Fe[:, :, 0]
        out[1:, :-1] += Fe[:, :, 1]
        out[:-1, 1:] += Fe[:, :, 2]
        out[1:, 1:] += Fe[:, :, 3]
        return out

    def _element_forces(self, corners, with_tangent=False):
        """Element forces (E, 4, m) from corner values (E, 4, m), and the model's pointwise outputs."""
        m = self.m
        R = self.nq_s * self.nq_t
        N = self.N.reshape(4, R)
        G = self.G.reshape(4, R)
        Wt = self.W.reshape(R)
        # quadrature-point values as matrix products over all elements at once
        p = np.matmul(G.T, corners)  # (E, R, m)
        x = np.matmul(N.T, corners) if self.with_fields else np.zeros_like(p)
        pts = (x.reshape(-1, m), p.reshape(-1, m))
        out = self.model.tangent(*pts) if with_tangent else self.model.stress(*pts)
        n, mx = out[0].reshape(p.shape), out[1].reshape(p.shape)
        Fe = np.matmul(G * Wt, n)  # (E, 4, m)
        if self.with_fields:
            Fe += np.matmul(N * Wt, mx)
        return Fe, out

    def row_forces(self, X, rows):
        """The internal force of element rows on their lower and on their upper line.

        Parameters
        ----------
        X : ndarray, shape (n_s + 1, n_t + 1, m)
            Nodal fields.
        rows : array_like of int
            Element rows ``e`` (between lines ``e`` and ``e + 1``); the rows between the first and
            the last are integrated in one evaluation.

        Returns
        -------
        on_lower, on_upper : ndarray, shape (len(rows), n_t + 1, m)
            Row ``e``'s nodal forces on line ``e`` and on line ``e + 1``.
        """
        rows = np.asarray(rows)
        first, last = int(rows.min()), int(rows.max())
        nt = self.mesh.n_t
        Fe = self._element_forces(self._corners(X[first : last + 2]))[0].reshape(last - first + 1, nt, 4, -1)
        on_lower = np.zeros((len(Fe), nt + 1, self.m))
        on_upper = np.zeros_like(on_lower)
        on_lower[:, :-1] += Fe[:, :, 0]
        on_lower[:, 1:] += Fe[:, :, 2]
        on_upper[:, :-1] += Fe[:, :, 1]
        on_upper[:, 1:] += Fe[:, :, 3]
        return on_lower[rows - first], on_upper[rows - first]

    def internal_force(self, X, with_tangent=False):
        """``F_int`` of (4.82)_3 at all nodes, optionally the element tangents (4.85).

        ``X`` may also be a band of ``k + 1`` consecutive space lines (shape
        (k + 1, n_t + 1, m)); then only the ``k`` element rows between them
        are integrated (the recursive solver evaluates one slab at a time).

        Parameters
        ----------
        X : ndarray, shape (n_s + 1, n_t + 1, m)
            Nodal fields.
        with_tangent : bool, optional
            Also return the element tangents.

        Returns
        -------
        F : ndarray, shape (n_s + 1, n_t + 1, m)
            Nodal internal forces.
        Ke : ndarray, shape (n_s * n_t, 4, 4, m, m), if ``with_tangent``
            Element tangents ``dF_a / dX_b`` of the four corners, ordered
            ``(s0, t0), (s1, t0), (s0, t1), (s1, t1)``.
        """
        m = self.m
        R = self.nq_s * self.nq_t
        N = self.N.reshape(4, R)
        G = self.G.reshape(4, R)
        Wt = self.W.reshape(R)
        corners = self._corners(X)
        Fe, out = self._element_forces(corners, with_tangent)
        F = self._scatter(Fe)
        if not with_tangent:
            return F
        E = len(corners)

        def pair(A, B, H):
            AB = (A[:, None, :] * B[None, :, :] * Wt).reshape(16, R)
            return np.matmul(AB, H.reshape(E, R, m * m))  # (E, 16, m*m)

        n_p, n_x, m_p, m_x = (o.reshape(E, R, m, m) for o in out[2:])
        Ke = pair(G, G, n_p)
        if self.with_fields:
            Ke += pair(G, N, n_x)
            Ke += pair(N, G, m_p)
            Ke += pair(N, N, m_x)
        return F, Ke.reshape(E, 4, 4, m, m)

    # -- residual ------------------------------------------------------------
    def residual(self, z):
        """Residual vector of (4.81) in the block ordering of this module.

        Parameters
        ----------
        z : ndarray, shape (size,)
            Unknowns.

        Returns
        -------
        ndarray, shape (size,)
        """
        return self._residual(*self.unpack(z))

    def inertia_terms(self, X, V, with_tangent=False):
        """Inertia of the momentum equations of a model whose inertia depends on its configuration.

        The momenta and the forces ``dT/dx`` are interpolated from their nodal values, like the
        velocities: ``pi^h = sum_b N_b pi(Q_b, V_b)``, ``T_x^h = sum_b N_b T_x(Q_b, V_b)``.  The
        weak form's ``int N_a (d pi/dt - T_x)`` is then ``(M_s (x) C_t) Pi - (M_s (x) M_t) T_x``,
        which is the constant-inertia term ``A (M_s (x) C_t) V`` when ``pi = A v``.  The force is
        lumped to the nodes with the interpolation of the momentum rather than integrated at the
        Gauss points, so that both parts of Lagrange's ``d/dt (dT/dv) - dT/dx`` share one
        discretisation, second order like the bilinear fields; and each node's values depend on
        that node only, so the momentum equation of line ``i + 1`` still involves lines
        ``i .. i + 2`` only, and its tangent is the fixed stencils times one ``m x m`` block per node.

        Parameters
        ----------
        X, V : ndarray, shape (n_s + 1, n_t + 1, m)
            Nodal fields and rates of the whole mesh.
        with_tangent : bool, optional
            Also return the stencil blocks.

        Returns
        -------
        mom : ndarray, shape (n_s + 1, n_t, m)
            ``(M_s (x) C_t) Pi - (M_s (x) M_t) T_x`` plus, on the line ``s = L``, the end body's
            ``C_t Pi_end - M_t T_x,end`` (its ``end_kinetic_energy``).
        SQ, SV : ndarray, shape (n_s + 1, n_t, 3, 3, m, m), if ``with_tangent``
            Its derivatives by the fields and by the rates of the column node ``(i + di, j + dj)``
            of the row node ``(i, j)``, ``j = 1 .. n_t``, in the layout of :meth:`_stencil`.
        """
        mesh, model, m = self.mesh, self.model, self.m
        pts = (X.reshape(-1, m), V.reshape(-1, m))
        out = model.momentum_tangent(*pts) if with_tangent else model.momentum(*pts)
        end = model.end_momentum_tangent(X[-1], V[-1]) if with_tangent else model.end_momentum(X[-1], V[-1])
        pi, tx = out[0].reshape(X.shape), out[1].reshape(X.shape)
        mom = mesh.time_derivative(mesh.space_mass(pi)) - mesh.time_mass(mesh.space_mass(tx))
        mom[-1] += mesh.time_derivative(end[0]) - mesh.time_mass(end[1])
        if not with_tangent:
            return mom
        ns, nt = mesh.n_s, mesh.n_t
        # rows t_1 .. t_n of C_t and M_t, and row i of M_s, against the column offsets -1, 0, 1
        C_t, M_t = difference_bands(nt)[1:], mass_bands(mesh.h_t, nt)[1:]
        M_s = mass_bands(mesh.h_s, ns)
        # per node: d(pi^h)/dy folded with C_t and d(T_x^h)/dy with M_t, for y = the fields, the rates
        blocks = [(out[3], out[5]), (out[2], out[4])]
        end_blocks = [(end[3], end[5]), (end[2], end[4])]
        stencils = []
        for (d_pi, d_tx), (e_pi, e_tx) in zip(blocks, end_blocks):
            d_pi, d_tx = d_pi.reshape(X.shape + (m,)), d_tx.reshape(X.shape + (m,))
            S = np.zeros((ns + 1, nt, 3, 3, m, m))
            for dj in (-1, 0, 1):
                # time node j + dj of the rows j = 1 .. n_t (t_{n+1} lies outside: C_t, M_t vanish there)
                lo, hi = 1 + dj, min(nt + 1 + dj, nt + 1)
                k = hi - lo
                ct = C_t[:k, dj + 1][:, None, None]
                mt = M_t[:k, dj + 1][:, None, None]
                node = ct * d_pi[:, lo:hi] - mt * d_tx[:, lo:hi]  # (n_s + 1, k, m, m)
                for di in (-1, 0, 1):
                    # space node i + di of the rows i: row i of M_s against its column offset di
                    r0, r1 = max(0, -di), min(ns + 1, ns + 1 - di)
                    S[r0:r1, :k, di + 1, dj + 1] = M_s[r0:r1, di + 1][:, None, None, None] * node[r0 + di : r1 + di]
                S[-1, :k, 1, dj + 1] += ct * e_pi[lo:hi] - mt * e_tx[lo:hi]
            stencils.append(S)
        return mom, stencils[0], stencils[1]

    def _residual(self, X, V, F, Fint=None, inertia=None):
        mesh = self.mesh
        if Fint is None:
            Fint = self.internal_force(X)
        kin = mesh.time_derivative(X) - mesh.time_mass(V)
        if self.constant_inertia:
            mom = self.model.inertia * mesh.time_derivative(mesh.space_mass(V)) + Fint[:, 1:] - self.f_ext
            mom[-1] += self.end_inertia * mesh.time_derivative(V[-1])
        else:
            mom = (self.inertia_terms(X, V) if inertia is None else inertia) + Fint[:, 1:] - self.f_ext
        mom[0] += mesh.time_mass(F)
        servo = mesh.time_mass(X[-1]) - self.gamma_load
        # block ordering: [servo, kin_N], [mom_{i+1}, kin_i] ..., mom_0
        first = np.concatenate([servo[None], mom[:0:-1]], axis=0)  # (n_s+1, n_t, m)
        second = kin[::-1]
        lines = np.stack([first, second], axis=1)
        R = np.concatenate([lines.ravel(), mom[0].ravel()])
        return R if self.complete else R[self._rows_keep]

    # -- Jacobian ------------------------------------------------------------
    def _build_pattern(self):
        """Index arrays of every Jacobian entry and the CSR layout, built once.

        Every entry is generated exactly once: the constant blocks directly,
        the element tangents after summing them into a 3 x 3 node stencil
        (row node ``(i, j)``, column node ``(i + di, j + dj)``).  Rows are
        grouped for CSR by one stable sort; each Newton step then only
        gathers values.
        """
        mesh, m = self.mesh, self.m
        ns, nt = mesh.n_s, mesh.n_t
        I = np.arange(ns + 1)[:, None, None]
        j = np.arange(1, nt + 1)
        Jj = j[None, :, None]
        C = np.arange(m)[None, None, :]
        # time operators as (offset, coefficient over the test rows j) stencils
        C_t, M_t = difference_bands(nt)[1:], mass_bands(mesh.h_t, nt)[1:]
        d_stencil = [(off, C_t[:, off + 1]) for off in (-1, 0, 1)]
        m_stencil = [(off, M_t[:, off + 1]) for off in (-1, 0, 1)]
        M_s = mass_bands(mesh.h_s, ns)  # rows = lines 0..n_s
        rows, cols, vals = [], [], []

        def add(r, q, v, ok):
            r, q, v, ok = np.broadcast_arrays(r, q, v, ok)
            rows.append(r[ok])
            cols.append(q[ok])
            vals.append(v[ok].astype(float))

        for off, coef in d_stencil:
            jl = Jj + off
            ok = (jl >= 1) & (jl <= nt) & (coef[None, :, None] != 0)
            jl = np.clip(jl, 1, nt)
            cf = coef[None, :, None]
            add(self._kin(I, Jj, C), self._q(I, jl, C), cf, ok)  # C_t Q_i
            # A (M_s x C_t) V; a configuration-dependent inertia has its own stencil of the rates below
            for di in (-1, 0, 1) if self.constant_inertia else ():
                i2 = I + di
                mass = M_s[:, di + 1][:, None, None] * self.model.inertia[None, None, :]
                if di == 0:  # the point mass at s = L joins the diagonal of the last line
                    mass = mass + np.where(I == ns, 1.0, 0.0) * self.end_inertia[None, None, :]
                add(self._mom(I, Jj, C), self._v(np.clip(i2, 0, ns), jl, C), mass * cf, ok & (i2 >= 0) & (i2 <= ns))
        for off, coef in m_stencil:
            jl = Jj + off
            ok = (jl >= 1) & (jl <= nt) & (coef[None, :, None] != 0)
            jl = np.clip(jl, 1, nt)
            cf = coef[None, :, None]
            add(self._kin(I, Jj, C), self._v(I, jl, C), -cf, ok)  # - M_t V_i
            add(self._mom(0, Jj[0], C[0]), self._f(jl[0], C[0]), cf[0], ok[0])  # M_t f
            add(self._servo(Jj[0], C[0]), self._q(ns, jl[0], C[0]), cf[0], ok[0])  # M_t Q_N
        self._const_vals = np.concatenate(vals)

        # stencil entries: row node (i, j >= 1), column node (i + di, j + dj), components (c, d)
        sh = (ns + 1, nt, 3, 3, m, m)
        i_ = np.arange(ns + 1)[:, None, None, None, None, None]
        j_ = j[None, :, None, None, None, None]
        di = np.arange(-1, 2)[None, None, :, None, None, None]
        dj = np.arange(-1, 2)[None, None, None, :, None, None]
        c_ = np.arange(m)[None, None, None, None, :, None]
        d_ = np.arange(m)[None, None, None, None, None, :]
        ok = np.broadcast_to((i_ + di >= 0) & (i_ + di <= ns) & (j_ + dj >= 1) & (j_ + dj <= nt), sh)
        self._stencil_keep = ok.ravel()
        r = np.broadcast_to(self._mom(i_, j_, c_), sh).ravel()[self._stencil_keep]
        q = np.broadcast_to(self._q(np.clip(i_ + di, 0, ns), np.clip(j_ + dj, 1, nt), d_), sh).ravel()
        rows.append(r)
        cols.append(q[self._stencil_keep])
        if not self.constant_inertia:  # the same stencil on the rates: d mom / d V
            v = np.broadcast_to(self._v(np.clip(i_ + di, 0, ns), np.clip(j_ + dj, 1, nt), d_), sh).ravel()
            rows.append(r)
            cols.append(v[self._stencil_keep])

        rows = np.concatenate(rows)
        cols = np.concatenate(cols)
        self._order = np.argsort(rows, kind="stable")
        counts = np.bincount(rows, minlength=self.size)
        self._indptr = np.concatenate([[0], np.cumsum(counts)])
        self._indices = cols[self._order].astype(np.int32)
        self._nnz = len(rows)
        self._pattern_built = True

    @property
    def nnz(self):
        """Nonzeros of the whole Jacobian (builds its pattern)."""
        if not self._pattern_built:
            self._build_pattern()
        return self._nnz

    def _stencil(self, Ke):
        """Sum element tangents (E, 4, 4, m, m) into the node stencil, rows j >= 1."""
        ns, nt, m = self.mesh.n_s, self.mesh.n_t, self.m
        Ke = Ke.reshape(ns, nt, 4, 4, m, m)
        S = np.zeros((ns + 1, nt + 1, 3, 3, m, m))
        corner = ((0, 0), (1, 0), (0, 1), (1, 1))
        for a, (ia, ja) in enumerate(corner):
            for b, (ib, jb) in enumerate(corner):
                S[ia : ia + ns, ja : ja + nt, ib - ia + 1, jb - ja + 1] += Ke[:, :, a, b]
        return S[:, 1:]

    def jacobian(self, z):
        """Exact tangent (4.84)/(4.85) as CSR, and the residual at ``z``.

        Parameters
        ----------
        z : ndarray, shape (size,)
            Unknowns.

        Returns
        -------
        J : scipy.sparse.csr_matrix, shape (size, size)
        R : ndarray, shape (size,)
        """
        if not self._pattern_built:
            self._build_pattern()
        X, V, F = self.unpack(z)
        Fint, Ke = self.internal_force(X, with_tangent=True)
        inertia = None
        if self.constant_inertia:
            vals = np.concatenate([self._const_vals, self._stencil(Ke).ravel()[self._stencil_keep]])
        else:
            inertia, SQ, SV = self.inertia_terms(X, V, with_tangent=True)
            keep = self._stencil_keep
            vals = np.concatenate([self._const_vals, (self._stencil(Ke) + SQ).ravel()[keep], SV.ravel()[keep]])
        n = self.size_full
        import scipy.sparse as sp  # only the simultaneous solvers assemble the whole matrix

        J = sp.csr_matrix((vals[self._order], self._indices, self._indptr), shape=(n, n))
        if not self.complete:
            J = J[self._rows_keep][:, self._cols_keep]
        return J, self._residual(X, V, F, Fint, inertia)

    def block_ranges(self):
        """Row/column ranges of the diagonal blocks of the block-triangular Jacobian.

        Only with every field prescribed at ``s = L`` and actuated at
        ``s = 0``: then both ends carry full Cauchy data and block forward
        substitution applies.
        """
        if not self.complete:
            raise ValueError("the space march needs every field prescribed at s = L and actuated at s = 0")
        ns = self.mesh.n_s
        starts = [b * self.block for b in range(ns + 2)] + [self.size]
        return list(zip(starts[:-1], starts[1:]))
