"""Structured space-time mesh of bilinear elements and its 1-D operators.

The space-time domain ``[0, L] x [t_start, t_end]`` is cut into
``n_s x n_t`` rectangles.  Because the bilinear shape functions are tensor
products ``N_a(s, t) = L_i(s) L_j(t)`` (thesis (4.92)), every integral of the
weak form (4.80) factors into 1-D integrals along ``s`` and ``t``; this
module holds those 1-D pieces.
"""

from __future__ import annotations

import numpy as np


def gauss_01(n):
    """Gauss-Legendre points and weights on [0, 1].

    Parameters
    ----------
    n : int
        Number of points (exact for polynomials of degree ``2 n - 1``).

    Returns
    -------
    x, w : ndarray, shape (n,)
        Points and weights; the weights sum to 1.
    """
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1), 0.5 * w


class SpaceTimeMesh:
    """Uniform structured mesh of ``n_s x n_t`` bilinear space-time elements.

    Parameters
    ----------
    length : float
        Reference length ``L`` of the continuum [m].
    n_s, n_t : int
        Elements along ``s`` and along ``t`` (at least one each).
    t_start, t_end : float
        Time window [s].

    Attributes
    ----------
    s : ndarray, shape (n_s + 1,)
        Nodal arc lengths.
    t : ndarray, shape (n_t + 1,)
        Nodal times ``t_j = t_start + j (t_end - t_start) / n_t``.
    """

    def __init__(self, length, n_s, n_t, t_start, t_end):
        for key, n in (("n_s", n_s), ("n_t", n_t)):
            if int(n) != n or n < 1:
                raise ValueError(f"{key} must be an integer >= 1 (got {n!r})")
        if not (np.isfinite(t_start) and np.isfinite(t_end) and t_end > t_start):
            raise ValueError(f"time window must satisfy t_end > t_start (got {t_start!r}, {t_end!r})")
        self.length = float(length)
        self.n_s, self.n_t = int(n_s), int(n_t)
        self.t_start, self.t_end = float(t_start), float(t_end)
        self.s = np.linspace(0.0, self.length, self.n_s + 1)
        self.t = np.linspace(self.t_start, self.t_end, self.n_t + 1)
        self.h_s = self.length / self.n_s
        self.h_t = (self.t_end - self.t_start) / self.n_t

    # -- 1-D operators along time, rows = test nodes 1..n_t ---------------
    def time_mass(self, y):
        """``sum_l int L_j L_l dt  y_l`` for test nodes j = 1..n_t.

        Parameters
        ----------
        y : ndarray, shape (..., n_t + 1, m)
            Nodal values, the time nodes 0..n_t on axis -2.

        Returns
        -------
        ndarray, shape (..., n_t, m)
        """
        h = self.h_t
        out = np.empty(y.shape[:-2] + (self.n_t,) + y.shape[-1:])
        out[..., :-1, :] = h / 6 * (y[..., :-2, :] + 4 * y[..., 1:-1, :] + y[..., 2:, :])
        out[..., -1, :] = h / 6 * (y[..., -2, :] + 2 * y[..., -1, :])
        return out

    def time_derivative(self, y):
        """``sum_l int L_j L_l' dt  y_l`` for test nodes j = 1..n_t.

        Parameters
        ----------
        y : ndarray, shape (..., n_t + 1, m)
            Nodal values, the time nodes 0..n_t on axis -2.

        Returns
        -------
        ndarray, shape (..., n_t, m)
        """
        out = np.empty(y.shape[:-2] + (self.n_t,) + y.shape[-1:])
        out[..., :-1, :] = 0.5 * (y[..., 2:, :] - y[..., :-2, :])
        out[..., -1, :] = 0.5 * (y[..., -1, :] - y[..., -2, :])
        return out

    def time_weights(self):
        """``int L_j dt`` for test nodes j = 1..n_t."""
        w = np.full(self.n_t, self.h_t)
        w[-1] = 0.5 * self.h_t
        return w

    def time_load(self, f, order=3):
        """``int L_j f(t) dt`` for j = 1..n_t by Gauss quadrature per element.

        Parameters
        ----------
        f : callable
            ``f(times) -> (N, m)``, vectorised.
        order : int, optional
            Gauss points per time element.

        Returns
        -------
        ndarray, shape (n_t, m)
        """
        tau, w = gauss_01(order)
        tq = self.t[:-1, None] + self.h_t * tau[None, :]
        vals = np.asarray(f(tq.ravel()), float).reshape(self.n_t, order, -1)
        left = np.einsum("q,kqc->kc", w * (1 - tau) * self.h_t, vals)  # weight of node k
        right = np.einsum("q,kqc->kc", w * tau * self.h_t, vals)      # weight of node k+1
        out = right.copy()
        out[:-1] += left[1:]
        return out

    # -- 1-D operators along s -------------------------------------------
    def space_mass(self, y):
        """Consistent mass ``sum_i' int L_i L_i' ds  y_i'`` along axis 0.

        Parameters
        ----------
        y : ndarray, shape (n_s + 1, ...)
            Nodal values, the space nodes on axis 0.

        Returns
        -------
        ndarray, shape of ``y``
        """
        h = self.h_s
        out = np.empty_like(y)
        if self.n_s == 1:
            out[0] = h / 6 * (2 * y[0] + y[1])
            out[1] = h / 6 * (y[0] + 2 * y[1])
            return out
        out[1:-1] = h / 6 * (y[:-2] + 4 * y[1:-1] + y[2:])
        out[0] = h / 6 * (2 * y[0] + y[1])
        out[-1] = h / 6 * (y[-2] + 2 * y[-1])
        return out

    def space_weights(self):
        """``int L_i ds`` for nodes i = 0..n_s."""
        w = np.full(self.n_s + 1, self.h_s)
        w[[0, -1]] = 0.5 * self.h_s
        return w

    def element_basis(self, n_space, n_time):
        """Shape functions of the bilinear element at its Gauss points.

        Parameters
        ----------
        n_space, n_time : int
            Gauss points along ``s`` and along ``t``.

        Returns
        -------
        N, G : ndarray, shape (4, n_space, n_time)
            ``N_a`` and ``dN_a/ds`` for local nodes ``a`` ordered
            (s0,t0), (s1,t0), (s0,t1), (s1,t1).
        W : ndarray, shape (n_space, n_time)
            Quadrature weights times the element area ``h_s h_t``.
        """
        xi, wxi = gauss_01(n_space)
        tau, wtau = gauss_01(n_time)
        ls = np.stack([1 - xi, xi])            # (2, r)
        dls = np.array([-1.0, 1.0]) / self.h_s  # (2,)
        lt = np.stack([1 - tau, tau])           # (2, q)
        N = np.empty((4, n_space, n_time))
        G = np.empty((4, n_space, n_time))
        for a, (i, j) in enumerate(((0, 0), (1, 0), (0, 1), (1, 1))):
            N[a] = ls[i][:, None] * lt[j][None, :]
            G[a] = dls[i] * np.broadcast_to(lt[j][None, :], (n_space, n_time))
        W = np.outer(wxi, wtau) * self.h_s * self.h_t
        return N, G, W

    def __repr__(self):
        """The length, the element counts and the time window."""
        return (f"SpaceTimeMesh(L={self.length}, n_s={self.n_s}, n_t={self.n_t}, "
                f"t=[{self.t_start}, {self.t_end}])")
