"""Recursive space stepping over time-space slabs (thesis (4.86)-(4.88), Tab. 4.1, Rem. 4.19-4.20).

The simultaneous solver applies Newton's method to all unknowns at once (and
solves each linear system by block forward substitution,
:class:`~flexible.spacetime.march.BlockForwardSubstitution`).  The recursive
solver, :class:`SpaceStepping`, instead steps in space from the servo end
``s = L`` to the actuated end: slab by slab it solves the *nonlinear*
equations that determine the next space line, with a small Newton iteration
of its own, given the lines already found.

In the block ordering of :mod:`flexible.spacetime.assembly` this is exact:
the equations of block ``b`` (the momentum balance of line ``i + 1`` and the
kinematics of line ``i = n_s - b``) involve the unknowns of blocks ``<= b``
only, so solving them block after block reaches the very solution of the
simultaneous problem (to the Newton tolerance).  The momentum equation of
line ``i + 1`` is the weak form (4.86)_2 of the two slabs next to it, with
the slab contact forces ``f_n`` of (4.86)-(4.87) eliminated between them.

Per slab the unknowns are the positions and velocities of one line at the
time nodes ``t_1 .. t_n``: ``2 n_t m`` unknowns whose matrix couples
neighbouring time nodes only.  It is assembled straight into LAPACK band
storage (time node by time node, positions and velocities interleaved) and
solved by banded LU, so one slab costs O(n_t) and the whole stepping
O(n_s n_t); no matrix of the size of the space-time system is ever formed.

After the stepping the slab contact forces ``f_i(t) = n(s_i, t)`` (Rem. 4.19,
Fig. 4.42 of the thesis) follow from each slab's balance at its lower line;
for ``i = 0`` that is the actuation ``f(t) = n(0, t)``.
"""

from __future__ import annotations

import functools
import time

import numpy as np
from scipy.linalg import solve_banded
from scipy.linalg.lapack import dgbsv

from flexible.semidiscrete import internal_force as semidiscrete_force
from flexible.spacetime.elements import apply_mass, difference_bands, element_weights, lapack_bands, mass_bands
from flexible.spacetime.newton import NewtonError


def _time_stencils(mesh):
    """Coefficients of ``C_t`` and ``M_t`` per test row ``j = 1..n_t`` and column offset ``-1, 0, +1``."""
    C = difference_bands(mesh.n_t)[1:]
    M = mass_bands(mesh.h_t, mesh.n_t)[1:]
    C[0, 0] = M[0, 0] = 0.0  # the column t_0 is the known initial line
    return C, M


@functools.lru_cache(maxsize=16)
def _band_layout(nt, m):
    """Where each entry of the slab blocks goes in band storage: the same for every slab, step and plan."""
    m2 = 2 * m
    kl = ku = 4 * m - 1
    n = 2 * nt * m
    shape = (nt, 3, m2, m2)
    j = np.arange(nt)[:, None, None, None]
    k = np.arange(3)[None, :, None, None]
    r = np.arange(m2)[None, None, :, None]
    c = np.arange(m2)[None, None, None, :]
    row = np.broadcast_to(j * m2 + r, shape)
    col = np.broadcast_to((j + k - 1) * m2 + c, shape)
    ok = (col >= 0) & (col < n)
    source = np.flatnonzero(ok)
    target = (kl + ku + row[ok] - col[ok]) * n + col[ok]
    source.flags.writeable = target.flags.writeable = False  # shared by every caller
    return source, target, (2 * kl + ku + 1, n)


class SpaceStepping:
    """Nonlinear space stepping: the recursive solver of one :class:`~flexible.spacetime.assembly.SpaceTimeSystem`.

    A Newton iteration per slab, from ``s = L`` to ``s = 0``
    (``solver.method = "stfem-recursive"``).

    Parameters
    ----------
    system : SpaceTimeSystem
        With every field prescribed at ``s = L`` and actuated at ``s = 0``.
    """

    def __init__(self, system):
        if not system.complete:
            raise ValueError("the recursive solver needs every field prescribed at s = L and actuated at s = 0")
        self.system = system
        self.mesh, self.model, self.m = system.mesh, system.model, system.m
        self.C, self.M = _time_stencils(self.mesh)
        self.S = mass_bands(self.mesh.h_s, self.mesh.n_s)  # space mass, rows = lines 0..n_s
        self.n = 2 * self.mesh.n_t * self.m
        self.kl = self.ku = 4 * self.m - 1

    @property
    def slab_size(self):
        """Unknowns (and size of the iteration matrix) of one slab."""
        return self.n

    # -- banded slab matrix ------------------------------------------------
    def _band(self, blocks):
        """LAPACK ``gbsv`` storage of a slab matrix from per-time-node blocks.

        ``blocks`` has shape (n_t, 3, 2m, 2m): row time node ``j``, column
        time node ``j - 1 + k``, then local (equation, unknown) indices with
        positions before velocities.
        """
        source, target, shape = _band_layout(self.mesh.n_t, self.m)
        ab = np.zeros(shape)
        ab.reshape(-1)[target] = blocks.reshape(-1)[source]
        return ab

    def _kinematics_blocks(self, blocks):
        """Rows of ``C_t Q_i - M_t V_i`` (the second half of every slab's equations)."""
        m = self.m
        eye = np.eye(m)
        blocks[:, :, m:, :m] = self.C[:, :, None, None] * eye
        blocks[:, :, m:, m:] = -self.M[:, :, None, None] * eye

    def _solve(self, blocks, rhs):
        ab = self._band(blocks)
        _, _, y, info = dgbsv(self.kl, self.ku, ab, rhs, overwrite_ab=1, overwrite_b=0)
        if info != 0:
            raise NewtonError(f"the slab matrix is singular (LAPACK gbsv info {info})")
        return y

    # -- residuals of one slab -----------------------------------------------
    def _pack(self, Q, V):
        """Slab vector from line arrays (n_t + 1, m) at t_1..t_n: node by node, positions first."""
        return np.concatenate([Q[1:], V[1:]], axis=1).ravel()

    def _unpack(self, y, Q, V):
        yy = y.reshape(self.mesh.n_t, 2, self.m)
        Q[1:], V[1:] = yy[:, 0], yy[:, 1]

    def _servo_residual(self, X, V):
        mesh, sysm = self.mesh, self.system
        servo = mesh.time_mass(X[-1]) - sysm.gamma_load
        kin = mesh.time_derivative(X[-1]) - mesh.time_mass(V[-1])
        return np.concatenate([servo, kin], axis=1).ravel()

    def _line_residual(self, i, X, V, fixed, with_tangent):
        """Equations of the slab that finds line ``i``: momentum of line ``i + 1``, kinematics of line ``i``."""
        mesh, sysm, m = self.mesh, self.system, self.m
        ns = mesh.n_s
        out = sysm.internal_force(X[i : i + 2], with_tangent=with_tangent)
        F2, Ke = out if with_tangent else (out, None)
        up = i + 1
        below, on, above = self.S[up]  # row up of the space mass M_s
        if sysm.constant_inertia:
            smass = below * V[i] + on * V[up] + (above * V[up + 1] if up < ns else 0.0)
            mom = self.model.inertia * mesh.time_derivative(smass) + F2[1, 1:] + fixed
            if up == ns:
                mom += sysm.end_inertia * mesh.time_derivative(V[ns])
        else:  # the lines above are in fixed (_known_inertia); line i's own momenta are unknown
            nodal = (self.model.momentum_tangent if with_tangent else self.model.momentum)(X[i], V[i])
            mom = below * (mesh.time_derivative(nodal[0]) - mesh.time_mass(nodal[1])) + F2[1, 1:] + fixed
        kin = mesh.time_derivative(X[i]) - mesh.time_mass(V[i])
        R = np.concatenate([mom, kin], axis=1).ravel()
        if not with_tangent:
            return R, None
        nt = mesh.n_t
        # d mom_{i+1} / d Q_i from the element row between lines i and i + 1: its upper corners
        # (1: t_k, 3: t_{k+1}) against its lower ones (0: t_k, 2: t_{k+1})
        K = np.zeros((nt + 1, 3, m, m))
        for a, ja in ((1, 0), (3, 1)):
            for b, jb in ((0, 0), (2, 1)):
                K[ja : ja + nt, jb - ja + 1] += Ke[:, a, b]
        blocks = np.zeros((nt, 3, 2 * m, 2 * m))
        blocks[:, :, :m, :m] = K[1:]
        blocks[:, 0, :m, :m] *= (np.arange(1, nt + 1) > 1)[:, None, None]  # t_0 is known
        if sysm.constant_inertia:
            blocks[:, :, :m, m:] = (below * self.C)[:, :, None, None] * np.diag(self.model.inertia)
        else:
            pi_v, pi_x, tx_v, tx_x = (self._by_column(d) for d in nodal[2:])
            C, M = (below * self.C)[:, :, None, None], (below * self.M)[:, :, None, None]
            blocks[:, :, :m, :m] += C * pi_x - M * tx_x
            blocks[:, :, :m, m:] = C * pi_v - M * tx_v
        self._kinematics_blocks(blocks)
        return R, blocks

    def _by_column(self, D):
        """Nodal blocks ``D`` (n_t + 1, m, m) of one line at the column time node of every slab block.

        Block ``(j, k)`` of :meth:`_band` is row ``t_{j+1}`` against ``t_{j+k}``; ``t_{n+1}`` lies
        outside (zero, where ``C_t`` and ``M_t`` vanish too), ``t_0`` is the known line (the stencils
        have zeros there).
        """
        nt = self.mesh.n_t
        pad = np.concatenate([D, np.zeros((1,) + D.shape[1:])])
        return pad[np.arange(nt)[:, None] + np.arange(3)[None, :]]

    def _known_inertia(self, i, X, V):
        """What the lines ``i + 1`` and ``i + 2`` (and the end body) add to the inertia of line ``i + 1``.

        A configuration-dependent inertia only (:meth:`SpaceTimeSystem.inertia_terms`): those lines
        are known while slab ``i`` is solved, so their momenta are evaluated once per slab.
        """
        mesh, model, ns = self.mesh, self.model, self.mesh.n_s
        up = i + 1
        _, on, above = self.S[up]
        pi, tx = model.momentum(X[up], V[up])
        pi, tx = on * pi, on * tx
        if up < ns:
            pi_a, tx_a = model.momentum(X[up + 1], V[up + 1])
            pi, tx = pi + above * pi_a, tx + above * tx_a
        out = mesh.time_derivative(pi) - mesh.time_mass(tx)
        if up == ns:
            pi_e, tx_e = model.end_momentum(X[ns], V[ns])
            out += mesh.time_derivative(pi_e) - mesh.time_mass(tx_e)
        return out

    def _force_guess(self, i, X, V):
        """Start slab ``i`` from the contact force at line ``i + 1``, through the inverse law.

        The lines found so far give the contact force at line ``i + 1`` (the
        end condition for the first slab: end load minus end inertia times the
        acceleration of the servo line; else the slab balance of
        :func:`contact_forces`), and a model that can invert its law
        (``slope_for_force``) turns it into the slope of the element below,
        hence a guess of line ``i``.  For stiff strings, where a small error of
        position is a large error of force, a linear extrapolation of the
        positions is too poor a start for Newton.

        Returns
        -------
        bool
            Whether a guess was set (not for models without the inverse law, or
            where the force vanishes, as at a free end).
        """
        slope = getattr(self.model, "slope_for_force", None)
        if slope is None:
            return False
        mesh, ns, model = self.mesh, self.mesh.n_s, self.model
        if self.system.constant_inertia:
            acc = np.gradient(V[i + 1], mesh.t, axis=0, edge_order=2)
            inertia = model.inertia * acc
        else:  # d/dt (dT/dv) - dT/dx, per unit length along the line and of the end body

            def rate(pi, tx):
                return np.gradient(pi, mesh.t, axis=0, edge_order=2) - tx

            inertia = rate(*model.momentum(X[i + 1], V[i + 1]))
        if i == ns - 1:
            if self.system.constant_inertia:
                end_inertia = self.system.end_inertia * acc
            else:
                end_inertia = rate(*model.end_momentum(X[ns], V[ns]))
            n_line = model.end_load(mesh.t) - end_inertia
        else:
            n_line = contact_forces(self.system, X, V, lines=[i + 1])[:, 0]
        # the force at the element's middle: half the element's weight and inertia more
        n_mid = n_line + 0.5 * mesh.h_s * (model.body_force - inertia)
        p = slope(n_mid)
        if not np.all(np.isfinite(p[1:])):
            return False
        X[i, 1:] = X[i + 1, 1:] - mesh.h_s * p[1:]
        V[i, 1:] = np.gradient(X[i], mesh.t, axis=0, edge_order=2)[1:]
        return True

    # -- the stepping ----------------------------------------------------------
    def solve(self, X, V, tol=1e-10, scale=1.0, atol=0.0, max_iterations=25, extrapolate=True):
        """Step from ``s = L`` to ``s = 0``, one slab after the other.

        Parameters
        ----------
        X, V : ndarray, shape (n_s + 1, n_t + 1, m)
            Starting guess of every line (the initial line ``t_0`` is kept);
            overwritten with the solution.
        tol, scale, atol : float
            A slab has converged when ``||R_slab||_inf <= max(tol * scale, atol)``;
            ``scale`` is the residual of the simultaneous problem at the
            resting start, so both solvers stop at the same level.
        max_iterations : int
            Newton iterations per slab.
        extrapolate : bool
            Start each slab from the linear extrapolation of the two lines
            before it instead of the guess in ``X``.

        Returns
        -------
        F : ndarray, shape (n_t + 1, m)
            Actuation ``f(t) = n(0, t)`` (thesis sign).
        info : dict
            ``iterations`` (per slab, from ``s = L``), ``residual_abs`` (max
            over slabs), ``slab_unknowns``, ``slabs``, ``time_s``.
        """
        t0 = time.perf_counter()
        mesh, sysm, m = self.mesh, self.system, self.m
        ns, nt = mesh.n_s, mesh.n_t
        limit = max(tol * scale, atol)
        iterations = []
        worst = 0.0
        # line s = L: the servo constraint and the kinematics are linear in it
        blocks = np.zeros((nt, 3, 2 * m, 2 * m))
        blocks[:, :, :m, :m] = self.M[:, :, None, None] * np.eye(m)
        self._kinematics_blocks(blocks)
        R = self._servo_residual(X, V)
        self._unpack(self._pack(X[ns], V[ns]) - self._solve(blocks, R), X[ns], V[ns])
        worst = max(worst, float(np.max(np.abs(self._servo_residual(X, V)))))
        iterations.append(1)
        body = sysm.f_ext
        for i in range(ns - 1, -1, -1):
            if extrapolate and not self._force_guess(i, X, V) and i <= ns - 2:
                X[i, 1:] = 2 * X[i + 1, 1:] - X[i + 2, 1:]
                V[i, 1:] = 2 * V[i + 1, 1:] - V[i + 2, 1:]
            # what the lines already found contribute to the momentum balance of line i + 1
            fixed = -body[i + 1]
            if i + 2 <= ns:
                fixed = fixed + sysm.internal_force(X[i + 1 : i + 3])[0, 1:]
            if not sysm.constant_inertia:
                fixed = fixed + self._known_inertia(i, X, V)
            R, blocks = self._line_residual(i, X, V, fixed, True)
            r = float(np.max(np.abs(R)))
            it = 0
            while r > limit:
                if it >= max_iterations:
                    raise NewtonError(
                        f"Newton did not converge in slab {ns - i} (line s = {mesh.s[i]:.4g}): "
                        f"residual {r:.3e} after {it} iterations (limit {limit:.1e})"
                    )
                it += 1
                y = self._pack(X[i], V[i])
                dy = self._solve(blocks, R)
                if not np.all(np.isfinite(dy)):
                    raise NewtonError(f"slab {ns - i}: Newton step {it} is not finite")
                step, r_old = 1.0, r
                for _ in range(9):  # backtracking, as in the simultaneous Newton
                    self._unpack(y - step * dy, X[i], V[i])
                    R_try, _ = self._line_residual(i, X, V, fixed, False)
                    r = float(np.max(np.abs(R_try)))
                    if np.isfinite(r) and (r < r_old or r <= limit):
                        break
                    step *= 0.5
                else:
                    raise NewtonError(
                        f"slab {ns - i}: Newton step {it} found no decrease of the residual ({r_old:.3e})"
                    )
                if r > limit:
                    R, blocks = self._line_residual(i, X, V, fixed, True)
            iterations.append(it)
            worst = max(worst, r)
        F = contact_forces(sysm, X, V, lines=[0])[:, 0]
        return F, {
            "iterations": iterations,
            "residual_abs": worst,
            "slab_unknowns": self.n,
            "slabs": ns + 1,
            "time_s": time.perf_counter() - t0,
        }


def _static_element_forces(system, x0):
    """Each element's static internal forces at its two nodes on the initial line, shape (n_s, 2, m).

    The initial line is the same for every slab of a stepping, so they are computed once per system.
    """
    cached = getattr(system, "_static_forces", None)
    if cached is not None and np.array_equal(cached[0], x0):
        return cached[1]
    forces = semidiscrete_force(system.model, system.mesh.s, x0, per_element=True)
    system._static_forces = (np.array(x0), forces)
    return forces


def contact_forces(system, X, V, lines=None):
    """Contact forces ``f_i(t) = n(s_i, t)`` along the slab boundaries (Rem. 4.19, Fig. 4.42).

    The slab between lines ``i`` and ``i + 1`` balances, at its lower line,
    its inertia, its share of the body force, its internal force and the
    contact force ``f_i`` of the part below it ((4.86)_2 tested at
    ``Gamma_i``); the last line ``n_s`` uses the last slab's balance at its
    upper line, where the end condition acts.  At ``t_0`` the static balance
    of the semi-discrete equilibrium gives the value.  For ``i = 0`` this is
    the actuation ``f(t) = n(0, t)``.

    Parameters
    ----------
    system : SpaceTimeSystem
    X, V : ndarray, shape (n_s + 1, n_t + 1, m)
        A solution (from either solver).
    lines : sequence of int, optional
        Lines ``0 .. n_s`` to evaluate (default all).

    Returns
    -------
    ndarray, shape (n_t + 1, len(lines), m)
        Thesis sign: the force that the part ``s' > s_i`` exerts on the part
        ``s' < s_i``.
    """
    mesh, model = system.mesh, system.model
    hs, nt, ns = mesh.h_s, mesh.n_t, mesh.n_s
    lines = np.arange(ns + 1) if lines is None else np.asarray(lines)
    share = element_weights(hs)[0]  # int N_a ds of one node of an element
    own_body = share * model.body_force[None, :] * mesh.time_weights()[:, None]
    rhs, f0 = [], []
    for i in lines:  # one element row each: O(n_t)
        lower = i < ns
        e = i if lower else ns - 1
        node = 0 if lower else 1
        row = system.internal_force(X[e : e + 2])[node, 1:]
        if model.constant_inertia:
            inertia = model.inertia * mesh.time_derivative(apply_mass(V[e : e + 2], hs)[node])
        else:  # the nodal momenta of SpaceTimeSystem.inertia_terms
            m = model.n_fields
            pi, tx = (
                a.reshape(2, nt + 1, m)
                for a in model.momentum(X[e : e + 2].reshape(-1, m), V[e : e + 2].reshape(-1, m))
            )
            inertia = mesh.time_derivative(apply_mass(pi, hs)[node]) - mesh.time_mass(apply_mass(tx, hs)[node])
        static = _static_element_forces(system, X[:, 0])[e, node]
        if lower:
            rhs.append(-(inertia + row - own_body))
            f0.append(system.f0 if i == 0 else share * model.body_force - static)
        else:
            rhs.append(inertia + row - own_body)
            f0.append(static - share * model.body_force)
    rhs, f0 = np.stack(rhs, axis=1), np.stack(f0)  # (n_t, k, m), (k, m)
    M_t = mass_bands(mesh.h_t, nt)[1:]  # rows t_1 .. t_n; the column t_0 holds the known f0
    rhs[0] -= M_t[0, 0] * f0
    f = solve_banded((1, 1), lapack_bands(M_t), rhs.reshape(nt, -1)).reshape(rhs.shape)
    return np.concatenate([f0[None], f], axis=0)
