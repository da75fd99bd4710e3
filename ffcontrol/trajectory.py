"""The trajectory of a point as a CasADi expression of time, sampled with exact derivatives.

A trajectory gamma(t) is a CasADi ``SX`` expression of a scalar symbol
``t``.  Velocity and acceleration come from automatic differentiation, so
they are exact rather than finite differences of samples; sampling is
vectorised with ``casadi.Function.map``.
"""

import casadi as ca
import numpy as np


def _column(expr):
    if isinstance(expr, (list, tuple)):
        expr = ca.vertcat(*[ca.SX(e) for e in expr])
    elif not isinstance(expr, ca.SX):
        expr = ca.SX(ca.DM(np.atleast_1d(np.asarray(expr, dtype=float))))
    if expr.size1() == 1 and expr.size2() != 1:
        expr = expr.T
    if expr.size2() != 1 or expr.numel() == 0:
        raise ValueError(f"trajectory must be a vector, got {expr.shape}")
    return expr


class Trajectory:
    """Trajectory of a point given as a CasADi expression of time.

    Parameters
    ----------
    expr : casadi.SX or list of casadi.SX
        Position as a column (dim, 1); a row, a list of scalars or a scalar
        (dim 1) is accepted too.
    t : casadi.SX
        Scalar symbol that `expr` depends on.
    t0, tf : float or None, optional
        Start and end of the motion, if known.
    name : str, optional
        Used in error messages.

    Notes
    -----
    The arguments are kept as attributes of the same names (`expr` as a
    column) together with `dim`, the number of components.  One CasADi
    function returns position, velocity and acceleration; its ``map`` over
    N samples is cached per N since building it costs far more than
    evaluating it.  Sampling methods take a scalar or 1-D array of N
    times, return arrays of shape (N, dim) and raise ValueError naming the
    trajectory and the time if a returned value is not finite.
    """

    def __init__(self, expr, t, *, t0=None, tf=None, name="trajectory"):
        if not isinstance(t, ca.SX) or t.numel() != 1 or not t.is_symbolic():
            raise ValueError("t must be a scalar casadi.SX symbol")
        expr = _column(expr)
        # Caught here, a foreign symbol gets a clear message instead of a
        # CasADi "free variables" error.
        for sym in ca.symvar(expr):
            if not ca.is_equal(sym, t):
                raise ValueError(f"trajectory '{name}' depends on '{sym}'")
        self.t0 = None if t0 is None else float(t0)
        self.tf = None if tf is None else float(tf)
        if self.t0 is not None and self.tf is not None and self.tf < self.t0:
            raise ValueError(f"tf ({self.tf}) precedes t0 ({self.t0})")
        self.expr, self.t, self.dim, self.name = expr, t, expr.size1(), name
        vel = ca.jacobian(expr, t)
        self._function = ca.Function("gamma", [t], [expr, vel, ca.jacobian(vel, t)])
        self._mapped = {}

    def __getstate__(self):
        """The trajectory for pickling: its expression as a serialised CasADi function of ``t``."""
        # SX expressions do not pickle on their own; a serialised Function of
        # t does, and rebuilding the expression from it keeps t and expr tied
        f = ca.Function("expr", [self.t], [self.expr])
        return {"f": f.serialize(), "t0": self.t0, "tf": self.tf, "name": self.name}

    def __setstate__(self, state):
        """Rebuild a pickled trajectory on a new time symbol."""
        t = ca.SX.sym("t")
        expr = ca.Function.deserialize(state["f"])(t)
        self.__init__(expr, t, t0=state["t0"], tf=state["tf"], name=state["name"])

    def _samples(self, times, which):
        times = np.asarray(times, dtype=float)
        times = times.reshape(1) if times.ndim == 0 else times
        if times.ndim != 1:
            raise ValueError(f"times must be 1-D, got shape {times.shape}")
        n = times.size
        if n == 0:
            return [np.zeros((0, self.dim)) for _ in which]
        if n == 1:
            # one instant (what an ODE integrator asks for, thousands of times): a plain call, and the
            # values read off a dense result, cost a fraction of a mapped call and its conversion
            out = self._function(float(times[0]))
            arrays = [np.array(out[k].nonzeros()) if out[k].is_dense() else out[k].full().ravel() for k in which]
            arrays = [a.reshape(1, self.dim) for a in arrays]
        else:
            if n not in self._mapped:
                self._mapped[n] = self._function.map(n)
            out = self._mapped[n](times.reshape(1, n))
            arrays = [out[k].full().T.reshape(n, self.dim) for k in which]
        result = []
        for k, values in zip(which, arrays):
            bad = ~np.all(np.isfinite(values), axis=1)
            if bad.any():
                what = ("position", "velocity", "acceleration")[k]
                raise ValueError(f"trajectory '{self.name}': non-finite {what} at t = {times[np.argmax(bad)]!r}")
            result.append(values)
        return result

    def position(self, times):
        """Position at `times`.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].

        Returns
        -------
        ndarray, shape (N, dim)

        Raises
        ------
        ValueError
            A value is not finite.
        """
        return self._samples(times, (0,))[0]

    def velocity(self, times):
        """Velocity at `times`.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].

        Returns
        -------
        ndarray, shape (N, dim)

        Raises
        ------
        ValueError
            A value is not finite.
        """
        return self._samples(times, (1,))[0]

    def acceleration(self, times):
        """Acceleration at `times`.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].

        Returns
        -------
        ndarray, shape (N, dim)

        Raises
        ------
        ValueError
            A value is not finite.
        """
        return self._samples(times, (2,))[0]

    def evaluate(self, times):
        """Position, velocity and acceleration at `times` in one mapped call.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].

        Returns
        -------
        pos, vel, acc : ndarray
            Each of shape (N, dim).
        """
        return tuple(self._samples(times, (0, 1, 2)))

    def derivatives(self, times, order):
        """The position and its time derivatives up to `order`, exact by AD.

        Parameters
        ----------
        times : float or array_like, shape (N,)
            Instants [s].
        order : int
            Highest derivative.

        Returns
        -------
        ndarray (N, order + 1, dim)
            ``[:, k]`` is the k-th derivative.
        """
        key = ("derivatives", int(order))
        if key not in self._mapped:
            rows, e = [self.expr], self.expr
            for _ in range(int(order)):
                e = ca.jacobian(e, self.t)
                rows.append(e)
            self._mapped[key] = ca.Function("jet", [self.t], [ca.horzcat(*rows)])
        times = np.atleast_1d(np.asarray(times, float))
        if key + (times.size,) not in self._mapped:
            self._mapped[key + (times.size,)] = self._mapped[key].map(times.size)
        out = np.asarray(self._mapped[key + (times.size,)](times[None, :])).reshape(self.dim, times.size, order + 1)
        if not np.all(np.isfinite(out)):
            j = int(np.argmax(~np.all(np.isfinite(out), axis=(0, 2))))
            raise ValueError(f"trajectory '{self.name}': non-finite derivative at t = {times[j]!r}")
        return out.transpose(1, 2, 0)

    def shifted(self, offset):
        """Trajectory gamma(t) + `offset`, same `t0`, `tf`.

        Parameters
        ----------
        offset : float or array_like, shape (dim,)
            Constant shift (a scalar shifts every component).

        Returns
        -------
        Trajectory
        """
        offset = np.broadcast_to(np.asarray(offset, dtype=float), (self.dim,))
        return Trajectory(self.expr + ca.DM(offset), self.t, t0=self.t0, tf=self.tf, name=self.name)

    def motion_window(self, start, end, samples=4001, tol=1e-12):
        """Interval in which the point moves.

        Parameters
        ----------
        start, end : float
            Interval searched when `t0` or `tf` is unknown.
        samples : int, optional
            Number of points of the uniform search grid.
        tol : float, optional
            Relative threshold on |velocity| + |acceleration|.

        Returns
        -------
        (float, float) or None
            ``(t0, tf)`` if both are known; else the first and last grid
            points where |vel| + |acc| > tol (1 + its grid maximum), accurate
            to the grid spacing, or None if there are none.
        """
        if self.t0 is not None and self.tf is not None:
            return self.t0, self.tf
        if not end > start or samples < 2:
            raise ValueError("need end > start and samples >= 2")
        grid = np.linspace(start, end, int(samples))
        _, vel, acc = self.evaluate(grid)
        measure = np.linalg.norm(vel, axis=1) + np.linalg.norm(acc, axis=1)
        moving = np.flatnonzero(measure > tol * (1.0 + measure.max()))
        if moving.size == 0:
            return None
        return float(grid[moving[0]]), float(grid[moving[-1]])
