"""The two string laws of the thesis, with closed forms for all that the base class derives.

* :class:`HyperelasticLaw`: ``W = EA/4 (v^2 - 2 ln v - 1)``, ``N = EA/2 (v - 1/v)`` (2.7)
* :class:`LinearLaw`: ``W = EA/2 (v - 1)^2``, ``N = EA (v - 1)`` (2.8)
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.string_law import StringLaw


class HyperelasticLaw(StringLaw):
    """The hyperelastic law (2.7): ``W = EA/4 (v^2 - 2 ln v - 1)``, ``N = EA/2 (v - 1/v)``.

    Parameters
    ----------
    EA : float
        Axial stiffness [N].
    """

    def energy(self, v):
        return self.EA / 4 * (v**2 - 2 * ca.log(v) - 1)

    def stored_energy(self, v):
        """Stored energy ``W(v) = EA/4 (v^2 - 2 ln v - 1)`` [J/m] at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        v = np.asarray(v, float)
        return self.EA / 4 * (v**2 - 2 * np.log(v) - 1)

    def tension(self, v):
        """Tension ``N(v) = EA/2 (v - 1/v)`` [N] at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        v = np.asarray(v, float)
        return self.EA / 2 * (v - 1 / v)

    def tension_and_slope(self, v):
        v = np.asarray(v, float)
        return self.EA / 2 * (v - 1 / v), self.EA / 2 * (1 + 1 / v**2)

    def stretch_for_tension(self, N):
        n = np.asarray(N, float) / self.EA
        return n + np.sqrt(n**2 + 1)

    def wave_speed_factors(self, v):
        v = np.asarray(v, float)
        return 0.5 * (1 + 1 / v**2), 0.5 * (1 - 1 / v**2)

    def tension_expression(self, v, functions):
        return self.EA / 2 * (v - 1 / v)


class LinearLaw(StringLaw):
    """The linear law (2.8): ``W = EA/2 (v - 1)^2``, ``N = EA (v - 1)``.

    Parameters
    ----------
    EA : float
        Axial stiffness [N].
    """

    linear = True

    def energy(self, v):
        return self.EA / 2 * (v - 1) ** 2

    def stored_energy(self, v):
        """Stored energy ``W(v) = EA/2 (v - 1)^2`` [J/m] at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        v = np.asarray(v, float)
        return self.EA / 2 * (v - 1) ** 2

    def tension(self, v):
        """Tension ``N(v) = EA (v - 1)`` [N] at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        v = np.asarray(v, float)
        return self.EA * (v - 1)

    def tension_and_slope(self, v):
        v = np.asarray(v, float)
        return self.EA * (v - 1), np.full_like(v, self.EA)

    def stretch_for_tension(self, N):
        return 1 + np.asarray(N, float) / self.EA

    def wave_speed_factors(self, v):
        v = np.asarray(v, float)
        return np.ones_like(v), (v - 1) / v

    def tension_expression(self, v, functions):
        return self.EA * (v - 1)
