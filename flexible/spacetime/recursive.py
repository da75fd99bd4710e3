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

from flexible.banded import BandLU
from flexible.semidiscrete import internal_force as semidiscrete_force
from flexible.spacetime.elements import difference_bands, element_weights, lapack_bands, mass_bands
from flexible.spacetime.newton import NewtonError
from flexible.spacetime.compiled_slab import compiled_slab
from flexible.spacetime.slab_kernel import slab_kernel


def _time_stencils(mesh):
    """Coefficients of ``C_t`` and ``M_t`` per test row ``j = 1..n_t`` and column offset ``-1, 0, +1``."""
    C = difference_bands(mesh.n_t)[1:]
    M = mass_bands(mesh.h_t, mesh.n_t)[1:]
    C[0, 0] = M[0, 0] = 0.0  # the column t_0 is the known initial line
    return C, M


def _failure(status, slab, s, iterations, residual, limit):
    """The message of a compiled slab's Newton failure, worded as the Python loop words it."""
    if status == 1:
        return (
            f"Newton did not converge in slab {slab} (line s = {s:.4g}): "
            f"residual {residual:.3e} after {iterations} iterations (limit {limit:.1e})"
        )
    if status == 2:
        return f"slab {slab}: Newton step {iterations} is not finite (the slab matrix is singular)"
    return f"slab {slab}: Newton step {iterations} found no decrease of the residual ({residual:.3e})"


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
        self.kernel = slab_kernel(self.model, system.nq_s, system.nq_t)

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
        lu = BandLU(self._band(blocks), self.kl, self.ku)
        if lu.singular:
            raise NewtonError("the slab matrix is singular (a zero pivot in its LU factors)")
        return lu.solve(rhs)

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
        """Equations of the slab that finds line ``i``: momentum of line ``i + 1``, kinematics of line ``i``.

        ``fixed`` holds what does not depend on line ``i`` (:meth:`_fixed_terms`).  The internal force
        of the element row on line ``i`` is kept in ``self.lower``: the next slab's known force.
        """
        mesh, m = self.mesh, self.m
        rows, blocks, self.lower = self.kernel(X[i], V[i], X[i + 1], mesh.h_s, mesh.h_t, self.S[i + 1][0], with_tangent)
        rows[:, :m] += fixed
        return rows.ravel(), blocks

    def _fixed_terms(self, i, X, V, above_force):
        """What the lines above line ``i`` (known while slab ``i`` is solved) add to the momentum of line ``i + 1``.

        The body force, the internal force of the element row above (``above_force``, None for the
        last line), and the inertia of the lines ``i + 1`` and ``i + 2`` and of the end body.
        """
        mesh, sysm, ns = self.mesh, self.system, self.mesh.n_s
        up = i + 1
        fixed = -sysm.f_ext[up]
        if above_force is not None:
            fixed = fixed + above_force
        if not sysm.constant_inertia:
            return fixed + self._known_inertia(i, X, V)
        _, on, above = self.S[up]
        known = on * V[up] + (above * V[up + 1] if up < ns else 0.0)
        fixed = fixed + self.model.inertia * mesh.time_derivative(known)
        if up == ns:
            fixed = fixed + sysm.end_inertia * mesh.time_derivative(V[ns])
        return fixed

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

    def _force_guess(self, i, X, V, above=None):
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
            acc = _rate(V[i + 1], mesh.h_t)
            inertia = model.inertia * acc
        else:  # d/dt (dT/dv) - dT/dx, per unit length along the line and of the end body

            def rate(pi, tx):
                return _rate(pi, mesh.h_t) - tx

            inertia = rate(*model.momentum(X[i + 1], V[i + 1]))
        if i == ns - 1:
            if self.system.constant_inertia:
                end_inertia = self.system.end_inertia * acc
            else:
                end_inertia = rate(*model.end_momentum(X[ns], V[ns]))
            n_line = model.end_load(mesh.t) - end_inertia
        else:
            n_line = contact_forces(self.system, X, V, lines=[i + 1], lower_force=above)[:, 0]
        # the force at the element's middle: half the element's weight and inertia more
        n_mid = n_line + 0.5 * mesh.h_s * (model.body_force - inertia)
        p = slope(n_mid)
        if not np.all(np.isfinite(p[1:])):
            return False
        X[i, 1:] = X[i + 1, 1:] - mesh.h_s * p[1:]
        V[i, 1:] = _rate(X[i], mesh.h_t)[1:]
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
        above = None
        for i in range(ns - 1, -1, -1):
            if extrapolate and not self._force_guess(i, X, V, above) and i <= ns - 2:
                X[i, 1:] = 2 * X[i + 1, 1:] - X[i + 2, 1:]
                V[i, 1:] = 2 * V[i + 1, 1:] - V[i + 2, 1:]
            # what the lines already found contribute to the momentum balance of line i + 1
            fixed = self._fixed_terms(i, X, V, None if i == ns - 1 else above)
            compiled = compiled_slab(self.kernel)
            if compiled.ready:  # the whole Newton iteration of the slab in one compiled call
                par = np.array([mesh.h_s, mesh.h_t, self.S[i + 1][0]])
                status, it, r, self.lower = compiled.solve(X[i], V[i], X[i + 1], fixed, par, limit, max_iterations)
                if status:
                    raise NewtonError(_failure(status, ns - i, mesh.s[i], it, r, limit))
            else:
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
            above = self.lower  # the force of this slab's element row on line i, at its solution
        F = contact_forces(sysm, X, V, lines=[0], lower_force=above)[:, 0]
        return F, {
            "iterations": iterations,
            "residual_abs": worst,
            "slab_unknowns": self.n,
            "slabs": ns + 1,
            "time_s": time.perf_counter() - t0,
        }


def _rate(y, h):
    """Time derivative of nodal values along axis 0 by second-order differences (one-sided at the ends)."""
    out = np.empty_like(y)
    out[1:-1] = (y[2:] - y[:-2]) / (2 * h)
    out[0] = (-1.5 * y[0] + 2 * y[1] - 0.5 * y[2]) / h
    out[-1] = (1.5 * y[-1] - 2 * y[-2] + 0.5 * y[-3]) / h
    return out


@functools.lru_cache(maxsize=16)
def _time_mass_lu(h_t, nt):
    """LU factors of ``M_t`` (rows and columns ``t_1 .. t_n``), and its coefficient of the column ``t_0``."""
    M_t = mass_bands(h_t, nt)[1:]
    ab = np.vstack([np.zeros((1, nt)), lapack_bands(M_t)])  # gbtrf storage: one row for the fill-in
    return BandLU(ab, 1, 1), M_t[0, 0]


class _ContactTerms:
    """What the contact forces of a system share for every line and every slab: the body force's
    share of a node, the time mass's LU, and the static balance of each element on the initial line."""

    def __init__(self, system):
        mesh, model = system.mesh, system.model
        share = element_weights(mesh.h_s)[0]  # int N_a ds of one node of an element
        self.share_body = share * model.body_force
        self.own_body = self.share_body[None, :] * mesh.time_weights()[:, None]
        self.lu, self.first = _time_mass_lu(mesh.h_t, mesh.n_t)
        self._x0 = None

    @classmethod
    def of(cls, system):
        """The terms of ``system``, made at its first contact force."""
        terms = system.__dict__.get("_contact_terms")
        if terms is None:
            terms = system.__dict__["_contact_terms"] = cls(system)
        return terms

    def static_balance(self, system, x0):
        """``share * b - F_static`` at both nodes of each element on the initial line, shape (n_s, 2, m).

        The initial line is the same for every slab of a stepping, so it is computed once per line ``x0``.
        """
        if self._x0 is None or not np.array_equal(self._x0, x0):
            forces = semidiscrete_force(system.model, system.mesh.s, x0, per_element=True)
            self._balance = self.share_body - forces
            self._x0 = np.array(x0)
        return self._balance


def contact_forces(system, X, V, lines=None, lower_force=None):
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
    lower_force : ndarray, shape (n_t, m), optional
        For a single line ``i < n_s``: the internal force of the element row above it on that line
        at ``t_1 .. t_n``, if the caller has it (the space stepping does); else it is integrated here.

    Returns
    -------
    ndarray, shape (n_t + 1, len(lines), m)
        Thesis sign: the force that the part ``s' > s_i`` exerts on the part
        ``s' < s_i``.
    """
    mesh, model = system.mesh, system.model
    hs, ns, m = mesh.h_s, mesh.n_s, model.n_fields
    lines = np.arange(ns + 1) if lines is None else np.asarray(lines)
    k = _ContactTerms.of(system)
    # every line at once: line i < n_s by the element row above it (its lower node), line n_s by the
    # last row (its upper node)
    lower = lines < ns
    e = np.where(lower, lines, ns - 1)
    if lower_force is not None and len(lines) == 1 and lower[0]:
        row = lower_force[None]
    else:
        on_lower, on_upper = system.row_forces(X, e)
        row = np.where(lower[:, None, None], on_lower, on_upper)[:, 1:]
    # the consistent space mass of the row, at its lower node (2, 1) h/6 or its upper node (1, 2) h/6
    a = np.where(lower, 2.0, 1.0)[:, None, None] * hs / 6
    b = np.where(lower, 1.0, 2.0)[:, None, None] * hs / 6
    if model.constant_inertia:
        inertia = model.inertia * mesh.time_derivative(a * V[e] + b * V[e + 1])
    else:  # the nodal momenta of SpaceTimeSystem.inertia_terms
        pi, tx = (q.reshape(X.shape) for q in model.momentum(X.reshape(-1, m), V.reshape(-1, m)))
        inertia = mesh.time_derivative(a * pi[e] + b * pi[e + 1]) - mesh.time_mass(a * tx[e] + b * tx[e + 1])
    sign = np.where(lower, -1.0, 1.0)[:, None, None]
    rhs = (sign * (inertia + row - k.own_body)).transpose(1, 0, 2)  # (n_t, k, m)
    f0 = -sign[:, 0] * k.static_balance(system, X[:, 0])[e, np.where(lower, 0, 1)]
    f0[lines == 0] = system.f0
    rhs[0] -= k.first * f0  # the column t_0 of M_t holds the known f0
    f = k.lu.solve(rhs.reshape(mesh.n_t, -1))
    f = f.reshape(rhs.shape)
    return np.concatenate([f0[None], f], axis=0)
