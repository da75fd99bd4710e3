"""Geometrically exact string (rope) and the linear elastic bar, thesis Sec. 2.1.

The string is a curve ``x(s, t)`` in ``R^d`` whose contact force is tangent to
it, ``n = N(v) x_s / v`` with stretch ``v = |x_s|`` (2.3)-(2.5).  Its
constitutive law derives from a stored energy ``W(v)``; the laws are the
objects of :mod:`flexible.models.laws` (the hyperelastic (2.7) and the
linear (2.8) law of Ex. 2.1, and any law registered there).

The linear elastic bar of Ex. 2.5 is ``d = 1`` with the linear law and no
gravity.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.base import Continuum1D, EndCondition
from flexible.models.laws import make_law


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
    law : str
        Name of the constitutive law (:func:`flexible.models.laws.law_names`),
        ``"hyperelastic"`` (2.7) or ``"linear"`` (2.8) among them.
    end : EndCondition, optional
        Condition at ``s = L`` (free by default).
    law_parameters : dict, optional
        The law's own parameters (floats by name).

    Raises
    ------
    ValueError
        A parameter out of range, an unknown law or law parameter.

    Attributes
    ----------
    law : str
        The law's name.
    constitutive_law : flexible.models.laws.StringLaw
        The law itself; the constitutive relations below are its.
    """

    space_quadrature = 1

    def __init__(self, EA, rhoA, L, gravity, law="hyperelastic", end=None, law_parameters=None):
        gravity = np.atleast_1d(np.asarray(gravity, float))
        if gravity.ndim != 1 or len(gravity) not in (1, 2, 3):
            raise ValueError("gravity must have 1, 2 or 3 components")
        for key, val in (("EA", EA), ("rhoA", rhoA), ("L", L)):
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{key} must be a positive number (got {val!r})")
        self.constitutive_law = make_law(law, EA, **(law_parameters or {}))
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
        return self.constitutive_law.energy(ca.sqrt(ca.dot(p, p)))

    # -- the energy's derivatives through the law -----------------------
    # The AD path of Continuum1D is the definition; the law's tension and
    # slope give the same numbers (tests compare them) several times faster,
    # which matters in every Newton step.
    def _tension_and_slope(self, v):
        return self.constitutive_law.tension_and_slope(v)

    def stress(self, x, p):
        p = np.asarray(p, float).reshape(-1, self.n_fields)
        v = np.linalg.norm(p, axis=1)
        N, _ = self._tension_and_slope(v)
        return (N / v)[:, None] * p, np.zeros_like(p)

    def tangent(self, x, p):
        """Contact force and its Hessian blocks at N points, in closed form through the law.

        ``n = N p / v`` and ``dn/dp = B I + (N' - B) p p^T / v^2`` with
        ``B = N / v`` and ``v = |p|`` (thesis (4.5)); the string has no
        moment and its energy does not depend on ``x``.

        Parameters
        ----------
        x : array_like, shape (N, d)
            Positions at the points [m] (unused).
        p : array_like, shape (N, d)
            Slopes ``x_s`` at the points.

        Returns
        -------
        n, mx : ndarray, shape (N, d)
            Contact force [N] and the zero ``dW/dx``.
        n_p, n_x, m_p, m_x : ndarray, shape (N, d, d)
            ``n_p[k, i, j] = d n_i / d p_j`` at point ``k`` [N]; the other
            blocks are zero.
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
        """Tension ``N(v)`` [N] of the law at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        return self.constitutive_law.tension(v)

    def stretch_for_tension(self, N):
        """Inverse of :meth:`tension`: the stretch that carries the tension ``N``.

        Parameters
        ----------
        N : array_like
            Tensions [N]; entries that are not finite give NaN.

        Returns
        -------
        ndarray
            Stretches, of the shape of ``N``.

        Raises
        ------
        ValueError
            The law is not invertible on the way or no stretch carries some
            tension (:meth:`flexible.models.laws.StringLaw.stretch_for_tension`).
        """
        return self.constitutive_law.stretch_for_tension(N)

    def slope_for_force(self, n):
        """Slope ``x_s`` of an element that carries the contact force ``n`` (rows), the inverse law.

        A string's force is a tension along its tangent: ``x_s = V(|n|) n / |n|``
        with ``V`` the inverse law (for ``d = 1`` ``x_s = V(n)`` of the signed
        force).

        Parameters
        ----------
        n : array_like, shape (N, d) or (d,)
            Contact forces [N], one per row.

        Returns
        -------
        ndarray, shape (N, d)
            Slopes; for ``d >= 2`` a row without force (``|n| = 0``), whose
            direction is undetermined, is NaN, which callers treat as unknown.

        Raises
        ------
        ValueError
            The law cannot be inverted at some force (see
            :meth:`stretch_for_tension`).
        """
        n = np.atleast_2d(np.asarray(n, float))
        if self.n_fields == 1:
            return self.stretch_for_tension(n)
        mag = np.linalg.norm(n, axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(mag > 0, self.stretch_for_tension(mag) * n / mag, np.nan)

    def analytic_wave_speeds(self, v):
        """Longitudinal and transversal speeds (4.23)-(4.27), material ``ds/dt``.

        ``rhoA c_long^2 = N'(v)`` and ``rhoA c_trans^2 = N(v) / v`` (4.22),
        from the law's :meth:`~flexible.models.laws.StringLaw.wave_speed_factors`.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        c_long, c_trans : ndarray
            ``c_trans`` is ``nan`` where the string is not in tension
            (``v <= 1``), ``c_long`` where the law softens to ``N'(v) <= 0``:
            where the problem is not hyperbolic.
        """
        v = np.asarray(v, float)
        c = np.sqrt(self.EA / self.rhoA)
        c1, c2 = self.constitutive_law.wave_speed_factors(v)
        with np.errstate(invalid="ignore"):
            c_long = np.where(c1 > 0, c * np.sqrt(np.abs(c1)), np.nan)
            c_trans = np.where(c2 > 0, c * np.sqrt(np.abs(c2)), np.nan)
        return c_long, c_trans

    # -- boundary at s = L ----------------------------------------------
    def end_inertia(self):
        """Point inertia per field attached at ``s = L``."""
        return np.full(self.n_fields, self.end.mass)

    def end_load(self, times):
        """Known part of the force at ``s = L``: the end mass's weight and the prescribed force.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].

        Returns
        -------
        ndarray, shape (N, d)
            ``M g + eta(t)`` [N].

        Raises
        ------
        ValueError
            The prescribed force is not finite.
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
        """Stretch ``v = |x_s|``; the problem is hyperbolic where it exceeds :attr:`measure_limit`.

        Parameters
        ----------
        x : array_like, shape (..., d)
            Positions [m] (unused).
        p : array_like, shape (..., d)
            Slopes ``x_s``.

        Returns
        -------
        ndarray, shape (...)
        """
        return np.linalg.norm(np.asarray(p, float), axis=-1)

    @property
    def measure_limit(self):
        """Lower bound of :meth:`strain_measure`: 1 (tension) for ``d >= 2``, else 0."""
        return 1.0 if self.needs_tension() else 0.0

    def stretch(self, p):
        """Stretch ``v = |x_s|`` of slopes ``p``.

        Parameters
        ----------
        p : array_like, shape (..., d)
            Slopes ``x_s``, components along the last axis.

        Returns
        -------
        ndarray, shape (...)
        """
        return np.linalg.norm(np.asarray(p, float), axis=-1)
