"""Planar geometrically exact (Simo-Reissner) beam, thesis Sec. 2.2.

Fields are the position ``(x, y)`` of the beam axis and the rotation
``theta`` of the cross-section; with the directors ``d3 = (cos theta,
sin theta)`` (normal to the cross-section) and ``d1 = (-sin theta,
cos theta)`` the strains of (2.39) are

* axial stretch ``gamma3 = x_s . d3``, shear ``gamma1 = x_s . d1``,
* curvature ``kappa = theta_s``,

and the stored energy is (2.57):
``W = 1/2 (EI kappa^2 + GA gamma1^2 + EA/2 (gamma3^2 - 2 ln gamma3 - 1))``.
The reference configuration is straight and stress free.  Everything else
(internal forces, tangents, wave speeds) follows from this energy through
the shared machinery of :class:`~flexible.models.base.Continuum1D`.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.base import Continuum1D, EndCondition

COMPONENTS = ("x", "y", "theta")


class PlanarBeam(Continuum1D):
    """A homogeneous planar beam in the x-y plane.

    Parameters
    ----------
    EA, GA, EI : float
        Axial [N], shear [N] and bending [N m^2] stiffness.
    rhoA, rhoI : float
        Mass [kg/m] and rotary inertia [kg m] per unit reference length.
    L : float
        Reference length [m].
    gravity : array_like, shape (2,)
        Gravitational acceleration [m/s^2].
    end_mass, end_inertia : float
        Rigid end body at ``s = L``: mass [kg] and rotational inertia about
        the beam end [kg m^2] (0 for a free end).

    Notes
    -----
    Space integrals use one Gauss point per element (uniformly reduced
    integration): with linear elements a full rule makes the shear term
    lock for slender beams, while one point is free of locking and of
    spurious zero-energy modes for this two-node element.
    """

    n_fields = 3
    field_names = COMPONENTS
    space_quadrature = 1

    def __init__(self, EA, GA, EI, rhoA, rhoI, L, gravity=(0.0, 0.0), end_mass=0.0, end_inertia=0.0):
        for key, val in (("EA", EA), ("GA", GA), ("EI", EI), ("rhoA", rhoA), ("rhoI", rhoI), ("L", L)):
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{key} must be a positive number (got {val!r})")
        for key, val in (("end_mass", end_mass), ("end_inertia", end_inertia)):
            if not (np.isfinite(val) and val >= 0):
                raise ValueError(f"{key} must be a non-negative number (got {val!r})")
        gravity = np.asarray(gravity, float)
        if gravity.shape != (2,):
            raise ValueError("a planar beam needs a gravity vector with 2 components")
        self.EA, self.GA, self.EI = float(EA), float(GA), float(EI)
        self.rhoA, self.rhoI, self.length = float(rhoA), float(rhoI), float(L)
        self.gravity = gravity
        self.inertia = np.array([self.rhoA, self.rhoA, self.rhoI])
        self.body_force = np.array([self.rhoA * gravity[0], self.rhoA * gravity[1], 0.0])
        self.end_mass, self.end_rot_inertia = float(end_mass), float(end_inertia)
        self.end = EndCondition("mass", end_mass) if end_mass > 0 else EndCondition()
        self.law = "hyperelastic"

    # -- energy (2.57) -------------------------------------------------------
    @staticmethod
    def strains(x, p, lib=np):
        """``(gamma3, gamma1, kappa)`` of fields ``x`` and slopes ``p`` (numpy or CasADi).

        Parameters
        ----------
        x, p : ndarray, shape (..., 3), or casadi.SX, shape (3,)
            Fields ``(x, y, theta)`` and their arc-length derivatives.
        lib : module, optional
            ``numpy`` (the default) or ``casadi``, whichever ``x`` and ``p`` are.

        Returns
        -------
        gamma3, gamma1, kappa : ndarray, shape (...), or casadi.SX
            Axial stretch, shear strain and curvature [1/m].
        """
        c, s = lib.cos(x[..., 2] if lib is np else x[2]), lib.sin(x[..., 2] if lib is np else x[2])
        if lib is np:
            p1, p2, k = p[..., 0], p[..., 1], p[..., 2]
        else:
            p1, p2, k = p[0], p[1], p[2]
        return p1 * c + p2 * s, -p1 * s + p2 * c, k

    def energy(self, x, p):
        g3, g1, k = self.strains(x, p, lib=ca)
        return 0.5 * (self.EI * k**2 + self.GA * g1**2 + self.EA / 2 * (g3**2 - 2 * ca.log(g3) - 1))

    # -- closed-form derivatives of (2.57) ------------------------------------
    # The AD path of Continuum1D is the definition; these closed forms give the
    # same numbers (a test compares them) several times faster.
    def _parts(self, x, p):
        x = np.asarray(x, float).reshape(-1, 3)
        p = np.asarray(p, float).reshape(-1, 3)
        c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
        d3 = np.stack([c, s], axis=1)
        d1 = np.stack([-s, c], axis=1)
        g3 = np.einsum("ni,ni->n", p[:, :2], d3)
        g1 = np.einsum("ni,ni->n", p[:, :2], d1)
        N3 = self.EA / 2 * (g3 - 1 / g3)
        dN3 = self.EA / 2 * (1 + 1 / g3**2)
        N1 = self.GA * g1
        return p, d3, d1, g3, g1, N3, dN3, N1

    def stress(self, x, p):
        p, d3, d1, g3, g1, N3, _, N1 = self._parts(x, p)
        n = np.empty_like(p)
        n[:, :2] = N3[:, None] * d3 + N1[:, None] * d1
        n[:, 2] = self.EI * p[:, 2]
        mx = np.zeros_like(p)
        mx[:, 2] = N3 * g1 - N1 * g3  # d gamma3/d theta = gamma1, d gamma1/d theta = -gamma3
        return n, mx

    def tangent(self, x, p):
        p, d3, d1, g3, g1, N3, dN3, N1 = self._parts(x, p)
        n, mx = self.stress(x, p)
        k = len(p)
        n_p = np.zeros((k, 3, 3))
        n_p[:, :2, :2] = (
            dN3[:, None, None] * d3[:, :, None] * d3[:, None, :] + self.GA * d1[:, :, None] * d1[:, None, :]
        )
        n_p[:, 2, 2] = self.EI
        cross = (dN3 * g1 - N1)[:, None] * d3 + (N3 - self.GA * g3)[:, None] * d1
        n_x = np.zeros((k, 3, 3))
        n_x[:, :2, 2] = cross
        m_p = np.zeros((k, 3, 3))
        m_p[:, 2, :2] = cross
        m_x = np.zeros((k, 3, 3))
        m_x[:, 2, 2] = dN3 * g1**2 - N3 * g3 + self.GA * g3**2 - N1 * g1
        return n, mx, n_p, n_x, m_p, m_x

    def uses_fields(self):
        return True

    def analytic_wave_speeds(self, gamma3):
        """Bending, shear and axial speeds of (4.33) (componential representation).

        Parameters
        ----------
        gamma3 : array_like
            Axial stretch.

        Returns
        -------
        c1, c2, c3 : ndarray, shape of ``gamma3``
            Bending, shear and axial material speed ``ds/dt`` [m/s].
        """
        gamma3 = np.asarray(gamma3, float)
        c1 = np.sqrt(self.EI / self.rhoI) * np.ones_like(gamma3)
        c2 = np.sqrt(self.GA / self.rhoA) * np.ones_like(gamma3)
        c3 = np.sqrt(0.5 * self.EA / self.rhoA * (1 + 1 / gamma3**2))
        return c1, c2, c3

    # -- boundary at s = L, equilibrium start, checks ------------------------------
    def end_inertia(self):
        """Inertia of the rigid end body per field: ``(M, M, J)`` [kg, kg, kg m^2]."""
        return np.array([self.end_mass, self.end_mass, self.end_rot_inertia])

    def end_load(self, times):
        """Known force on the end ``s = L``: the end body's weight.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].

        Returns
        -------
        ndarray, shape (N, 3)
            Force [N] and torque [N m] (zero).
        """
        times = np.atleast_1d(np.asarray(times, float))
        load = np.array([self.end_mass * self.gravity[0], self.end_mass * self.gravity[1], 0.0])
        return np.tile(load, (len(times), 1))

    def total_mass(self):
        """Mass of the beam and its end body [kg]."""
        return self.rhoA * self.length + self.end_mass

    def straight_configuration(self, s, anchor, direction=None, resultant=None):
        """Straight beam from ``anchor = (x0, y0, theta0)`` along ``theta0``.

        A beam resists loads across its axis, so no load split is needed.

        Parameters
        ----------
        s : ndarray, shape (n + 1,)
            Arc-length nodes [m].
        anchor : array_like, shape (3,)
            Pose ``(x0, y0, theta0)`` of ``s = 0`` [m, m, rad].
        direction, resultant : optional
            Ignored: the beam lies along ``theta0``.

        Returns
        -------
        X : ndarray, shape (n + 1, 3)
            Nodal fields.
        direction : None
            No load split.
        """
        anchor = np.asarray(anchor, float)
        X = np.empty((len(s), 3))
        X[:, 0] = anchor[0] + s * np.cos(anchor[2])
        X[:, 1] = anchor[1] + s * np.sin(anchor[2])
        X[:, 2] = anchor[2]
        return X, None

    def carried(self, X0, pose, rate):
        """``X0`` turned about its end by the end's rotation and moved with it.

        Parameters
        ----------
        X0 : ndarray, shape (n_s + 1, 3)
            Nodal fields at the start.
        pose, rate : ndarray, shape (n_t + 1, 3)
            Pose ``(x, y, theta)`` of the end ``s = L`` at the time nodes and its rate.

        Returns
        -------
        X, V : ndarray, shape (n_s + 1, n_t + 1, 3)
            Nodal fields and rates of the rigid motion.
        """
        dth = pose[:, 2] - pose[0, 2]
        c, s = np.cos(dth), np.sin(dth)
        rel = X0[:, None, :2] - X0[-1, :2]  # (n, 1, 2)
        rot = np.stack([c * rel[..., 0] - s * rel[..., 1], s * rel[..., 0] + c * rel[..., 1]], axis=-1)
        X = np.empty((len(X0), len(pose), 3))
        X[..., :2] = pose[None, :, :2] + rot
        X[..., 2] = X0[:, None, 2] + dth[None, :]
        V = np.empty_like(X)
        omega = rate[:, 2]
        V[..., 0] = rate[None, :, 0] - omega[None, :] * rot[..., 1]
        V[..., 1] = rate[None, :, 1] + omega[None, :] * rot[..., 0]
        V[..., 2] = omega[None, :]
        return X, V

    def needs_tension(self):
        """False: a beam stays hyperbolic in compression, as long as its axial stretch is positive."""
        return False

    measure_name = "axial stretch gamma3"

    def strain_measure(self, x, p):
        """Axial stretch ``gamma3``: the beam is hyperbolic while it is positive.

        Parameters
        ----------
        x, p : array_like, shape (N, 3)
            Fields and their arc-length derivatives.

        Returns
        -------
        ndarray, shape (N,)
        """
        return self.strains(np.asarray(x, float), np.asarray(p, float))[0]

    measure_limit = 0.0
