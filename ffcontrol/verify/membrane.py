"""Forward verification of a membrane plan by an independent semi-discrete model (no Exudyn element fits).

Exudyn has no nonlinear two-dimensional continuum element for a plane-stress
membrane driven by an edge traction, so the check is :func:`simulate_membrane`:
a model written for this purpose from scratch (numpy/scipy only, no code
shared with the space-time planner) — its own Q4 mesh (twice as fine as the
plan's in each direction), a hand-written St. Venant–Kirchhoff plane-stress
force, lumped masses and explicit central differences.
:func:`verify_membrane` drives it by the plan's traction (piecewise linear
along the edge, linear in time) and compares its prescribed (right) edge with
the prescription.

The free membrane has no stiffness against rigid rotation, so whatever
angular momentum the two discretisations disagree on at the end of the
motion turns into a slow rotation that the check sees growing after ``t_f``
(about 1e-4 kg m^2/s on Ex. 4.31, a few millimetres at the end of the
window); ``max_tracking_error_during_motion_m`` is the error up to ``t_f``.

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
* Stability limit: ``omega_max`` is only a valid bound while the stiffness
  stays near that of the initial state (small strains, any rotation).  Large
  strain changes during a run are not re-checked; a blow-up raises.
* **Lumped mass** (row sums of the consistent mass ``int rho h N_a N_b ds``;
  positive for bilinear elements).
* Load: the traction (force per unit reference edge length that the actuator
  applies) on the left edge ``s_1 = origin_1``, piecewise linear in ``s_2`` on
  the given knots and linear in time between ``t_nodes``.  Its nodal loads are
  integrated exactly: every edge segment of the mesh is split at the knots
  inside it and each piece gets 2-point Gauss (the integrand is quadratic).
  All other edges are traction free.
* Time integration: **explicit central differences** in velocity-Verlet form
  (symplectic, non-dissipative, second order) with a step below the
  stability limit ``2 / omega_max`` of the linearised system at the initial
  state (``omega_max`` from the lumped-mass eigenproblem, times ``cfl``).
  Every interval between ``t_nodes`` is cut into a whole number of equal
  substeps, so the states at ``t_nodes`` are computed, not interpolated.

Discrete energy balance: the work of the traction is accumulated as
``sum (f_n + f_{n+1}) / 2 . (x_{n+1} - x_n)``; ``E_kin + E_el - work`` is then
constant up to ``O(dt^2)``.  Linear momentum changes by exactly the
trapezoidal impulse of the (piecewise linear in time) traction because the
internal forces sum to zero.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ffcontrol.verify.result import Verification

REFINE = 2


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


class MembraneRun(NamedTuple):
    """Result of :func:`simulate_membrane` (unpacks as a 6-tuple).

    Attributes
    ----------
    t : ndarray (N_t,)
        The output times, ``t_nodes`` [s].
    X : ndarray (N_t, n1+1, n2+1, 2)
        Nodal positions [m].
    right : ndarray (N_t, n2+1, 2)
        Positions of the right edge [m].
    energy : ndarray (N_t,)
        Kinetic plus elastic energy [J].
    work : ndarray (N_t,)
        Work done by the traction since ``t_nodes[0]`` [J].
    info : dict
        Scheme, steps and diagnostics (see :func:`simulate_membrane`).
    """

    t: np.ndarray  # (N_t,) the t_nodes
    X: np.ndarray  # (N_t, n1+1, n2+1, 2) nodal positions
    right: np.ndarray  # (N_t, n2+1, 2) right-edge positions
    energy: np.ndarray  # (N_t,) kinetic + elastic
    work: np.ndarray  # (N_t,) work done by the traction since t_nodes[0]
    info: dict


def simulate_membrane(
    E, nu, rho, thickness, origin, size, n1, n2, t_nodes, traction_knots_s2, traction, steps, x0=None, cfl=0.8
):
    """Forward simulation of the membrane under a left-edge traction, from rest.

    Parameters
    ----------
    E, nu, rho, thickness : float
        Young's modulus, Poisson's ratio, density (per volume), thickness.
    origin, size : (2,)
        Reference rectangle ``origin + [0, size_1] x [0, size_2]``.
    n1, n2 : int
        Elements along ``s_1`` and ``s_2``.
    t_nodes : (N_t,)
        Strictly increasing times of the traction values (and of the output).
    traction_knots_s2 : (n_knots,)
        Absolute ``s_2`` coordinates of the traction knots; must cover the edge.
    traction : (N_t, n_knots, 2)
        Traction (force per unit reference edge length applied to the body),
        linear in time between ``t_nodes``, piecewise linear in ``s_2``.
    steps : int
        Minimum number of time steps over ``[t_nodes[0], t_nodes[-1]]``; more
        are taken if stability needs them.
    x0 : (n1+1, n2+1, 2) or (n_nodes, 2), optional
        Initial positions (at rest); default the reference nodes.
    cfl : float
        Step as a fraction of the stability limit ``2 / omega_max``.

    Returns
    -------
    MembraneRun
        ``(t, X, right, energy, work, info)``; ``info`` holds ``scheme``,
        ``mass``, ``dt`` (largest step), ``dt_min``, ``dt_stable`` (``2 /
        omega_max``), ``omega_max``, ``steps``, ``steps_requested``,
        ``stability_limited``, ``runtime_s``, ``velocities`` (N_t, n1+1, n2+1, 2),
        ``momentum`` (N_t, 2), ``elastic``/``kinetic`` (N_t,).

    Raises
    ------
    RuntimeError
        If the state becomes non-finite.
    """
    t0_wall = time.perf_counter()
    fe = MembraneFE(E, nu, rho, thickness, origin, size, n1, n2)
    t_nodes = np.asarray(t_nodes, float)
    if t_nodes.ndim != 1 or len(t_nodes) < 2 or np.any(np.diff(t_nodes) <= 0) or not np.all(np.isfinite(t_nodes)):
        raise ValueError("t_nodes must be finite, strictly increasing, at least two")
    traction = np.asarray(traction, float)
    knots = np.asarray(traction_knots_s2, float)
    if traction.shape != (len(t_nodes), len(knots), 2):
        raise ValueError(f"traction must have shape {(len(t_nodes), len(knots), 2)} (got {traction.shape})")
    if int(steps) < 1:
        raise ValueError(f"steps must be >= 1 (got {steps!r})")
    L = fe.edge_load_matrix(knots)
    G = np.einsum("jk,tkm->tjm", L, traction)  # left-edge nodal loads at t_nodes (N_t, n2+1, 2)

    X = fe.ref.reshape(-1, 2).copy() if x0 is None else fe._flat(x0).copy()
    V = np.zeros_like(X)
    minv = 1.0 / fe.mass[:, None]
    left = fe.left

    omega = fe.omega_max(X)
    T = t_nodes[-1] - t_nodes[0]
    dt_stable = 2.0 / omega if omega > 0 else np.inf
    dt_target = min(cfl * dt_stable, T / int(steps))
    n_sub = np.maximum(1, np.ceil(np.diff(t_nodes) / dt_target * (1 - 1e-12)).astype(int))

    n_t = len(t_nodes)
    X_out = np.empty((n_t,) + X.shape)
    V_out = np.empty_like(X_out)
    e_el, e_kin, work = np.empty(n_t), np.empty(n_t), np.zeros(n_t)
    X_out[0], V_out[0] = X, V
    e_el[0], e_kin[0] = fe.elastic_energy(X), fe.kinetic_energy(V)

    fext = np.zeros_like(X)
    fext[left] = G[0]
    acc = minv * (fext - fe.internal_force(X))
    W = 0.0
    with np.errstate(over="ignore", invalid="ignore"):  # a blow-up ends in the RuntimeError below
        for k in range(n_t - 1):
            m = int(n_sub[k])
            dt = (t_nodes[k + 1] - t_nodes[k]) / m
            for n in range(1, m + 1):
                V += 0.5 * dt * acc
                dX = dt * V
                X += dX
                lam = n / m
                f_new = (1 - lam) * G[k] + lam * G[k + 1]
                W += 0.5 * float(np.sum((fext[left] + f_new) * dX[left]))
                fext[left] = f_new
                acc = minv * (fext - fe.internal_force(X))
                V += 0.5 * dt * acc
                if not np.isfinite(X).all() or not np.isfinite(V).all():
                    t_bad = t_nodes[k] + n * dt
                    raise RuntimeError(
                        f"simulate_membrane: non-finite state at t = {t_bad:.6g} s "
                        f"(dt = {dt:.3g} s, stability limit 2/omega_max = {dt_stable:.3g} s)"
                    )
            X_out[k + 1], V_out[k + 1] = X, V
            e_el[k + 1], e_kin[k + 1], work[k + 1] = fe.elastic_energy(X), fe.kinetic_energy(V), W

    shape = (n_t, fe.n1 + 1, fe.n2 + 1, 2)
    X_out, V_out = X_out.reshape(shape), V_out.reshape(shape)
    dts = np.diff(t_nodes) / n_sub
    info = {
        "scheme": "explicit central differences (velocity Verlet), lumped mass",
        "mass": "lumped (row sums of the consistent Q4 mass)",
        "dt": float(dts.max()),
        "dt_min": float(dts.min()),
        "dt_stable": float(dt_stable),
        "omega_max": omega,
        "cfl": float(cfl),
        "steps": int(n_sub.sum()),
        "steps_requested": int(steps),
        "stability_limited": bool(cfl * dt_stable < T / int(steps)),
        "runtime_s": time.perf_counter() - t0_wall,
        "velocities": V_out,
        "momentum": np.einsum("a,tam->tm", fe.mass, V_out.reshape(n_t, -1, 2)),
        "elastic": e_el,
        "kinetic": e_kin,
    }
    return MembraneRun(t_nodes.copy(), X_out, X_out[:, -1].copy(), e_el + e_kin, work, info)


# ---------------------------------------------------------------------------
# the verification of a plan
# ---------------------------------------------------------------------------
def verify_membrane(result, scene, refine=REFINE, steps=None):
    """Simulate the membrane forward with the planned traction; the error of its prescribed edge.

    Parameters
    ----------
    result : ffcontrol.membrane.MembranePlan
        The plan: its time nodes, traction and prescribed edge motion.
    scene : ffcontrol.scene.Scene
        The membrane's material, reference rectangle, mesh and ``verify.steps``.
    refine : int
        Elements of the forward model per element of the plan, in each direction.
    steps : int, optional
        Least number of time steps (default ``verify.steps``, else four per
        time element of the plan); stability may ask for more.

    Returns
    -------
    ffcontrol.verify.Verification
        ``prescribed`` and ``simulated`` hold the mean position of the
        prescribed edge; ``error`` is the largest distance of an edge node
        from its target at each output time.
    """
    t_wall = time.perf_counter()
    n1, n2 = scene["membrane.elements"]
    run = simulate_membrane(
        scene["membrane.E"],
        scene["membrane.nu"],
        scene["membrane.rho"],
        scene["membrane.thickness"],
        scene["membrane.origin"],
        scene["membrane.size"],
        refine * n1,
        refine * n2,
        result.t,
        result.traction_s2,
        result.traction,
        steps=int(steps or scene["verify.steps"] or 4 * (len(result.t) - 1)),
    )
    if not np.all(np.isfinite(run.right)):
        raise RuntimeError("the forward simulation of the membrane returned non-finite positions")
    o, a = scene["membrane.origin"], scene["membrane.size"]
    s2 = o[1] + np.linspace(0.0, a[1], refine * n2 + 1)
    ref = np.stack([np.full_like(s2, o[0] + a[0]), s2], axis=1)
    target = ref[None] + result.gamma[:, None, :]
    gap = np.linalg.norm(run.right - target, axis=2)
    prescribed, simulated = target.mean(axis=1), run.right.mean(axis=1)
    info = run.info
    t0, tf = result.trajectory.t0, result.trajectory.tf
    during = (result.t >= (result.t[0] if t0 is None else t0)) & (result.t <= (result.t[-1] if tf is None else tf))
    return Verification(
        t=result.t.copy(),
        prescribed=prescribed,
        simulated=simulated,
        error=gap.max(axis=1),
        distance=float(np.sum(np.linalg.norm(np.diff(result.gamma, axis=0), axis=1))),
        runtime_s=time.perf_counter() - t_wall,
        size=float(scene["membrane.size"][0]),
        settings={
            "model": f"independent Q4 membrane, {refine * n1} x {refine * n2} elements, lumped mass, "
            f"central differences",
            "elements": refine * n1 * refine * n2,
            "steps": int(info["steps"]),
            "time_step_s": float(info["dt"]),
            "integrator": info["scheme"],
            "energy_balance_relative": _energy_balance(run),
            "max_edge_shape_error_m": float((gap - gap.mean(axis=1, keepdims=True)).max()),
            "max_tracking_error_during_motion_m": float(gap.max(axis=1)[during].max()),
        },
        extra={"right_edge": run.right, "right_target": target},
    )


def _energy_balance(run):
    e = run.energy - run.work
    scale = max(np.abs(run.work).max(), np.abs(run.energy).max(), 1e-300)
    return float(np.abs(e - e[0]).max() / scale)
