"""Wave speeds along a configuration, travel times and hyperbolicity (Sec. 4.1)."""

from __future__ import annotations

import numpy as np


def element_state(model, s, X):
    """Midpoint fields and slopes of each element of a nodal configuration.

    Parameters
    ----------
    model : flexible.models.base.Continuum1D
        The continuum (unused: the state is the same for every model).
    s : ndarray, shape (n + 1,)
        Nodal arc lengths [m].
    X : ndarray, shape (n + 1, m)
        Nodal fields.

    Returns
    -------
    x, p : ndarray, shape (n, m)
        Fields at the element midpoints and their slopes ``dX/ds``.
    """
    h = np.diff(s)[:, None]
    return 0.5 * (X[1:] + X[:-1]), (X[1:] - X[:-1]) / h


def element_wave_speeds(model, s, X):
    """Squared characteristic speeds per element, ascending, shape (n_el, m).

    Negative entries mark elements where the problem is not hyperbolic
    (a string under compression or slack, Ex. 4.2).

    Parameters
    ----------
    model : flexible.models.base.Continuum1D
        The continuum.
    s : ndarray, shape (n + 1,)
        Nodal arc lengths [m].
    X : ndarray, shape (n + 1, m)
        Nodal fields.

    Returns
    -------
    ndarray, shape (n, m)
        Squared material speeds at the element midpoints [m^2/s^2].
    """
    x, p = element_state(model, s, X)
    return model.squared_wave_speeds(x, p)


def travel_time(model, s, X):
    """Time the slowest wave needs from ``s = L`` to ``s = 0``.

    ``tau = int_0^L ds / c_min(s)`` along the configuration ``X``: the delay
    between the servo end and the actuated end that makes pre- and
    post-actuation phases necessary (Rem. 4.9).  The squared speeds are
    known at the element midpoints; they are taken piecewise linear in
    ``s`` (nodal values by averaging, linear extrapolation at both ends),
    for which each element contributes exactly ``2 h / (c_i + c_{i+1})``.
    This keeps the integrable singularity of a free string end, where the
    transverse speed vanishes, instead of underestimating it as a midpoint
    rule would.

    Parameters
    ----------
    model : flexible.models.base.Continuum1D
        The continuum.
    s : ndarray, shape (n + 1,)
        Nodal arc lengths [m].
    X : ndarray, shape (n + 1, m)
        Nodal fields of the configuration.

    Returns
    -------
    float
        ``tau`` [s]; ``inf`` if some element has a vanishing or imaginary speed.
    """
    c2 = element_wave_speeds(model, s, X)[:, 0]
    if np.any(c2 <= 0):
        return np.inf
    h = np.diff(s)
    if len(c2) == 1:
        return float(h[0] / np.sqrt(c2[0]))
    nodal = np.empty(len(c2) + 1)
    nodal[1:-1] = 0.5 * (c2[:-1] + c2[1:])
    nodal[0] = 1.5 * c2[0] - 0.5 * c2[1]
    nodal[-1] = 1.5 * c2[-1] - 0.5 * c2[-2]
    c = np.sqrt(np.clip(nodal, 0.0, None))
    return float(np.sum(2 * h / (c[:-1] + c[1:])))


def march_amplification(c, h_s, h_t):
    """Growth per element of the fastest temporal mode when marching in ``s``.

    For the linear wave equation with speed ``c``, bilinear space-time
    elements (consistent mass along ``s``, continuous Galerkin in time) give
    along ``s`` the three-term recursion
    ``(1 - mu)^2 + (r^2 / 6)(1 + 4 mu + mu^2) = 0`` for a temporal mode of
    discrete frequency ``w``, with ``r = w h_s / c``.  Its roots have
    ``|mu| = 1`` for ``r^2 <= 12`` and one root grows beyond, and the highest
    frequency the Galerkin time derivative represents is ``w = sqrt(3) / h_t``.
    Hence the discrete problem is neutrally stable along ``s`` when
    ``c h_t / h_s >= 1/2`` and amplifies high temporal frequencies otherwise
    (a 'reverse' Courant condition: time elements must not be too short).
    Applied element-wise with the local slowest speed this is a
    frozen-coefficient estimate for nonlinear strings.

    Parameters
    ----------
    c : ndarray
        Slowest wave speed per element (material, ``ds/dt``).
    h_s, h_t : float
        Element sizes along ``s`` [m] and ``t`` [s].

    Returns
    -------
    ndarray
        ``max |mu|`` per element; the product over the elements estimates the
        amplification from ``s = L`` to ``s = 0``.
    """
    c = np.asarray(c, float)
    with np.errstate(divide="ignore"):
        r2 = 3.0 * (h_s / (c * h_t)) ** 2
    a = 1 + r2 / 6
    b = 2 * r2 / 3 - 2
    disc = b * b - 4 * a * a
    return np.where(disc > 0, (np.abs(b) + np.sqrt(np.clip(disc, 0, None))) / (2 * a), 1.0)
