"""Rest-to-rest time profiles ``y(t)``, rising from 0 before ``t0`` to 1 after ``tf``.

The smooth step (4.101), the composite step (4.105), polynomial steps of any
smoothness and the double composite step of (5.11), as CasADi expressions of
the time symbol, with the table `PROFILES` by which scenes name them.
"""

import math
import operator

import casadi as ca
import numpy as np


def _interval(t0, tf):
    t0, tf = float(t0), float(tf)
    if not (np.isfinite(t0) and np.isfinite(tf) and tf > t0):
        raise ValueError(f"tf ({tf}) must be finite and exceed t0 ({t0})")
    return t0, tf


def _rest_to_rest(t, t0, tf, rise):
    # if_else rather than clipping tau keeps each piece's derivatives exact
    # and those outside [t0, tf] exactly zero.
    t0, tf = _interval(t0, tf)
    tau = (t - t0) / (tf - t0)
    return ca.if_else(t <= t0, 0, ca.if_else(t >= tf, 1, rise(tau)))


def smooth_step(t, t0, tf):
    """Smooth step, thesis eq. (4.101).

    Parameters
    ----------
    t : casadi.SX
        Time symbol.
    t0, tf : float
        Start and end of the rise, tf > t0.

    Returns
    -------
    casadi.SX
        1/2 sin(pi tau - pi/2) + 1/2, tau = (t - t0)/(tf - t0), on [t0, tf];
        0 before and 1 after.

    Notes
    -----
    C^1: the second derivative jumps from 0 to pi^2/(2 (tf - t0)^2) at t0.
    """
    return _rest_to_rest(t, t0, tf, lambda tau: 0.5 * ca.sin(ca.pi * tau - ca.pi / 2) + 0.5)


def composite_step(t, t0, tf):
    """Composite step, thesis eq. (4.105).

    Parameters
    ----------
    t : casadi.SX
        Time symbol.
    t0, tf : float
        Start and end of the rise, tf > t0.

    Returns
    -------
    casadi.SX
        1 - 1/2 (cos(pi/2 (sin(pi tau - pi/2) + 1)) + 1), which equals
        1/2 (1 - cos(pi y)) with y the smooth step; 0 before t0, 1 after tf.

    Notes
    -----
    C^3: the first three derivatives vanish at both ends, the fourth jumps.
    """
    return _rest_to_rest(
        t, t0, tf, lambda tau: 1 - 0.5 * (ca.cos(ca.pi / 2 * (ca.sin(ca.pi * tau - ca.pi / 2) + 1)) + 1)
    )


def _smoothness(k):
    if isinstance(k, bool) or not hasattr(k, "__index__"):
        raise ValueError(f"smoothness must be an integer, got {k!r}")
    if operator.index(k) < 1:
        raise ValueError(f"smoothness must be >= 1, got {k}")
    return operator.index(k)


def polynomial_step(t, t0, tf, smoothness):
    """Rest-to-rest polynomial step of degree 2k + 1, C^k and monotone.

    Parameters
    ----------
    t, t0, tf
        As in `smooth_step`.
    smoothness : int
        k >= 1, the number of derivatives vanishing at both ends.

    Returns
    -------
    casadi.SX
        tau^(k+1) sum_{j=0}^{k} binom(k+j, j) (1 - tau)^j on [t0, tf];
        0 before and 1 after (k = 1 the cubic, k = 2 the quintic step).
    """
    k = _smoothness(smoothness)
    return _rest_to_rest(
        t, t0, tf, lambda tau: tau ** (k + 1) * sum(math.comb(k + j, j) * (1 - tau) ** j for j in range(k + 1))
    )


def double_composite_step(t, t0, tf):
    """``1/2 (1 - cos(pi y))`` with ``y`` the composite step: the translation profile of
    thesis (5.11), whose position components are ``1 - cos(phi)`` with ``phi`` rising
    from 0 to pi along the composite step (5.10).  At least C^3.

    Parameters
    ----------
    t : casadi.SX
        Time symbol.
    t0, tf : float
        Start and end of the rise, tf > t0.

    Returns
    -------
    casadi.SX
        0 before t0, 1 after tf.
    """
    return 0.5 * (1 - ca.cos(ca.pi * composite_step(t, t0, tf)))


PROFILES = {
    "smooth_step": smooth_step,
    "composite_step": composite_step,
    "polynomial": polynomial_step,
    "double_composite_step": double_composite_step,
}


def profile_smoothness(kind, smoothness=None):
    """Differentiability class m (C^m) of the profile `kind` of `PROFILES`.

    Parameters
    ----------
    kind : str
        A key of `PROFILES`.
    smoothness : int, optional
        The k of the polynomial profile, required for it and ignored otherwise.

    Returns
    -------
    int
        1 for the smooth step, 3 for the composite steps, k for polynomials.

    Raises
    ------
    ValueError
        An unknown profile, or a polynomial without a valid k.
    """
    if kind not in PROFILES:
        raise ValueError(f"unknown profile {kind!r}; use one of {list(PROFILES)}")
    if kind == "polynomial":
        return _smoothness(smoothness)
    return 1 if kind == "smooth_step" else 3


def _profile(kind, t, t0, tf, smoothness):
    profile_smoothness(kind, smoothness)
    if kind == "polynomial":
        return polynomial_step(t, t0, tf, smoothness)
    return PROFILES[kind](t, t0, tf)
