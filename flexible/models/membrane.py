"""Plane-stress hyperelastic membrane (thesis Sec. 2.3, Ex. 4.7, Ex. 4.31).

Positions ``r(s, t)`` of a flat body with reference coordinates ``s`` in a
plane, deformation gradient ``F = dr/ds`` (2 x 2), thickness ``h``.

**Law: St. Venant–Kirchhoff in plane stress.** With the Green strain
``E = (F^T F - I) / 2`` the 3-D St. Venant–Kirchhoff law is linear in ``E``,
so the plane-stress condition ``S_33 = 0`` gives ``E_33 = -lambda / (lambda +
2 mu) tr E`` exactly and the in-plane energy per unit reference area is

    W = h (mu E : E + lambda_bar / 2 (tr E)^2),   lambda_bar = 2 lambda mu / (lambda + 2 mu) = E nu / (1 - nu^2).

Why this law: its plane-stress reduction is exact and closed form (a
compressible neo-Hookean needs a local Newton solve for the thickness
stretch at every point), it is frame-indifferent and exact for large
rotations, and its small-strain limit is the linear plane-stress law of
Ex. 4.7, whose wave speeds the tests check.  Its known weakness, loss of
ellipticity in strong compression (principal stretch below ``1 / sqrt(3)``
in uniaxial compression), is far from the strains of Ex. 4.31 (below 1 %);
:meth:`Membrane.acoustic_check` reports where the acoustic tensor stops
being positive definite instead of returning numbers from a non-hyperbolic
problem.

The first Piola–Kirchhoff stress ``P = dW/dF`` and its tangent ``dP/dF``
come from CasADi's AD of ``W``, evaluated for all quadrature points at once
(:class:`~flexible.models.pointwise.PointwiseFunction`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.pointwise import PointwiseFunction


class Membrane:
    """Plane-stress St. Venant–Kirchhoff membrane.

    Parameters
    ----------
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio (0 <= nu < 0.5).
    rho : float
        Mass density [kg/m^3].
    thickness : float, optional
        [m]; forces are per unit reference length of an edge, masses per
        unit reference area.
    gravity : array_like (2,), optional
        Acceleration of gravity in the plane [m/s^2]; zero by default (the
        membrane of Ex. 4.31 moves in a horizontal plane).

    Attributes
    ----------
    n_fields : int
        2 (planar positions).
    density : float
        Mass per unit reference area ``rho h``.
    body_force : ndarray (2,)
        Weight per unit reference area ``rho h gravity`` [N/m^2].

    Raises
    ------
    ValueError
        If ``E``, ``rho`` or ``thickness`` is not positive, or ``nu`` is not in [0, 0.5).
    """

    n_fields = 2
    dim = 2

    law = "St. Venant-Kirchhoff, plane stress"

    def __init__(self, E, nu, rho, thickness=1.0, gravity=(0.0, 0.0)):
        if not (E > 0 and rho > 0 and thickness > 0):
            raise ValueError("E, rho and thickness must be positive")
        if not 0 <= nu < 0.5:
            raise ValueError(f"nu must lie in [0, 0.5) (got {nu!r})")
        self.E, self.nu, self.rho, self.thickness = float(E), float(nu), float(rho), float(thickness)
        self.mu = E / (2 * (1 + nu))
        self.lam = E * nu / ((1 + nu) * (1 - 2 * nu))
        self.lam_bar = E * nu / (1 - nu**2)
        self.density = rho * thickness
        self.body_force = self.density * np.asarray(gravity, float)
        Fs = ca.SX.sym("F", 2, 2)
        P = ca.reshape(ca.gradient(self.energy(Fs), ca.vec(Fs)), 2, 2)
        A = ca.jacobian(ca.vec(P), ca.vec(Fs))  # d vec(P) / d vec(F), both column-major
        self._stress = PointwiseFunction("P", [Fs], [P])
        self._tangent = PointwiseFunction("PA", [Fs], [P, A])

    def energy(self, F):
        """Stored energy per unit reference area.

        Parameters
        ----------
        F : casadi.SX (2, 2)
            Deformation gradient.

        Returns
        -------
        casadi.SX
            The energy [J/m^2], a scalar expression.
        """
        Eg = 0.5 * (F.T @ F - ca.DM.eye(2))
        tr = Eg[0, 0] + Eg[1, 1]
        return self.thickness * (self.mu * ca.sumsqr(Eg) + 0.5 * self.lam_bar * tr**2)

    def piola(self, Fg):
        """First Piola–Kirchhoff stress at deformation gradients.

        Parameters
        ----------
        Fg : ndarray (N, 2, 2)
            Deformation gradients at N points.

        Returns
        -------
        ndarray (N, 2, 2)
            Stress per unit reference length [N/m] (the energy is per unit area).
        """
        return self._stress(Fg)[0]

    def piola_tangent(self, Fg):
        """First Piola–Kirchhoff stress and its tangent at deformation gradients.

        Parameters
        ----------
        Fg : ndarray (N, 2, 2)
            Deformation gradients at N points.

        Returns
        -------
        P : ndarray (N, 2, 2)
            The stress, as :meth:`piola`.
        A : ndarray (N, 2, 2, 2, 2)
            ``A[k, i, a, j, b] = dP_ia / dF_jb`` at point ``k``.
        """
        P, A = self._tangent(Fg)
        # vec index a * 2 + i (column-major) on both sides: A[k] reads (a, i, b, j)
        return P, A.reshape(len(A), 2, 2, 2, 2).transpose(0, 2, 1, 4, 3)

    def wave_speeds(self):
        """Longitudinal and transversal wave speeds of the linearised law (Ex. 4.7).

        Returns
        -------
        dict
            ``plane_stress`` and ``plane_strain``, each ``(c_L, c_T)`` [m/s].
        """
        mu, lam, rho = self.mu, self.lam, self.rho
        cT = np.sqrt(mu / rho)
        return {
            "plane_stress": (float(np.sqrt((self.lam_bar + 2 * mu) / rho)), float(cT)),
            "plane_strain": (float(np.sqrt((lam + 2 * mu) / rho)), float(cT)),
        }

    def acoustic_check(self, Fg):
        """Least eigenvalue of the acoustic tensor ``Q_ij(n) = A_iajb n_a n_b / density`` over directions ``n``.

        Parameters
        ----------
        Fg : ndarray (N, 2, 2)
            Deformation gradients at N points.

        Returns
        -------
        ndarray (N,)
            Its minimum over 36 directions at each point; a value <= 0 means
            that the equations have stopped being hyperbolic there.
        """
        ang = np.linspace(0.0, np.pi, 36, endpoint=False)
        n = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        nn = (n[:, :, None] * n[:, None, :]).reshape(len(ang), 4)  # n_a n_b per direction
        out = np.empty(len(Fg))
        chunk = 8192  # points at a time: the tensors of every direction stay small
        for k0 in range(0, len(Fg), chunk):
            _, A = self.piola_tangent(Fg[k0 : k0 + chunk])
            # Q_ij(n) for every direction at once: one product with the (a, b) pairs
            Q = (A.transpose(0, 1, 3, 2, 4).reshape(-1, 4) @ nn.T).reshape(len(A), 2, 2, len(ang))
            q11, q22, q12 = Q[:, 0, 0], Q[:, 1, 1], 0.5 * (Q[:, 0, 1] + Q[:, 1, 0])
            # least eigenvalue of the symmetric 2 x 2 tensor in closed form
            least = 0.5 * (q11 + q22) - np.hypot(0.5 * (q11 - q22), q12)
            out[k0 : k0 + chunk] = least.min(axis=1) / self.density
        return out


class LinearMembrane(Membrane):
    """Linear plane-stress elasticity (Ex. 4.7): ``W = h (mu eps : eps + lambda_bar / 2 (tr eps)^2)``, ``eps = sym(F - I)``.

    Not frame-indifferent: the small-amplitude reference for :class:`Membrane`.

    Parameters
    ----------
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio (0 <= nu < 0.5).
    rho : float
        Mass density [kg/m^3].
    thickness : float, optional
        [m].
    gravity : array_like (2,), optional
        Acceleration of gravity in the plane [m/s^2]; zero by default.
    """

    law = "linear elastic, plane stress"

    def energy(self, F):
        G = F - ca.DM.eye(2)
        eps = 0.5 * (G + G.T)
        tr = eps[0, 0] + eps[1, 1]
        return self.thickness * (self.mu * ca.sumsqr(eps) + 0.5 * self.lam_bar * tr**2)
