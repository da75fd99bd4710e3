"""Analytic reference: inverse dynamics of the linear elastic bar (Rem. 2.6)."""

from __future__ import annotations

import numpy as np


def bar_actuation(EA, rhoA, L, gamma_velocity, times):
    """Actuating force of the free linear bar, thesis (2.22)/(2.32).

    ``f(t) = EA / (2 c) (gamma'(t - L/c) - gamma'(t + L/c))`` with
    ``c = sqrt(EA / rhoA)``; ``f = EA u_s(0, t)`` is the thesis's sign
    (the contact force at ``s = 0``), so the actuator applies ``-f``.

    Parameters
    ----------
    EA, rhoA, L : float
    gamma_velocity : callable
        ``gamma_velocity(times) -> (N,)`` or ``(N, 1)`` velocity of the
        prescribed end displacement.
    times : ndarray, shape (N,)

    Returns
    -------
    ndarray, shape (N,)
    """
    c = np.sqrt(EA / rhoA)
    tau = L / c
    times = np.asarray(times, float)
    dg = lambda tt: np.asarray(gamma_velocity(tt), float).reshape(len(tt))
    return EA / (2 * c) * (dg(times - tau) - dg(times + tau))
