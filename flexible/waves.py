"""Wave speeds along a configuration, travel times and hyperbolicity (Sec. 4.1)."""

from __future__ import annotations

import numpy as np


def element_state(model, s, X):
    """Midpoint fields and slopes of each element of a nodal configuration."""
    h = np.diff(s)[:, None]
    return 0.5 * (X[1:] + X[:-1]), (X[1:] - X[:-1]) / h


def element_wave_speeds(model, s, X):
    """Squared characteristic speeds per element, ascending, shape (n_el, m).

    Negative entries mark elements where the problem is not hyperbolic
    (a string under compression or slack, Ex. 4.2).
    """
    x, p = element_state(model, s, X)
    return model.squared_wave_speeds(x, p)


def travel_time(model, s, X):
    """Time the slowest wave needs from ``s = L`` to ``s = 0``.

    ``tau = sum_e h_e / c_min,e`` along the configuration ``X``: the delay
    between the servo end and the actuated end that makes pre- and
    post-actuation phases necessary (Rem. 4.9).  Returns ``inf`` if some
    element has a vanishing or imaginary speed.
    """
    c2 = element_wave_speeds(model, s, X)[:, 0]
    if np.any(c2 <= 0):
        return np.inf
    return float(np.sum(np.diff(s) / np.sqrt(c2)))
