"""Spatial geometrically exact (Simo-Reissner) beam, thesis Sec. 2.2.

The reference is straight, homogeneous and stress free along the world x axis; the material frame has
``d1`` along the axis and ``d2, d3`` in the cross-section.  The six fields are the axis position ``x``
and the rotation vector ``psi`` of the cross-section's rotation ``R = exp(psi x)`` (world <- material).
With the coefficients

``a = sin(phi)/phi``, ``b = (1 - cos(phi))/phi^2``, ``c = (phi - sin(phi))/phi^3``, ``phi = |psi|``,

``R = I + a psi x + b (psi x)^2`` and the tangent operator is ``T = I + b psi x + c (psi x)^2``.  The
material strains of (2.39), written with ``d1`` as the axis, are

* ``Gamma = R^T x'``: axial stretch ``Gamma_1``, shears ``Gamma_2, Gamma_3``,
* ``K = T^T psi'`` (from ``R^T R' = K x``): torsion ``K_1``, bending ``K_2, K_3``,

and the material angular velocity is likewise ``Omega = T^T psi_dot``; in the thesis's notation (2.55)
``T^T`` takes the place of the Euler-angle matrix ``R``.  The stored energy extends (2.57) to space:

``W = EA/4 (G1^2 - 2 ln G1 - 1) + 1/2 (GA2 G2^2 + GA3 G3^2) + 1/2 (GJ K1^2 + EI2 K2^2 + EI3 K3^2)``,

and the kinetic energy ``T = 1/2 rhoA |x_dot|^2 + 1/2 Omega . diag(rhoJ, rhoI2, rhoI3) Omega`` gives the
configuration-dependent inertia of (2.64)-(2.68) with ``r = r_S`` (``q = 0``).  With ``psi = (0, 0,
theta)`` and ``z = 0`` the model is exactly the planar beam of :mod:`flexible.models.beam`: ``Gamma_1``
is its ``gamma3``, ``Gamma_2`` its ``gamma1``, ``K_3`` its ``kappa``.

The rotation vector has no singularity below one full turn: ``T`` is invertible while ``|psi| < 2 pi``
and singular at ``|psi| = 2 pi``, where ``psi`` and ``R`` stop being one-to-one near the state.
:meth:`SpatialBeam.rotation_margin` tells how far a configuration is from that limit.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from flexible.models.base import Continuum1D, EndCondition

COMPONENTS = ("x", "y", "z", "psi_x", "psi_y", "psi_z")

#: ``phi^2`` below which ``a, b, c`` come from their Taylor series (the closed forms cancel there)
_SERIES_BELOW = 0.25
_TERMS = 8  # up to phi^14: what is left out is below 1e-20, its second derivatives below 1e-16


def _series(phi2, first):
    """``sum_k (-1)^k phi^(2k) / (2k + first)!``, the series of ``a`` (first 1), ``b`` (2) and ``c`` (3)."""
    out = 0.0
    for k in reversed(range(_TERMS)):
        out = out * phi2 + (-1) ** k / math.factorial(2 * k + first)
    return out


def rotation_coefficients(phi2, lib=np):
    """The coefficients ``a, b, c`` of ``R`` and ``T`` as functions of ``phi^2 = psi . psi``.

    Below ``phi^2 = 1/4`` they are Taylor series: the closed forms cancel there, worst in their
    second derivatives.  In that range the closed forms are evaluated at a harmless argument
    instead of ``phi^2``: CasADi differentiates both branches of ``if_else`` and a NaN of the branch
    not taken would leak into the gradient and Hessian at the reference ``psi = 0``.

    Parameters
    ----------
    phi2 : ndarray or casadi.SX
        Squared rotation angle ``psi . psi``.
    lib : module, optional
        ``numpy`` (the default) or ``casadi``, whichever ``phi2`` is.

    Returns
    -------
    a, b, c : ndarray or casadi.SX
        ``sin(phi)/phi``, ``(1 - cos(phi))/phi^2`` and ``(phi - sin(phi))/phi^3``.
    """
    where = np.where if lib is np else ca.if_else
    small = phi2 < _SERIES_BELOW
    safe = where(small, 1.0, phi2)
    phi = lib.sqrt(safe)
    sin, cos = lib.sin(phi), lib.cos(phi)
    exact = (sin / phi, (1 - cos) / safe, (phi - sin) / (safe * phi))
    return tuple(where(small, _series(phi2, k + 1), e) for k, e in enumerate(exact))


def _cross(u, v, lib):
    return np.cross(u, v) if lib is np else ca.cross(u, v)


def _apply(psi, v, c1, c2, lib=np):
    """``(I + c1 psi x + c2 (psi x)^2) v`` for numpy arrays (..., 3) or CasADi 3-vectors."""
    if lib is np:
        c1, c2 = np.asarray(c1)[..., None], np.asarray(c2)[..., None]
    pv = _cross(psi, v, lib)
    return v + c1 * pv + c2 * _cross(psi, pv, lib)


def _phi2(psi, lib):
    return np.einsum("...i,...i->...", psi, psi) if lib is np else ca.dot(psi, psi)


def rotate(psi, v, transpose=False, lib=np):
    """``R(psi) v`` (or ``R(psi)^T v``) without forming ``R``.

    Parameters
    ----------
    psi, v : ndarray, shape (..., 3), or casadi.SX, shape (3,)
        Rotation vectors and the vectors to rotate.
    transpose : bool, optional
        Apply ``R^T`` (world -> material) instead of ``R``.
    lib : module, optional
        ``numpy`` (the default) or ``casadi``.

    Returns
    -------
    ndarray, shape (..., 3), or casadi.SX
    """
    a, b, _ = rotation_coefficients(_phi2(psi, lib), lib)
    return _apply(psi, v, -a if transpose else a, b, lib)


def material_rate(psi, dpsi, lib=np):
    """``T(psi)^T dpsi``: the curvature ``K`` of a slope ``psi'``, the angular velocity ``Omega`` of a rate.

    Parameters
    ----------
    psi, dpsi : ndarray, shape (..., 3), or casadi.SX, shape (3,)
        Rotation vectors and their derivatives along ``s`` or ``t``.
    lib : module, optional
        ``numpy`` (the default) or ``casadi``.

    Returns
    -------
    ndarray, shape (..., 3), or casadi.SX
        The axial vector of ``R^T dR`` in the material frame.
    """
    _, b, c = rotation_coefficients(_phi2(psi, lib), lib)
    return _apply(psi, dpsi, -b, c, lib)


def skew(w):
    """The matrices ``w x`` of vectors ``w`` (numpy, vectorised over leading axes).

    Parameters
    ----------
    w : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    w = np.asarray(w, float)
    z = np.zeros_like(w[..., 0])
    rows = ([z, -w[..., 2], w[..., 1]], [w[..., 2], z, -w[..., 0]], [-w[..., 1], w[..., 0], z])
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def rotation_matrix(psi):
    """``R = exp(psi x) = I + a psi x + b (psi x)^2`` (vectorised over leading axes).

    Parameters
    ----------
    psi : array_like, shape (..., 3)
        Rotation vectors.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    psi = np.asarray(psi, float)
    a, b, _ = rotation_coefficients(_phi2(psi, np))
    S = skew(psi)
    return np.eye(3) + a[..., None, None] * S + b[..., None, None] * (S @ S)


def tangent_operator(psi):
    """``T = I + b psi x + c (psi x)^2``: ``R^T R' = (T^T psi') x`` and ``R' R^T = (T psi') x``.

    Parameters
    ----------
    psi : array_like, shape (..., 3)
        Rotation vectors.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    psi = np.asarray(psi, float)
    _, b, c = rotation_coefficients(_phi2(psi, np))
    S = skew(psi)
    return np.eye(3) + b[..., None, None] * S + c[..., None, None] * (S @ S)


def rotation_vector(R, near=None):
    """The log map: rotation vectors ``psi`` with ``rotation_matrix(psi) = R`` (vectorised).

    The angle comes from ``atan2(sin, cos)`` of the skew and trace parts, accurate at every angle;
    the axis from the skew part below a quarter turn and from the symmetric part ``(1 - cos) n n^T``
    above, where the skew part vanishes as the angle tends to ``pi``.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.
    near : array_like, shape (..., 3), optional
        Without it ``|psi| <= pi``.  With it, of the vectors ``(phi + 2 pi k) n`` that give the same
        rotation, the one nearest ``near`` (keeps a rotation vector continuous through ``pi``).

    Returns
    -------
    ndarray, shape (..., 3)
    """
    R = np.asarray(R, float)
    w = 0.5 * np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    s = np.linalg.norm(w, axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    phi = np.arctan2(s, c)
    tiny = s < 1e-12
    psi = np.where(tiny, 1.0 + s**2 / 6, phi / np.where(tiny, 1.0, s))[..., None] * w
    B = 0.5 * (R + np.swapaxes(R, -1, -2)) - c[..., None, None] * np.eye(3)
    k = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
    n = np.take_along_axis(B, k[..., None, None], axis=-1)[..., 0]
    n = n / np.maximum(np.linalg.norm(n, axis=-1), 1e-300)[..., None]
    n = np.where((np.einsum("...i,...i->...", n, w) < 0)[..., None], -n, n)
    psi = np.where((c < 0)[..., None], phi[..., None] * n, psi)
    if near is None:
        return psi
    near = np.broadcast_to(np.asarray(near, float), psi.shape)
    phi = np.linalg.norm(psi, axis=-1)
    n = psi / np.maximum(phi, 1e-300)[..., None]
    turns = np.round((np.einsum("...i,...i->...", n, near) - phi) / (2 * np.pi))
    return np.where((phi > 0)[..., None], (phi + 2 * np.pi * turns)[..., None] * n, psi)


def _pair(name, value):
    """A stiffness or inertia given as one value or as (about/along material y, z)."""
    pair = np.broadcast_to(np.asarray(value, float), (2,)) if np.ndim(value) == 0 else np.asarray(value, float)
    if pair.shape != (2,) or not np.all(np.isfinite(pair) & (pair > 0)):
        raise ValueError(f"{name} must be a positive number or two positive numbers (got {value!r})")
    return float(pair[0]), float(pair[1])


class SpatialBeam(Continuum1D):
    """A homogeneous, straight geometrically exact beam in space, fields ``(x, y, z, psi)``.

    Parameters
    ----------
    EA, GJ : float
        Axial stiffness [N] and torsional stiffness [N m^2].
    GA, EI : float or array_like, shape (2,)
        Shear stiffness [N] along and bending stiffness [N m^2] about the material ``d2, d3`` axes
        (one value for both).
    rhoA, rhoJ : float
        Mass [kg/m] and polar rotary inertia [kg m] per unit reference length.
    rhoI : float or array_like, shape (2,)
        Rotary inertia about ``d2, d3`` per unit reference length [kg m].
    L : float
        Reference length [m].
    gravity : array_like, shape (3,)
        Gravitational acceleration [m/s^2].
    end_mass : float
        Mass of a rigid end body at ``s = L`` [kg] whose centre of mass is the beam end (0: none).
    end_inertia : array_like, shape (3, 3), optional
        Its symmetric positive semi-definite inertia tensor about the beam end, in the end section's
        material frame [kg m^2] (None: zero).

    Notes
    -----
    Space integrals use one Gauss point per element, as for the planar beam: a full rule makes the
    shear terms lock for slender beams with linear elements.  The inertia depends on the rotation
    (``constant_inertia`` is False); :attr:`inertia` is its diagonal at the reference, for scales.

    The energy density is frame invariant, but an element that interpolates ``psi`` linearly is so
    only up to its discretisation error: a bent element turned rigidly changes its energy at second
    order in its length (the known property of interpolated total rotation vectors).  Planar states
    are not affected.
    """

    n_fields = 6
    field_names = COMPONENTS
    space_quadrature = 1
    constant_inertia = False
    #: ``|psi|`` at which the rotation-vector parametrisation becomes singular
    rotation_limit = 2 * np.pi

    def __init__(self, EA, GA, EI, GJ, rhoA, rhoI, rhoJ, L, gravity=(0.0, 0.0, 0.0), end_mass=0.0, end_inertia=None):
        for key, val in (("EA", EA), ("GJ", GJ), ("rhoA", rhoA), ("rhoJ", rhoJ), ("L", L)):
            if not (np.ndim(val) == 0 and np.isfinite(val) and val > 0):
                raise ValueError(f"{key} must be a positive number (got {val!r})")
        if not (np.ndim(end_mass) == 0 and np.isfinite(end_mass) and end_mass >= 0):
            raise ValueError(f"end_mass must be a non-negative number (got {end_mass!r})")
        gravity = np.asarray(gravity, float)
        if gravity.shape != (3,) or not np.all(np.isfinite(gravity)):
            raise ValueError("a spatial beam needs a finite gravity vector with 3 components")
        J = np.zeros((3, 3)) if end_inertia is None else np.asarray(end_inertia, float)
        if J.shape != (3, 3) or not np.all(np.isfinite(J)):
            raise ValueError(f"end_inertia must be a finite 3x3 matrix (got {end_inertia!r})")
        scale = max(np.abs(J).max(), 1e-300)
        if np.abs(J - J.T).max() > 1e-12 * scale or np.linalg.eigvalsh(J).min() < -1e-12 * scale:
            raise ValueError("end_inertia must be symmetric positive semi-definite")
        self.EA, self.GJ = float(EA), float(GJ)
        self.GA2, self.GA3 = _pair("GA", GA)
        self.EI2, self.EI3 = _pair("EI", EI)
        self.rhoI2, self.rhoI3 = _pair("rhoI", rhoI)
        self.rhoA, self.rhoJ, self.length = float(rhoA), float(rhoJ), float(L)
        self.gravity = gravity
        self.inertia = np.array([self.rhoA] * 3 + [self.rhoJ, self.rhoI2, self.rhoI3])
        self.body_force = np.concatenate([self.rhoA * gravity, np.zeros(3)])
        self.end_mass, self.end_rot_inertia = float(end_mass), 0.5 * (J + J.T)
        self.end = EndCondition("mass", end_mass) if end_mass > 0 else EndCondition()
        self.law = "hyperelastic"

    # -- kinematics and energies ------------------------------------------------
    @staticmethod
    def strains(x, p, lib=np):
        """Material strains ``Gamma = R^T x'`` and curvatures ``K = T^T psi'`` ((2.39), (2.55)).

        Parameters
        ----------
        x, p : ndarray, shape (..., 6), or casadi.SX, shape (6,)
            Fields and their arc-length derivatives.
        lib : module, optional
            ``numpy`` (the default) or ``casadi``, whichever ``x`` and ``p`` are.

        Returns
        -------
        gamma, kappa : ndarray, shape (..., 3), or casadi.SX
            ``(Gamma_1, Gamma_2, Gamma_3)``: axial stretch and shears; ``(K_1, K_2, K_3)``: torsion and
            bending curvatures [1/m].
        """
        if lib is np:
            x, p = np.asarray(x, float), np.asarray(p, float)
            psi, dx, dpsi = x[..., 3:], p[..., :3], p[..., 3:]
        else:
            psi, dx, dpsi = x[3:], p[:3], p[3:]
        a, b, c = rotation_coefficients(_phi2(psi, lib), lib)  # once: CasADi would not share two copies
        return _apply(psi, dx, -a, b, lib), _apply(psi, dpsi, -b, c, lib)

    def energy(self, x, p):
        g, k = self.strains(x, p, lib=ca)
        axial = self.EA / 4 * (g[0] ** 2 - 2 * ca.log(g[0]) - 1)
        shear = 0.5 * (self.GA2 * g[1] ** 2 + self.GA3 * g[2] ** 2)
        return axial + shear + 0.5 * (self.GJ * k[0] ** 2 + self.EI2 * k[1] ** 2 + self.EI3 * k[2] ** 2)

    def kinetic_energy(self, x, v):
        omega = material_rate(x[3:], v[3:], ca)
        rot = self.rhoJ * omega[0] ** 2 + self.rhoI2 * omega[1] ** 2 + self.rhoI3 * omega[2] ** 2
        return 0.5 * self.rhoA * ca.dot(v[:3], v[:3]) + 0.5 * rot

    def end_kinetic_energy(self, x, v):
        """Kinetic energy of the rigid end body, ``1/2 M |x_dot|^2 + 1/2 Omega . J Omega``.

        Parameters
        ----------
        x, v : casadi.SX, shape (6,)
            Fields of the end ``s = L`` and their rates.

        Returns
        -------
        casadi.SX
            The scalar energy [J].
        """
        omega = material_rate(x[3:], v[3:], ca)
        return 0.5 * self.end_mass * ca.dot(v[:3], v[:3]) + 0.5 * ca.dot(omega, ca.DM(self.end_rot_inertia) @ omega)

    def physical_stress(self, x, n):
        """Force and moment in the world frame from the stresses conjugate to ``(x, psi)``.

        The force is conjugate to the position as it is.  The moment ``m`` does the work ``m . delta theta``
        on a spatial virtual rotation ``delta theta = T(psi) delta psi``, so the stress conjugate to the
        rotation vector is ``T^T m`` and ``m = T^-T n_psi``.

        Parameters
        ----------
        x : ndarray, shape (..., 6)
            Fields where the stresses act.
        n : ndarray, shape (..., 6)
            Stresses conjugate to the fields.

        Returns
        -------
        ndarray, shape (..., 6)
            Force [N] and moment [N m], world frame.
        """
        x, n = np.asarray(x, float), np.asarray(n, float)
        T = tangent_operator(x[..., 3:])
        out = n.copy()
        out[..., 3:] = np.linalg.solve(np.swapaxes(T, -1, -2), n[..., 3:, None])[..., 0]
        return out

    def uses_fields(self):
        return True

    def rotation_margin(self, x):
        """How far the rotation vectors are from the singular ``|psi| = 2 pi``.

        A planner refuses a configuration with a margin that is not positive (or too small).

        Parameters
        ----------
        x : array_like, shape (..., 6)
            Nodal fields.

        Returns
        -------
        ndarray, shape (...)
            ``2 pi - |psi|`` [rad] per node.
        """
        return self.rotation_limit - np.linalg.norm(np.asarray(x, float)[..., 3:], axis=-1)

    # -- wave speeds ---------------------------------------------------------------
    def squared_wave_speeds(self, x, p):
        """Squared wave speeds of the states ``(x, p)``, ascending, in closed form.

        ``dn/dp`` is ``blockdiag(R C_G R^T, T C_K T^T)`` with the diagonal material stiffnesses
        ``C_G = diag(EA/2 (1 + 1/G1^2), GA2, GA3)`` and ``C_K = diag(GJ, EI2, EI3)``, and the mass matrix
        at rest is ``blockdiag(rhoA I, T diag(rhoJ, rhoI2, rhoI3) T^T)``: ``R`` and ``T`` cancel from
        the generalised eigenvalues, which are the ratios of :meth:`analytic_wave_speeds`.  The
        general eigenvalue computation of the base class gives the same numbers (tested) at the cost
        of a tangent per point.

        Parameters
        ----------
        x, p : ndarray, shape (N, 6)
            Fields and their arc-length derivatives at N points.

        Returns
        -------
        ndarray, shape (N, 6)
            Squared material speeds [m^2/s^2], ascending.
        """
        speeds = self.analytic_wave_speeds(self.strain_measure(np.reshape(x, (-1, 6)), np.reshape(p, (-1, 6))))
        return np.sort(np.stack(speeds, axis=-1) ** 2, axis=-1)

    def analytic_wave_speeds(self, gamma1):
        """Torsion, bending, shear and axial speeds, the spatial form of (4.33).

        Strains and mass matrix share the rotations ``R`` and ``T`` of the state, so these are the
        speeds of every state with ``|psi| < 2 pi``, not only of the reference.

        Parameters
        ----------
        gamma1 : array_like
            Axial stretch ``Gamma_1``.

        Returns
        -------
        c_torsion, c_bend2, c_bend3, c_shear2, c_shear3, c_axial : ndarray, shape of ``gamma1``
            Material speeds ``ds/dt`` [m/s].
        """
        gamma1 = np.asarray(gamma1, float)
        one = np.ones_like(gamma1)
        ratios = (self.GJ / self.rhoJ, self.EI2 / self.rhoI2, self.EI3 / self.rhoI3)
        ratios += (self.GA2 / self.rhoA, self.GA3 / self.rhoA)
        axial = np.sqrt(0.5 * self.EA / self.rhoA * (1 + 1 / gamma1**2))
        return (*(np.sqrt(r) * one for r in ratios), axial)

    # -- boundary at s = L, equilibrium start, checks --------------------------------
    def end_inertia(self):
        """Inertia of the end body per field at the reference: ``(M, M, M, J11, J22, J33)``."""
        return np.concatenate([np.full(3, self.end_mass), np.diag(self.end_rot_inertia)])

    def end_load(self, times):
        """Known load on the end ``s = L``: the end body's weight.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].

        Returns
        -------
        ndarray, shape (N, 6)
            Force [N] and the generalised moments on ``psi`` (zero).
        """
        times = np.atleast_1d(np.asarray(times, float))
        return np.tile(np.concatenate([self.end_mass * self.gravity, np.zeros(3)]), (len(times), 1))

    def total_mass(self):
        """Mass of the beam and its end body [kg]."""
        return self.rhoA * self.length + self.end_mass

    def straight_configuration(self, s, anchor, direction=None, resultant=None):
        """Straight unstrained beam from ``anchor = (x0, y0, z0, psi0)`` along ``R(psi0) e_x``.

        Parameters
        ----------
        s : ndarray, shape (n + 1,)
            Arc-length nodes [m].
        anchor : array_like, shape (6,)
            Pose of ``s = 0``: position [m] and rotation vector [rad].
        direction, resultant : optional
            Ignored: the beam lies along its section's axis.

        Returns
        -------
        X : ndarray, shape (n + 1, 6)
            Nodal fields (constant ``psi``).
        direction : None
            No load split: a beam resists loads across its axis.
        """
        anchor = np.asarray(anchor, float)
        axis = rotation_matrix(anchor[3:])[:, 0]
        X = np.empty((len(s), 6))
        X[:, :3] = anchor[:3] + np.asarray(s, float)[:, None] * axis
        X[:, 3:] = anchor[3:]
        return X, None

    def carried(self, X0, pose, rate):
        """``X0`` turned about its end by the end's rotation change and moved with it.

        With ``dR(t) = R(psi_L(t)) R(psi_L(0))^T`` a node's position is ``x_L(t) + dR (x_i - x_L)(0)``
        and its rotation ``dR R(psi_i)``, whose rotation vector is the log map taken continuous in
        time.  The rates are the exact derivatives of this rigid motion: with the end's spatial
        angular velocity ``omega = T(psi_L) psi_L_dot``, ``x_dot = x_L_dot + omega x (x - x_L)`` and
        ``psi_dot = T(psi)^-1 omega``.

        Parameters
        ----------
        X0 : ndarray, shape (n_s + 1, 6)
            Nodal fields at the start.
        pose, rate : ndarray, shape (n_t + 1, 6)
            Fields of the end ``s = L`` at the time nodes and their rates.

        Returns
        -------
        X, V : ndarray, shape (n_s + 1, n_t + 1, 6)
            Nodal fields and rates of the rigid motion.
        """
        X0, pose, rate = (np.asarray(a, float) for a in (X0, pose, rate))
        R_end = rotation_matrix(pose[:, 3:])
        dR = R_end @ R_end[0].T
        arm = np.einsum("tij,nj->nti", dR, X0[:, :3] - X0[-1, :3])
        turned = np.einsum("tij,njk->ntik", dR, rotation_matrix(X0[:, 3:]))
        X = np.empty((len(X0), len(pose), 6))
        X[..., :3] = pose[None, :, :3] + arm
        psi = X0[:, 3:]
        for j in range(len(pose)):
            psi = X[:, j, 3:] = rotation_vector(turned[:, j], near=psi)
        omega = np.einsum("tij,tj->ti", tangent_operator(pose[:, 3:]), rate[:, 3:])
        V = np.empty_like(X)
        V[..., :3] = rate[None, :, :3] + np.cross(omega[None], arm)
        rhs = np.broadcast_to(omega[None, :, :, None], X.shape[:2] + (3, 1))
        V[..., 3:] = np.linalg.solve(tangent_operator(X[..., 3:]), rhs)[..., 0]
        return X, V

    def needs_tension(self):
        """False: a beam stays hyperbolic in compression, as long as its axial stretch is positive."""
        return False

    measure_name = "axial stretch Gamma1"

    def strain_measure(self, x, p):
        """Axial stretch ``Gamma_1``: the beam is hyperbolic while it is positive.

        Parameters
        ----------
        x, p : array_like, shape (N, 6)
            Fields and their arc-length derivatives.

        Returns
        -------
        ndarray, shape (N,)
        """
        return self.strains(np.asarray(x, float), np.asarray(p, float))[0][..., 0]

    measure_limit = 0.0
