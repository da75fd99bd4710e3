"""Semi-discrete FEM in space (thesis Sec. 3.1) and the static equilibrium.

The equilibrium supplies the initial line of the space-time problem and
Newton's starting guess.  It uses the same elements, quadrature and load
vector as the space-time assembly, so a trajectory at rest is reproduced
exactly by the space-time solution.
"""

from __future__ import annotations

import numpy as np

from flexible.banded import BandLU
from flexible.spacetime.elements import gauss_01
from flexible.spacetime.newton import newton, NewtonError


class EquilibriumError(RuntimeError):
    """The static equilibrium could not be found."""


def internal_force(model, s, X, with_tangent=False, per_element=False, free=None):
    """Semi-discrete internal force (3.7)_2 at the nodes, optionally the tangent.

    Parameters
    ----------
    model : Continuum1D
        The continuum (its ``stress``/``tangent`` and ``space_quadrature``).
    s : ndarray, shape (n + 1,)
        Nodal arc lengths (uniform).
    X : ndarray, shape (n + 1, m)
        Nodal fields.
    with_tangent : bool
        Also return the stiffness matrix ``K = dF/dX``.
    per_element : bool
        Return the forces of each element on its two nodes, shape (n, 2, m),
        before they are summed (no tangent).
    free : ndarray of bool, shape ((n + 1) m,), optional
        With the tangent: return it for these degrees of freedom only, in LAPACK band storage
        (:class:`BandedTangent`), instead of the whole sparse matrix.  The held ones must be at
        ``s = 0``, so that the band keeps its width.

    Returns
    -------
    F : ndarray, shape (n + 1, m)
        Internal nodal forces [N].
    K : scipy.sparse.csr_matrix, shape ((n + 1) m, (n + 1) m), or BandedTangent, if requested
        Their tangent, node-major.
    """
    m = model.n_fields
    n_el = len(s) - 1
    h = s[1] - s[0]
    xi, w = gauss_01(model.space_quadrature)
    Ls = np.stack([1 - xi, xi])  # (2, r)
    dL = np.array([-1.0, 1.0]) / h  # (2,)
    ends = np.stack([X[:-1], X[1:]], axis=1)  # (e, 2, m)
    x = np.einsum("ar,eac->erc", Ls, ends)
    p = np.broadcast_to(((X[1:] - X[:-1]) / h)[:, None, :], x.shape)
    xs, ps = x.reshape(-1, m), np.ascontiguousarray(p).reshape(-1, m)
    if with_tangent:
        n, mx, n_p, n_x, m_p, m_x = model.tangent(xs, ps)
    else:
        n, mx = model.stress(xs, ps)
    n, mx = n.reshape(n_el, -1, m), mx.reshape(n_el, -1, m)
    wh = w * h
    Fe = np.einsum("a,r,erc->eac", dL, wh, n) + np.einsum("ar,r,erc->eac", Ls, wh, mx)
    if per_element:
        return Fe
    F = np.zeros_like(X)
    F[:-1] += Fe[:, 0]
    F[1:] += Fe[:, 1]
    if not with_tangent:
        return F
    sh = (n_el, -1, m, m)
    n_p, n_x, m_p, m_x = (a.reshape(sh) for a in (n_p, n_x, m_p, m_x))
    Ke = (
        np.einsum("a,b,r,ercd->eabcd", dL, dL, wh, n_p)
        + np.einsum("a,br,r,ercd->eabcd", dL, Ls, wh, n_x)
        + np.einsum("ar,b,r,ercd->eabcd", Ls, dL, wh, m_p)
        + np.einsum("ar,br,r,ercd->eabcd", Ls, Ls, wh, m_x)
    )
    e = np.arange(n_el)[:, None, None, None, None]
    a = np.arange(2)[None, :, None, None, None]
    b = np.arange(2)[None, None, :, None, None]
    c = np.arange(m)[None, None, None, :, None]
    d = np.arange(m)[None, None, None, None, :]
    rows = np.broadcast_to((e + a) * m + c, Ke.shape).ravel()
    cols = np.broadcast_to((e + b) * m + d, Ke.shape).ravel()
    size = (n_el + 1) * m
    if free is not None:
        return F, BandedTangent(Ke.ravel(), rows, cols, free, 2 * m - 1)
    import scipy.sparse as sp  # the banded tangent above is what the equilibrium takes

    K = sp.csr_matrix((Ke.ravel(), (rows, cols)), shape=(size, size))
    return F, K


class BandedTangent:
    """The semi-discrete tangent on the free degrees of freedom, in LAPACK ``gbtrf`` band storage.

    A 1-D mesh couples neighbouring nodes only, so the tangent has ``2m - 1`` diagonals on each side;
    the equilibrium's Newton solves it by banded LU instead of a sparse LU, which on the few hundred
    unknowns of a line costs more to set up than to factor.

    Parameters
    ----------
    values, rows, cols : ndarray
        The element tangents' entries and their global indices.
    free : ndarray of bool
        The degrees of freedom kept.
    width : int
        Diagonals below and above the main one.
    """

    def __init__(self, values, rows, cols, free, width):
        position = np.cumsum(free) - 1
        keep = free[rows] & free[cols]
        r, c = position[rows[keep]], position[cols[keep]]
        self.n, self.kl = int(free.sum()), int(width)
        self.ab = np.zeros((3 * self.kl + 1, self.n))
        np.add.at(self.ab, (2 * self.kl + r - c, c), values[keep])

    def diagonal(self):
        """The main diagonal."""
        return self.ab[2 * self.kl]


def external_force(model, s, t):
    """Consistent nodal loads: body force (3.7)_3 plus the end load at ``s = L``.

    Parameters
    ----------
    model : Continuum1D
        Its ``body_force`` and ``end_load``.
    s : ndarray, shape (n + 1,)
        Nodal arc lengths (uniform).
    t : float
        Instant of the end load [s].

    Returns
    -------
    ndarray, shape (n + 1, m)
        Nodal loads [N].
    """
    h = s[1] - s[0]
    w = np.full(len(s), h)
    w[[0, -1]] = h / 2
    F = model.body_force[None, :] * w[:, None]
    F[-1] += model.end_load(np.array([t]))[0]
    return F


class _RegularisedLU:
    """Banded LU of ``K + mu I``; ``mu`` is tiny and only keeps the first
    step well defined when a string starts unstretched, where its transverse
    stiffness ``N / v`` vanishes.  It does not change the converged state."""

    def __init__(self, mu_rel=1e-10):
        self.mu_rel = mu_rel

    def factor(self, K):
        mu = self.mu_rel * max(abs(K.diagonal()).max(), 1e-300)
        ab = K.ab.copy()
        ab[2 * K.kl] += mu
        self._lu = BandLU(ab, K.kl, K.kl)
        return self

    def solve(self, rhs):
        return self._lu.solve(rhs)


def static_equilibrium(model, n_elements, anchor=None, direction=None, t=0.0, tol=1e-12, max_load_steps=64, held=None):
    """Static equilibrium of a continuum held at ``s = 0``, by Newton with load stepping.

    Parameters
    ----------
    model : Continuum1D
        Supplies internal forces, body force and the end load at ``s = L``.
    n_elements : int
        Elements along ``s``.
    anchor : array_like, shape (m,), optional
        Position of the held node ``s = 0`` (default the origin).
    direction : array_like, shape (m,), optional
        Direction of the straight, unstretched starting guess; default the
        direction of the resultant load (gravity and end load), else the
        first axis.
    t : float
        Time at which a prescribed end force is evaluated.
    tol : float
        Relative residual tolerance of each Newton solve.
    max_load_steps : int
        Upper bound on load increments; a failed increment is halved.
    held : sequence of int, optional
        Fields of the node ``s = 0`` that are held at ``anchor`` (default
        all); the others are free there (a pinned beam end, say).

    Returns
    -------
    X : ndarray, shape (n_elements + 1, m)
        Nodal positions (fields).
    f0 : ndarray, shape (m,)
        Contact force ``n(0)`` that holds the continuum (thesis sign (2.10));
        the holder applies ``-f0``.
    info : dict
        ``load_steps`` (list of load factors: 0..1 for the load along the
        starting line, 1..2 while the rest of the load is blended in),
        ``iterations`` (total Newton iterations).

    Notes
    -----
    Large stretches (Ex. 4.24 reaches v of about 20 at the top) may defeat
    a single Newton solve from the unstretched state; then the load factor
    is raised in increments, each solve starting from the previous state.
    A string starts straight and unstretched, where it has no transverse
    stiffness, so loads across the starting line (a sideways end force) are
    blended in only after the loads along it have stretched it.
    """
    m = model.n_fields
    s = np.linspace(0.0, model.length, n_elements + 1)
    anchor = np.zeros(m) if anchor is None else np.asarray(anchor, float)
    F_ext = external_force(model, s, t)
    X, e = model.straight_configuration(s, anchor, direction, resultant=F_ext.sum(axis=0))
    held = list(range(m)) if held is None else list(held)
    free = np.ones((n_elements + 1) * m, bool)
    free[held] = False
    # forces scale with the load, or with the stiffness when there is none
    K_ref = internal_force(model, s, X, with_tangent=True, free=np.ones_like(free))[1]
    force_scale = max(np.abs(F_ext).max(), np.abs(K_ref.diagonal()).max() * (s[1] - s[0]))

    # loads split into the part along the starting line and the rest: the
    # along-part is applied first (a straight string has no transverse
    # stiffness before it is stretched), then the rest is blended in
    if e is None:  # a model with stiffness across its line needs no split
        F_along, F_across = F_ext, np.zeros_like(F_ext)
    else:
        F_along = np.outer(F_ext @ e, e)
        F_across = F_ext - F_along

    def solve_at(loads, X_start):
        base = X_start.ravel().copy()

        def fill(z):
            out = base.copy()
            out[free] = z
            return out.reshape(-1, m)

        def jac(z):
            F, K = internal_force(model, s, fill(z), with_tangent=True, free=free)
            return K, (F - loads).ravel()[free]

        def res(z):
            with np.errstate(all="ignore"):
                return (internal_force(model, s, fill(z)) - loads).ravel()[free]

        z, info = newton(jac, res, base[free], _RegularisedLU(), tol=tol, max_iterations=40, atol=tol * force_scale)
        return fill(z), info["iterations"]

    steps, iterations = [], 0
    stages = [lambda lam: lam * F_along]
    if np.abs(F_across).max() > 1e-14 * force_scale:
        stages.append(lambda lam: F_along + lam * F_across)
    for stage, loads_of in enumerate(stages):
        lam, step = 0.0, 1.0
        while lam < 1.0:
            if len(steps) >= max_load_steps or step < 1e-6:
                raise EquilibriumError(
                    f"static equilibrium not found (load factor {lam:.3g} reached"
                    f"{' while turning the load' if stage else ''})"
                )
            target = min(1.0, lam + step)
            try:
                X_new, its = solve_at(loads_of(target), X)
            except (NewtonError, RuntimeError, FloatingPointError):
                step *= 0.5
                continue
            X, lam = X_new, target
            steps.append(lam + stage)
            iterations += its
            step *= 2.0
    F_int = internal_force(model, s, X)
    f0 = F_ext[0] - F_int[0]
    f0[[c for c in range(m) if c not in held]] = 0.0  # balanced to round-off: free fields carry nothing
    return X, f0, {"load_steps": steps, "iterations": iterations}
