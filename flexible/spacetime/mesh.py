"""Structured space-time mesh of bilinear elements and its 1-D operators.

The space-time domain ``[0, L] x [t_start, t_end]`` is cut into
``n_s x n_t`` rectangles.  Because the bilinear shape functions are tensor
products ``N_a(s, t) = L_i(s) L_j(t)`` (thesis (4.92)), every integral of the
weak form (4.80) factors into 1-D integrals along ``s`` and ``t``; this
module applies those 1-D pieces (the linear-element stencils of
:mod:`flexible.spacetime.elements`) with the mesh's step sizes.
"""

from __future__ import annotations

import numpy as np

from flexible.spacetime.elements import Line2, apply_difference, apply_mass, assemble_line, gauss_01, line_weights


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

    Raises
    ------
    ValueError
        If ``n_s`` or ``n_t`` is not an integer >= 1, or ``t_end <= t_start``.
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
        return apply_mass(y, self.h_t, axis=-2, first_row=1)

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
        return apply_difference(y, axis=-2, first_row=1)

    def time_weights(self):
        """``int L_j dt`` for test nodes j = 1..n_t."""
        return line_weights(self.h_t, self.n_t)[1:]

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
        L = Line2.shape(tau[:, None])[0]
        # contribution of element k to its node a
        per = np.stack([np.einsum("q,kqc->kc", w * L[:, a] * self.h_t, vals) for a in (0, 1)], axis=1)
        return assemble_line(per, first_row=1)

    # -- 1-D operators along s -------------------------------------------
    def space_mass(self, y):
        """Consistent mass ``sum_i' int L_i L_i' ds  y_i'`` along axis 0.

        Parameters
        ----------
        y : ndarray, shape (n_s + 1, ...)
            Nodal values, the nodes 0..n_s on axis 0.

        Returns
        -------
        ndarray, shape (n_s + 1, ...)
        """
        return apply_mass(y, self.h_s, axis=0)

    def space_weights(self):
        """``int L_i ds`` for nodes i = 0..n_s."""
        return line_weights(self.h_s, self.n_s)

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
        ls, dls = Line2.shape(xi[:, None])
        ls, dls = ls.T, dls[0, :, 0] / self.h_s  # (2, r), (2,)
        lt = Line2.shape(tau[:, None])[0].T  # (2, q)
        N = np.empty((4, n_space, n_time))
        G = np.empty((4, n_space, n_time))
        for a, (i, j) in enumerate(((0, 0), (1, 0), (0, 1), (1, 1))):
            N[a] = ls[i][:, None] * lt[j][None, :]
            G[a] = dls[i] * np.broadcast_to(lt[j][None, :], (n_space, n_time))
        W = np.outer(wxi, wtau) * self.h_s * self.h_t
        return N, G, W

    def __repr__(self):
        """Its length, element counts and time window."""
        return f"SpaceTimeMesh(L={self.length}, n_s={self.n_s}, n_t={self.n_t}, t=[{self.t_start}, {self.t_end}])"
