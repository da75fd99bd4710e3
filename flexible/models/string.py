"""Geometrically exact string (rope) and the linear elastic bar, thesis Sec. 2.1.

The string is a curve ``x(s, t)`` in ``R^d`` whose contact force is tangent to
it, ``n = N(v) x_s / v`` with stretch ``v = |x_s|`` (2.3)-(2.5).  Both
constitutive laws of Ex. 2.1 derive from a stored energy ``U(v)``:

* ``"hyperelastic"``: ``U = EA/4 (v^2 - 2 ln v - 1)``, ``N = EA/2 (v - 1/v)`` (2.7)
* ``"linear"``: ``U = EA/2 (v - 1)^2``, ``N = EA (v - 1)`` (2.8)

The linear elastic bar of Ex. 2.5 is ``d = 1`` with the linear law and no
gravity.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.base import Continuum1D, EndCondition

LAWS = ("hyperelastic", "linear")


class String(Continuum1D):
    """A homogeneous string in ``d`` dimensions.

    Parameters
    ----------
    EA : float
        Axial stiffness [N].
    rhoA : float
        Mass per unit reference length [kg/m].
    L : float
        Reference (stress-free) length [m].
    gravity : array_like, shape (d,)
        Gravitational acceleration [m/s^2]; its length sets ``d``.
    law : {"hyperelastic", "linear"}
        Constitutive law (2.7) or (2.8).
    end : EndCondition, optional
        Condition at ``s = L`` (free by default).
    """

    space_quadrature = 1

    def __init__(self, EA, rhoA, L, gravity, law="hyperelastic", end=None):
        gravity = np.atleast_1d(np.asarray(gravity, float))
        if gravity.ndim != 1 or len(gravity) not in (1, 2, 3):
            raise ValueError("gravity must have 1, 2 or 3 components")
        for key, val in (("EA", EA), ("rhoA", rhoA), ("L", L)):
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{key} must be a positive number (got {val!r})")
        if law not in LAWS:
            raise ValueError(f"law must be one of {LAWS} (got {law!r})")
        self.EA, self.rhoA, self.length = float(EA), float(rhoA), float(L)
        self.law = law
        self.gravity = gravity
        self.n_fields = len(gravity)
        self.field_names = ("x", "y", "z")[: self.n_fields]
        self.inertia = np.full(self.n_fields, self.rhoA)
        self.body_force = self.rhoA * gravity
        self.end = end if end is not None else EndCondition()

    # -- constitutive law -----------------------------------------------
    def energy(self, x, p):
        v = ca.sqrt(ca.dot(p, p))
        if self.law == "hyperelastic":
            return self.EA / 4 * (v**2 - 2 * ca.log(v) - 1)
        return self.EA / 2 * (v - 1) ** 2

    # -- closed-form derivatives of the energy --------------------------
    # The AD path of Continuum1D is the definition; these closed forms give
    # the same numbers (tests compare them) several times faster, which
    # matters in every Newton step.
    def _tension_and_slope(self, v):
        if self.law == "hyperelastic":
            return self.EA / 2 * (v - 1 / v), self.EA / 2 * (1 + 1 / v**2)
        return self.EA * (v - 1), np.full_like(v, self.EA)

    def stress(self, x, p):
        p = np.asarray(p, float).reshape(-1, self.n_fields)
        v = np.linalg.norm(p, axis=1)
        N, _ = self._tension_and_slope(v)
        return (N / v)[:, None] * p, np.zeros_like(p)

    def tangent(self, x, p):
        """``n = N p / v`` and ``dn/dp = B I + (N' - B) p p^T / v^2``, ``B = N / v`` (thesis (4.5)).

        Parameters
        ----------
        x, p : ndarray, shape (N, d)
            Fields (unused: the energy depends on ``p`` only) and slopes at N points.

        Returns
        -------
        n, mx : ndarray, shape (N, d)
            Contact force and ``dW/dx = 0``.
        n_p, n_x, m_p, m_x : ndarray, shape (N, d, d)
            ``dn/dp`` and three zero blocks.
        """
        p = np.asarray(p, float).reshape(-1, self.n_fields)
        v = np.linalg.norm(p, axis=1)
        N, dN = self._tension_and_slope(v)
        B = N / v
        e = p / v[:, None]
        n_p = B[:, None, None] * np.eye(self.n_fields) + (dN - B)[:, None, None] * e[:, :, None] * e[:, None, :]
        zero = np.zeros_like(n_p)
        return B[:, None] * p, np.zeros_like(p), n_p, zero, zero, zero

    def uses_fields(self):
        return False

    def tension(self, v):
        """Tension ``N(v)`` of (2.7)/(2.8) for stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray, shape of ``v``
            Tension [N].
        """
        v = np.asarray(v, float)
        if self.law == "hyperelastic":
            return self.EA / 2 * (v - 1 / v)
        return self.EA * (v - 1)

    def stretch_for_tension(self, N):
        """Inverse of :meth:`tension`: the stretch that carries tension ``N``.

        Parameters
        ----------
        N : array_like
            Tensions [N].

        Returns
        -------
        ndarray, shape of ``N``
            Stretches.
        """
        n = np.asarray(N, float) / self.EA
        if self.law == "hyperelastic":
            return n + np.sqrt(n**2 + 1)
        return 1 + n

    def slope_for_force(self, n):
        """Slope ``x_s`` of an element that carries the contact force ``n`` (rows), the inverse law.

        A string's force is a tension along its tangent: ``x_s = V(|n|) n / |n|``
        (for ``d = 1`` the signed force).  Rows without force give ``None``
        entries as NaN, which callers treat as unknown.

        Parameters
        ----------
        n : array_like, shape (N, d) or (d,)
            Contact forces [N].

        Returns
        -------
        ndarray, shape (N, d)
            Slopes ``x_s``.
        """
        n = np.atleast_2d(np.asarray(n, float))
        if self.n_fields == 1:
            return self.stretch_for_tension(n)
        mag = np.linalg.norm(n, axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(mag > 0, self.stretch_for_tension(mag) * n / mag, np.nan)

    def analytic_wave_speeds(self, v):
        """Longitudinal and transversal speeds (4.23)-(4.27), material ``ds/dt``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        c_long, c_trans : ndarray
            ``c_trans`` is ``nan`` where the string is not in tension
            (``v <= 1``), i.e. where the problem is not hyperbolic.
        """
        v = np.asarray(v, float)
        c = np.sqrt(self.EA / self.rhoA)
        if self.law == "hyperelastic":
            c_long = c * np.sqrt(0.5 * (1 + 1 / v**2))
            c2 = 0.5 * (1 - 1 / v**2)
        else:
            c_long = c * np.ones_like(v)
            c2 = (v - 1) / v
        with np.errstate(invalid="ignore"):
            c_trans = np.where(c2 > 0, c * np.sqrt(np.abs(c2)), np.nan)
        return c_long, c_trans

    # -- boundary at s = L ----------------------------------------------
    def end_inertia(self):
        """Point inertia per field attached at ``s = L``: the end mass in every component [kg]."""
        return np.full(self.n_fields, self.end.mass)

    def end_load(self, times):
        """Known part of the force at ``s = L``: ``M g + eta(t)``.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].

        Returns
        -------
        ndarray, shape (N, d)
            Force [N].
        """
        times = np.atleast_1d(np.asarray(times, float))
        return self.end.mass * self.gravity[None, :] + self.end.force(times, self.n_fields)

    def total_mass(self):
        """Mass of the string and its end mass [kg]."""
        return self.rhoA * self.length + self.end.mass

    def needs_tension(self):
        """A string in d >= 2 is hyperbolic only under tension (Ex. 4.2)."""
        return self.n_fields >= 2

    measure_name = "stretch"

    def strain_measure(self, x, p):
        """Stretch ``v = |x_s|``; it must exceed :attr:`measure_limit`.

        Parameters
        ----------
        x, p : array_like, shape (N, d)
            Fields (unused) and slopes.

        Returns
        -------
        ndarray, shape (N,)
        """
        return np.linalg.norm(np.asarray(p, float), axis=-1)

    @property
    def measure_limit(self):
        """Bound the stretch must exceed: 1 (tension) for ``d >= 2``, 0 for a bar."""
        return 1.0 if self.needs_tension() else 0.0

    def stretch(self, p):
        """Stretch ``v = |p|`` of slopes ``p``.

        Parameters
        ----------
        p : array_like, shape (..., d)
            Slopes ``x_s``.

        Returns
        -------
        ndarray, shape (...)
        """
        return np.linalg.norm(np.asarray(p, float), axis=-1)
