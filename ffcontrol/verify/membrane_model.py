"""The semi-discrete plane-stress membrane that checks a membrane plan: a structured Q4 mesh, a
St. Venant–Kirchhoff force and lumped masses.

Written for the forward check from scratch (numpy/scipy only, no code shared with the space-time
planner); :func:`ffcontrol.verify.membrane_simulation.simulate_membrane` integrates it in time.

Model
-----
* Reference domain ``origin + [0, size_1] x [0, size_2]``, ``n1 x n2`` bilinear
  Q4 elements, node ``(i, j)`` (``i`` along ``s_1``) numbered ``i (n2 + 1) + j``,
  element nodes counter-clockwise from the lower left corner.
* St. Venant–Kirchhoff in plane stress, per unit reference area (thickness
  ``h``): ``E = (F^T F - I) / 2``, ``S = h (lam_bar tr(E) I + 2 mu E)``,
  ``P = F S``, ``W = h (mu E:E + lam_bar / 2 (tr E)^2)`` with
  ``mu = E / (2 (1 + nu))``, ``lam_bar = E nu / (1 - nu^2)``.
* Internal nodal forces ``f_a = int P grad_s N_a ds`` (2 x 2 Gauss), so that
  ``M a + f_int(x) = f_ext(t)``.  Vectorised over all elements and Gauss
  points: ``F`` and the scatter of ``P`` go through one sparse matrix of the
  shape-function gradients (``D``, ``D^T``), the law is written component by
  component (about 3x faster than batched 2 x 2 products);
  :meth:`MembraneFE.internal_force_einsum` is the plain einsum gather/scatter
  version, kept as a cross-check.
* **Lumped mass** (row sums of the consistent mass ``int rho h N_a N_b ds``;
  positive for bilinear elements).
* Load: the traction (force per unit reference edge length that the actuator
  applies) on the left edge ``s_1 = origin_1``, piecewise linear in ``s_2`` on
  the given knots and linear in time between ``t_nodes``.  Its nodal loads are
  integrated exactly: every edge segment of the mesh is split at the knots
  inside it and each piece gets 2-point Gauss (the integrand is quadratic).
  All other edges are traction free.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


# ---------------------------------------------------------------------------
# structured Q4 mesh
# ---------------------------------------------------------------------------
_XI = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])  # element corners (reference square)
_G = 1.0 / np.sqrt(3.0)
_GP = np.array([[-_G, -_G], [_G, -_G], [_G, _G], [-_G, _G]])  # 2 x 2 Gauss, weights 1


def _q4_shape(pts):
    """Shape functions (g, 4) and their reference gradients (g, 4, 2) at points (g, 2) of [-1, 1]^2."""
    xi, eta = pts[:, 0:1], pts[:, 1:2]
    N = 0.25 * (1 + xi * _XI[:, 0]) * (1 + eta * _XI[:, 1])
    dN = np.stack([0.25 * _XI[:, 0] * (1 + eta * _XI[:, 1]), 0.25 * _XI[:, 1] * (1 + xi * _XI[:, 0])], axis=-1)
    return N, dN


def structured_q4(origin, size, n1, n2):
    """Nodes and element connectivity of a structured rectangle of Q4 elements.

    Parameters
    ----------
    origin : array_like, shape (2,)
        Lower left corner [m].
    size : array_like, shape (2,)
        Side lengths along ``s_1`` and ``s_2`` [m].
    n1, n2 : int
        Elements along ``s_1`` and ``s_2``, at least 1.

    Returns
    -------
    nodes : ndarray (n1+1, n2+1, 2)
        Node ``(i, j)`` at ``origin + (i size_1 / n1, j size_2 / n2)``.
    elements : ndarray (n1 n2, 4)
        Node numbers ``i (n2 + 1) + j`` of each element, counter-clockwise from the lower left.

    Raises
    ------
    ValueError
        ``n1`` or ``n2`` below 1.
    """
    n1, n2 = int(n1), int(n2)
    if n1 < 1 or n2 < 1:
        raise ValueError(f"n1, n2 must be >= 1 (got {n1}, {n2})")
    o, a = np.asarray(origin, float), np.asarray(size, float)
    s1 = o[0] + np.linspace(0.0, a[0], n1 + 1)
    s2 = o[1] + np.linspace(0.0, a[1], n2 + 1)
    nodes = np.stack(np.meshgrid(s1, s2, indexing="ij"), axis=-1)
    num = np.arange((n1 + 1) * (n2 + 1)).reshape(n1 + 1, n2 + 1)
    elements = np.stack([num[:-1, :-1], num[1:, :-1], num[1:, 1:], num[:-1, 1:]], axis=-1).reshape(-1, 4)
    return nodes, elements


# ---------------------------------------------------------------------------
# the semi-discrete membrane
# ---------------------------------------------------------------------------
class MembraneFE:
    """Semi-discrete plane-stress SVK membrane on a structured Q4 mesh.

    Positions are arrays ``X`` of shape (n_nodes, 2) or (n1+1, n2+1, 2).

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    nu : float
        Poisson's ratio, in [0, 0.5).
    rho : float
        Density per unit volume [kg/m^3].
    thickness : float
        Thickness ``h`` [m].
    origin, size : array_like, shape (2,)
        Reference rectangle ``origin + [0, size_1] x [0, size_2]`` [m].
    n1, n2 : int
        Elements along ``s_1`` and ``s_2``.

    Attributes
    ----------
    ref : ndarray (n1+1, n2+1, 2)
        Reference nodes.
    elements : ndarray (n_el, 4)
        Node numbers of each element (see :func:`structured_q4`).
    mass : ndarray (n_nodes,)
        Lumped nodal masses.
    left, right : ndarray (n2+1,)
        Node numbers of the left and right edges, by increasing ``s_2``.

    Raises
    ------
    ValueError
        A material constant out of range, or a degenerate mesh.
    """

    def __init__(self, E, nu, rho, thickness, origin, size, n1, n2):
        if not (E > 0 and rho > 0 and thickness > 0):
            raise ValueError("E, rho and thickness must be positive")
        if not 0 <= nu < 0.5:
            raise ValueError(f"nu must lie in [0, 0.5) (got {nu!r})")
        self.E, self.nu, self.rho, self.h = float(E), float(nu), float(rho), float(thickness)
        self.mu = self.E / (2 * (1 + self.nu))
        self.lam_bar = self.E * self.nu / (1 - self.nu**2)
        self.n1, self.n2 = int(n1), int(n2)
        self.origin, self.size = np.asarray(origin, float), np.asarray(size, float)
        self.ref, self.elements = structured_q4(origin, size, n1, n2)
        self.n_nodes = (self.n1 + 1) * (self.n2 + 1)
        S = self.ref.reshape(-1, 2)
        N, dN = _q4_shape(_GP)  # (g, 4), (g, 4, 2)
        Se = S[self.elements]  # (e, 4, 2)
        J = np.einsum("eai,gaj->egij", Se, dN)  # ds_i / dxi_j
        detJ = np.linalg.det(J)
        if np.any(detJ <= 0):
            raise ValueError("degenerate reference mesh")
        self.dN = np.einsum("gak,egkj->egaj", dN, np.linalg.inv(J))  # dN_a / ds_j  (e, g, 4, 2)
        self.wdet = detJ  # Gauss weights are 1
        self._dNw = self.dN * detJ[:, :, None, None]
        m_el = self.rho * self.h * np.einsum("ga,eg->ea", N, detJ)
        self.mass = np.bincount(self.elements.ravel(), weights=m_el.ravel(), minlength=self.n_nodes)
        num = np.arange(self.n_nodes).reshape(self.n1 + 1, self.n2 + 1)
        self.left, self.right = num[0], num[-1]
        # D (2 n_q, n_nodes): row j n_q + q holds dN_a/ds_j at quadrature point q = (e, g)
        n_q = self.dN.shape[0] * self.dN.shape[1]
        rows = (np.arange(2)[:, None, None] * n_q + np.arange(n_q).reshape(-1, 1)[None]).repeat(4, axis=2)
        cols = np.broadcast_to(np.repeat(self.elements, self.dN.shape[1], axis=0)[None], rows.shape)
        vals = np.moveaxis(self.dN.reshape(n_q, 4, 2), 2, 0)
        self._D = sp.csr_matrix((vals.ravel(), (rows.ravel(), cols.ravel())), shape=(2 * n_q, self.n_nodes))
        self._DT = self._D.T.tocsr()
        self._n_q = n_q
        self._w = self.wdet.ravel()

    # -- kinematics and law ------------------------------------------------
    def _flat(self, X):
        X = np.asarray(X, float).reshape(-1, 2)
        if len(X) != self.n_nodes:
            raise ValueError(f"expected {self.n_nodes} nodes, got {len(X)}")
        return X

    def gradients(self, X):
        """Deformation gradients at the Gauss points.

        Parameters
        ----------
        X : ndarray (n_nodes, 2) or (n1+1, n2+1, 2)
            Nodal positions [m].

        Returns
        -------
        ndarray (n_el, 4, 2, 2)
            ``F[e, g, i, j] = d x_i / d s_j``.
        """
        G = (self._D @ self._flat(X)).reshape(2, self._n_q, 2)  # [j, q, i] = d x_i / d s_j
        return G.transpose(1, 2, 0).reshape(self.dN.shape[0], self.dN.shape[1], 2, 2)

    def stress(self, F):
        """Green strain, second and first Piola–Kirchhoff stress (per unit reference area).

        Parameters
        ----------
        F : array_like (..., 2, 2)
            Deformation gradients.

        Returns
        -------
        E, S, P : ndarray (..., 2, 2)
            Green strain, and the stresses times the thickness [N/m].
        """
        F = np.asarray(F, float)
        F11, F12, F21, F22 = F[..., 0, 0], F[..., 0, 1], F[..., 1, 0], F[..., 1, 1]
        E11 = 0.5 * (F11 * F11 + F21 * F21 - 1.0)
        E22 = 0.5 * (F12 * F12 + F22 * F22 - 1.0)
        E12 = 0.5 * (F11 * F12 + F21 * F22)
        lt = self.lam_bar * (E11 + E22)
        S11 = self.h * (lt + 2 * self.mu * E11)
        S22 = self.h * (lt + 2 * self.mu * E22)
        S12 = self.h * (2 * self.mu * E12)
        Eg = np.stack([np.stack([E11, E12], -1), np.stack([E12, E22], -1)], -2)
        S = np.stack([np.stack([S11, S12], -1), np.stack([S12, S22], -1)], -2)
        P = np.stack(
            [
                np.stack([F11 * S11 + F12 * S12, F11 * S12 + F12 * S22], -1),
                np.stack([F21 * S11 + F22 * S12, F21 * S12 + F22 * S22], -1),
            ],
            -2,
        )
        return Eg, S, P

    def internal_force(self, X):
        """Nodal internal forces ``f_a = int P grad N_a ds``.

        Parameters
        ----------
        X : ndarray (n_nodes, 2) or (n1+1, n2+1, 2)
            Nodal positions [m].

        Returns
        -------
        ndarray (n_nodes, 2)
            Forces [N].
        """
        _, _, P = self.stress(self.gradients(X))
        wP = P.reshape(self._n_q, 2, 2) * self._w[:, None, None]  # [q, i, j]
        return self._DT @ wP.transpose(2, 0, 1).reshape(2 * self._n_q, 2)  # sum_j,q dN_a/ds_j w P_ij

    def internal_force_einsum(self, X):
        """The same force element by element (einsum gather and scatter); a cross-check of the sparse operator.

        Parameters
        ----------
        X : ndarray (n_nodes, 2) or (n1+1, n2+1, 2)
            Nodal positions [m].

        Returns
        -------
        ndarray (n_nodes, 2)
            Forces [N], equal to :meth:`internal_force` up to round-off.
        """
        Xe = self._flat(X)[self.elements]
        F = np.einsum("eai,egaj->egij", Xe, self.dN)
        _, _, P = self.stress(F)
        fe = np.einsum("egij,egaj,eg->eai", P, self.dN, self.wdet)
        dof = (2 * self.elements[:, :, None] + np.arange(2)).ravel()
        return np.bincount(dof, weights=fe.ravel(), minlength=2 * self.n_nodes).reshape(-1, 2)

    def elastic_energy(self, X):
        """Stored energy of the membrane (2 x 2 Gauss).

        Parameters
        ----------
        X : ndarray (n_nodes, 2) or (n1+1, n2+1, 2)
            Nodal positions [m].

        Returns
        -------
        float
            Energy [J].
        """
        Eg, _, _ = self.stress(self.gradients(X))
        tr = Eg[..., 0, 0] + Eg[..., 1, 1]
        W = self.h * (self.mu * np.einsum("...ij,...ij->...", Eg, Eg) + 0.5 * self.lam_bar * tr**2)
        return float(np.sum(W * self.wdet))

    def kinetic_energy(self, V):
        """Kinetic energy with the lumped masses.

        Parameters
        ----------
        V : ndarray (n_nodes, 2) or (n1+1, n2+1, 2)
            Nodal velocities [m/s].

        Returns
        -------
        float
            Energy [J].
        """
        V = self._flat(V)
        return float(0.5 * np.sum(self.mass[:, None] * V * V))

    def tangent_stiffness(self, X):
        """``K = d f_int / d X`` (sparse, dofs ordered node-major: 2 a + i).

        Parameters
        ----------
        X : ndarray (n_nodes, 2) or (n1+1, n2+1, 2)
            Nodal positions [m].

        Returns
        -------
        scipy.sparse.csr_matrix (2 n_nodes, 2 n_nodes)
            Tangent stiffness [N/m].
        """
        F = self.gradients(X)
        _, S, _ = self.stress(F)
        I = np.eye(2)
        h, lb, mu = self.h, self.lam_bar, self.mu
        C = h * (
            lb * np.einsum("mj,nl->mjnl", I, I) + mu * (np.einsum("mn,jl->mjnl", I, I) + np.einsum("ml,jn->mjnl", I, I))
        )
        # A_iJkL = dP_iJ / dF_kL = delta_ik S_JL + F_iM C_MJNL F_kN
        A = np.einsum("ik,egJL->egiJkL", I, S) + np.einsum("egim,egkn,mjnl->egijkl", F, F, C, optimize=True)
        Ke = np.einsum("egaj,egijkl,egbl->eaibk", self._dNw, A, self.dN, optimize=True)
        dof = 2 * self.elements[:, :, None] + np.arange(2)  # (e, 4, 2)
        rows = np.broadcast_to(dof[:, :, :, None, None], Ke.shape).ravel()
        cols = np.broadcast_to(dof[:, None, None, :, :], Ke.shape).ravel()
        n = 2 * self.n_nodes
        return sp.csr_matrix((Ke.ravel(), (rows, cols)), shape=(n, n))

    def omega_max(self, X):
        """Highest angular frequency of ``M^-1 K(X)`` (lumped ``M``).

        Parameters
        ----------
        X : ndarray (n_nodes, 2) or (n1+1, n2+1, 2)
            Nodal positions the stiffness is linearised at [m].

        Returns
        -------
        float
            ``omega_max`` [rad/s].
        """
        K = self.tangent_stiffness(X)
        d = 1.0 / np.sqrt(np.repeat(self.mass, 2))
        Kt = sp.diags(d) @ K @ sp.diags(d)
        Kt = 0.5 * (Kt + Kt.T)
        try:  # ARPACK: far cheaper than a dense eigvalsh already at a few hundred dofs
            lam = spla.eigsh(Kt, k=1, which="LA", tol=1e-8, return_eigenvectors=False)[0]
        except (spla.ArpackNoConvergence, ValueError, TypeError):
            lam = np.linalg.eigvalsh(Kt.toarray())[-1]
        return float(np.sqrt(max(lam, 0.0)))

    # -- load ---------------------------------------------------------------
    def edge_load_matrix(self, knots):
        """``L`` (n2+1, n_knots): left-edge nodal loads ``L @ t_knots`` of a traction piecewise linear on ``knots``.

        Exact: each mesh segment is split at the knots inside it, 2-point Gauss per piece.

        Parameters
        ----------
        knots : array_like (n_knots,)
            Strictly increasing ``s_2`` of the traction knots, covering the left edge [m].

        Returns
        -------
        ndarray (n2+1, n_knots)
            ``L``, so that the nodal loads are ``L @ t_knots`` [m times the traction's unit].

        Raises
        ------
        ValueError
            Knots that do not increase or do not cover the edge.
        """
        knots = np.asarray(knots, float)
        if knots.ndim != 1 or len(knots) < 2 or np.any(np.diff(knots) <= 0):
            raise ValueError("traction_knots_s2 must be strictly increasing, at least two")
        s2 = self.ref[0, :, 1]
        tol = 1e-12 * max(1.0, abs(s2[-1]))
        if knots[0] > s2[0] + tol or knots[-1] < s2[-1] - tol:
            raise ValueError(f"traction knots [{knots[0]}, {knots[-1]}] must cover the left edge [{s2[0]}, {s2[-1]}]")
        xg, wg = np.polynomial.legendre.leggauss(2)
        eye = np.eye(len(knots))
        L = np.zeros((len(s2), len(knots)))
        for j in range(len(s2) - 1):  # setup only: the time loop uses L
            a, b = s2[j], s2[j + 1]
            cuts = np.concatenate([[a], knots[(knots > a) & (knots < b)], [b]])
            lo, hi = cuts[:-1, None], cuts[1:, None]
            pts = (0.5 * (lo + hi) + 0.5 * (hi - lo) * xg).ravel()
            w = (0.5 * (hi - lo) * wg).ravel()
            phi = np.stack([np.interp(pts, knots, eye[k]) for k in range(len(knots))], axis=1)
            Nb = (pts - a) / (b - a)
            L[j] += np.einsum("p,p,pk->k", w, 1 - Nb, phi)
            L[j + 1] += np.einsum("p,p,pk->k", w, Nb, phi)
        return L
