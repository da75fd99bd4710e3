"""Contract of a one-dimensional continuum that plugs into the space-time solver.

A model is a stored-energy density ``W(x, p)`` per unit reference length, where
``x`` are the ``m`` fields and ``p = d x / d s`` their derivative along the
reference arc length ``s``, plus a kinetic energy density ``T(x, v)`` (by
default ``1/2 v . A v`` with a constant diagonal inertia ``A``) and a
constant body force ``C`` per unit reference length.  Internal forces, momenta
and their tangents come from CasADi automatic differentiation of ``W`` and
``T``, evaluated for all quadrature points or nodes at once
(:class:`~flexible.models.pointwise.PointwiseFunction`), so a new model is a
few lines of energy and nothing else.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.pointwise import PointwiseFunction


class Continuum1D:
    """Base class of 1-D continua ``A x_tt - d/ds(dW/dp) + dW/dx = C``.

    Subclasses set ``n_fields``, ``field_names``, ``inertia``, ``body_force``,
    ``length`` and implement :meth:`energy`.

    Attributes
    ----------
    n_fields : int
        Number of fields ``m`` (the spatial dimension ``d`` for a string).
    inertia : ndarray, shape (m,)
        Diagonal of the inertia matrix ``A`` per unit reference length (the solvers use it only
        with :attr:`constant_inertia`; otherwise the momenta of :meth:`kinetic_energy`).
    body_force : ndarray, shape (m,)
        Body force ``C`` per unit reference length (gravity for a string).
    length : float
        Reference length ``L``.
    space_quadrature : int
        Gauss points per element along ``s``; one is exact when ``W`` does
        not depend on ``x`` (strings), since ``p`` is constant along ``s``
        in a bilinear element.

    Notes
    -----
    With ``n = dW/dp`` and ``m = dW/dx`` the weak form of the momentum
    balance is the thesis's (4.78) with the internal-force term generalised
    to ``int (dw/ds . n + w . m)``; the tangent (4.85) generalises to the
    four Hessian blocks of ``W``.
    """

    n_fields: int = 1
    field_names: tuple = ("x",)
    space_quadrature: int = 1
    #: whether the kinetic energy is ``1/2 v . A v`` with the constant diagonal :attr:`inertia`; a model
    #: whose inertia depends on its configuration (rotations in space) overrides :meth:`kinetic_energy`
    #: and sets it False
    constant_inertia: bool = True

    def energy(self, x, p):
        """Stored energy ``W(x, p)`` per unit reference length.

        Parameters
        ----------
        x, p : casadi.SX, shape (m,)
            Symbols of the fields and of their arc-length derivatives.

        Returns
        -------
        casadi.SX
            The scalar energy [J/m].
        """
        raise NotImplementedError

    def kinetic_energy(self, x, v):
        """Kinetic energy ``T(x, v)`` per unit reference length.

        The default is ``1/2 v . A v`` with the constant diagonal :attr:`inertia`.

        Parameters
        ----------
        x, v : casadi.SX, shape (m,)
            Symbols of the fields and of their rates.

        Returns
        -------
        casadi.SX
            The scalar energy [J/m].
        """
        return 0.5 * ca.dot(ca.DM(np.asarray(self.inertia, float)) * v, v)

    def momentum(self, x, v):
        """Generalised momenta ``dT/dv`` and the force ``dT/dx`` at N points.

        Parameters
        ----------
        x, v : ndarray, shape (N, m)
            Fields and their rates at N points.

        Returns
        -------
        pi, tx : ndarray, shape (N, m)
            ``dT/dv`` (``A v`` for a constant inertia) and ``dT/dx`` (zero for a constant inertia).
        """
        pi, tx = self._kinetic_evaluator("momentum")(x, v)
        return pi[:, :, 0], tx[:, :, 0]

    def momentum_tangent(self, x, v):
        """Momenta, the force ``dT/dx`` and their four derivative blocks at N points.

        Parameters
        ----------
        x, v : ndarray, shape (N, m)
            Fields and their rates at N points.

        Returns
        -------
        pi, tx : ndarray, shape (N, m)
        pi_v, pi_x, tx_v, tx_x : ndarray, shape (N, m, m)
            ``pi_v[k, i, j] = d pi_i / d v_j`` (the mass matrix) at point ``k``, and likewise.
        """
        pi, tx, *blocks = self._kinetic_evaluator("momentum_tangent")(x, v)
        return (pi[:, :, 0], tx[:, :, 0], *blocks)

    def end_kinetic_energy(self, x, v):
        """Kinetic energy of the body attached at ``s = L``, given the fields ``x`` and rates ``v`` there.

        The default is ``1/2 v . diag(end_inertia()) v``: point inertias per field.

        Parameters
        ----------
        x, v : casadi.SX, shape (m,)
            Symbols of the end's fields and of their rates.

        Returns
        -------
        casadi.SX
            The scalar energy [J].
        """
        return 0.5 * ca.dot(ca.DM(np.asarray(self.end_inertia(), float)) * v, v)

    def end_momentum(self, x, v):
        """Momenta ``dT_end/dv`` and the force ``dT_end/dx`` of the end body at N instants.

        Parameters
        ----------
        x, v : ndarray, shape (N, m)
            Fields and rates of ``s = L`` at N instants.

        Returns
        -------
        pi, tx : ndarray, shape (N, m)
        """
        pi, tx = self._kinetic_evaluator("end_momentum")(x, v)
        return pi[:, :, 0], tx[:, :, 0]

    def end_momentum_tangent(self, x, v):
        """The end body's momenta, ``dT_end/dx`` and their derivative blocks at N instants.

        Parameters
        ----------
        x, v : ndarray, shape (N, m)
            Fields and rates of ``s = L`` at N instants.

        Returns
        -------
        pi, tx : ndarray, shape (N, m)
        pi_v, pi_x, tx_v, tx_x : ndarray, shape (N, m, m)
            As :meth:`momentum_tangent`.
        """
        pi, tx, *blocks = self._kinetic_evaluator("end_momentum_tangent")(x, v)
        return (pi[:, :, 0], tx[:, :, 0], *blocks)

    def _kinetic_evaluator(self, which):
        """The pointwise evaluator ``which``: "momentum", "momentum_tangent" or their "end_" twins."""
        if getattr(self, "_kinetic", None) is None:
            self._kinetic = {}
        if which not in self._kinetic:
            end = which.startswith("end_")
            m = self.n_fields
            x = ca.SX.sym("x", m)
            v = ca.SX.sym("v", m)
            T = (self.end_kinetic_energy if end else self.kinetic_energy)(x, v)
            pi, tx = ca.gradient(T, v), ca.gradient(T, x)
            if which.endswith("tangent"):
                outputs = [pi, tx, ca.jacobian(pi, v), ca.jacobian(pi, x), ca.jacobian(tx, v), ca.jacobian(tx, x)]
            else:
                outputs = [pi, tx]
            self._kinetic[which] = PointwiseFunction(which, [x, v], outputs)
        return self._kinetic[which]

    def physical_stress(self, x, n):
        """Contact stresses conjugate to the fields, in the components a user reads (the default: as they are).

        Parameters
        ----------
        x : ndarray, shape (..., m)
            Fields where the stresses act.
        n : ndarray, shape (..., m)
            Stresses conjugate to the fields (``dW/dp``, the actuation of the solver).

        Returns
        -------
        ndarray, shape (..., m)
        """
        return n

    # -- derived, shared machinery -------------------------------------
    def _evaluator(self, which):
        """The pointwise evaluator of ``which`` ("stress" or "tangent"), built at its first use."""
        if getattr(self, "_evaluators", None) is None:
            m = self.n_fields
            x = ca.SX.sym("x", m)
            p = ca.SX.sym("p", m)
            w = self.energy(x, p)
            n = ca.gradient(w, p)
            mx = ca.gradient(w, x)
            self._evaluators = {
                "stress": PointwiseFunction("stress", [x, p], [n, mx]),
                "tangent": PointwiseFunction(
                    "tangent",
                    [x, p],
                    [n, mx, ca.jacobian(n, p), ca.jacobian(n, x), ca.jacobian(mx, p), ca.jacobian(mx, x)],
                ),
            }
        return self._evaluators[which]

    def stress(self, x, p):
        """Generalised stresses ``n = dW/dp`` and ``m = dW/dx``.

        Parameters
        ----------
        x, p : ndarray, shape (N, m)
            Fields and their arc-length derivatives at N points.

        Returns
        -------
        n, mx : ndarray, shape (N, m)
            ``dW/dp`` (the contact force for a string) and ``dW/dx``.
        """
        n, mx = self._evaluator("stress")(x, p)
        return n[:, :, 0], mx[:, :, 0]

    def tangent(self, x, p):
        """Stresses and the four Hessian blocks of ``W`` at N points.

        Parameters
        ----------
        x, p : ndarray, shape (N, m)
            Fields and their arc-length derivatives at N points.

        Returns
        -------
        n, mx : ndarray, shape (N, m)
        n_p, n_x, m_p, m_x : ndarray, shape (N, m, m)
            ``n_p[k, i, j] = d n_i / d p_j`` at point ``k`` (the matrix H of
            (4.5) for a string), and likewise for the other blocks.
        """
        n, mx, *hessian = self._evaluator("tangent")(x, p)
        return (n[:, :, 0], mx[:, :, 0], *hessian)

    def straight_configuration(self, s, anchor, direction=None, resultant=None):
        """Unstretched straight start of the equilibrium iteration.

        The default suits fields that are positions: the line from ``anchor`` along
        ``direction`` (default the ``resultant`` load, else the first axis).

        Parameters
        ----------
        s : ndarray, shape (n + 1,)
            Arc-length nodes [m].
        anchor : ndarray, shape (m,)
            Fields at ``s = 0``.
        direction : array_like, shape (m,), optional
            Direction of the line.
        resultant : array_like, shape (m,), optional
            Total load on the continuum, the direction when none is given.

        Returns
        -------
        X : ndarray, shape (n + 1, m)
            Nodal fields.
        direction : ndarray, shape (m,) or None
            Unit vector along which the loads are applied first (see
            :func:`flexible.semidiscrete.static_equilibrium`), or None if the model has
            stiffness across its line.
        """
        m = self.n_fields
        if direction is None:
            total = np.zeros(m) if resultant is None else np.asarray(resultant, float)
            direction = total if np.linalg.norm(total) > 0 else np.eye(m)[0]
        e = np.asarray(direction, float)
        e = e / np.linalg.norm(e)
        return anchor[None, :] + s[:, None] * e[None, :], e

    def carried(self, X0, pose, rate):
        """The configuration ``X0`` moved rigidly with its end ``s = L``.

        Fields that are positions translate with the end.

        Parameters
        ----------
        X0 : ndarray, shape (n_s + 1, m)
            Nodal fields at the start.
        pose, rate : ndarray, shape (n_t + 1, m)
            Fields of the end ``s = L`` at the time nodes and their rates.

        Returns
        -------
        X, V : ndarray, shape (n_s + 1, n_t + 1, m)
            Nodal fields and rates at every time node.
        """
        X = X0[:, None, :] + (pose - pose[0])[None, :, :]
        V = np.repeat(rate[None, :, :], len(X0), axis=0)
        return X, V

    def uses_fields(self):
        """True if the energy depends on ``x`` itself (not only on ``p``)."""
        x = ca.SX.sym("x", self.n_fields)
        p = ca.SX.sym("p", self.n_fields)
        return bool(ca.depends_on(self.energy(x, p), x))

    def wave_speeds(self, x, p):
        """Characteristic speeds ``ds/dt`` (material) at N points, ascending.

        They are the square roots of the generalised eigenvalues of the
        tangent ``dn/dp`` relative to the inertia ``A`` (thesis (4.21):
        eigenvalues of ``D^{-1} E``).  Negative eigenvalues (loss of
        hyperbolicity) give ``nan`` speeds; use :meth:`squared_wave_speeds`
        to see their sign.

        Parameters
        ----------
        x, p : ndarray, shape (N, m)
            Fields and their arc-length derivatives at N points.

        Returns
        -------
        ndarray, shape (N, m)
            Material speeds ``ds/dt`` [m/s], ascending along the last axis.
        """
        c2 = self.squared_wave_speeds(x, p)
        with np.errstate(invalid="ignore"):
            return np.where(c2 >= 0, np.sqrt(np.abs(c2)), np.nan)

    def squared_wave_speeds(self, x, p):
        """Eigenvalues of ``A^{-1/2} (dn/dp) A^{-1/2}`` at N points, ascending.

        With a configuration-dependent inertia ``A`` is the mass matrix ``d pi / d v`` of the state
        ``x`` at rest (the generalised eigenvalues of ``dn/dp`` relative to it, through its Cholesky
        factor); the speeds are those of the waves linearised about ``(x, p)``.

        Parameters
        ----------
        x, p : ndarray, shape (N, m)
            Fields and their arc-length derivatives at N points.

        Returns
        -------
        ndarray, shape (N, m)
            Squared wave speeds; a negative one means the state is not hyperbolic.
        """
        n_p = self.tangent(x, p)[2]
        sym = 0.5 * (n_p + n_p.transpose(0, 2, 1))
        if not self.constant_inertia:
            x = np.asarray(x, float).reshape(-1, self.n_fields)
            mass = self.momentum_tangent(x, np.zeros_like(x))[2]
            L = np.linalg.cholesky(0.5 * (mass + mass.transpose(0, 2, 1)))
            half = np.linalg.solve(L, sym)  # L^-1 S, then (L^-1 (L^-1 S)^T) = L^-1 S L^-T
            return np.linalg.eigvalsh(np.linalg.solve(L, half.transpose(0, 2, 1)))
        scale = 1.0 / np.sqrt(np.asarray(self.inertia, float))
        sym = sym * scale[None, :, None] * scale[None, None, :]
        return np.linalg.eigvalsh(sym)


class EndCondition:
    """Boundary condition at the servo-constrained end ``s = L``.

    Parameters
    ----------
    kind : {"free", "mass", "force"}
        ``"free"``: ``n(L, t) = 0``.  ``"mass"``: a point mass, thesis
        (2.13): ``n(L, t) = M (g - x_tt(L, t))``.  ``"force"``: a prescribed
        contact force ``n(L, t) = eta(t)`` (Rem. 2.3).
    mass : float
        The point mass ``M`` (only for ``kind="mass"``).
    force : callable, optional
        ``force(times) -> (N, m)`` array; for ``kind="force"``.  Any object
        with a ``position`` method (a :class:`ffcontrol.trajectories.Trajectory`)
        is accepted as well.
    """

    def __init__(self, kind="free", mass=0.0, force=None):
        if kind not in ("free", "mass", "force"):
            raise ValueError(f"end condition kind must be free, mass or force (got {kind!r})")
        if kind == "mass" and not (np.isfinite(mass) and mass > 0):
            raise ValueError(f"end mass must be a positive number (got {mass!r})")
        if kind == "force" and force is None:
            raise ValueError("end condition 'force' needs a force function")
        self.kind = kind
        self.mass = float(mass) if kind == "mass" else 0.0
        self._force = force

    def force_expression(self, t, m):
        """The prescribed force ``eta`` as a CasADi expression of the symbol ``t``.

        Parameters
        ----------
        t : casadi.SX
            The time symbol.
        m : int
            Fields per node.

        Returns
        -------
        casadi.SX (m,) or None
            Zero without a force; None when the force is a plain function of time, not a trajectory.
        """
        import casadi as ca

        if self._force is None:
            return ca.SX.zeros(m)
        if not hasattr(self._force, "expr"):
            return None
        return ca.substitute(self._force.expr, self._force.t, t)

    def force(self, times, m):
        """Prescribed force ``eta(t)`` at the given times (zero without a force function).

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].
        m : int
            Fields per node.

        Returns
        -------
        ndarray, shape (N, m)
            Force on the end [N].

        Raises
        ------
        ValueError
            The prescribed force is not finite.
        """
        times = np.atleast_1d(np.asarray(times, float))
        if self._force is None:
            return np.zeros((len(times), m))
        f = self._force.position if hasattr(self._force, "position") else self._force
        out = np.asarray(f(times), float).reshape(len(times), m)
        if not np.all(np.isfinite(out)):
            raise ValueError("prescribed end force is not finite")
        return out
