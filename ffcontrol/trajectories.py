"""Prescribed trajectories of a point as symbolic functions of time.

A trajectory gamma(t) is a CasADi ``SX`` expression of a scalar symbol
``t``.  Velocity and acceleration come from automatic differentiation, so
they are exact rather than finite differences of samples; sampling is
vectorised with ``casadi.Function.map``.  Profiles and paths follow the
thesis: smooth step (4.101), composite step (4.105), line (4.102), helix
(4.103) and the perturbed data of Rem. 4.28.
"""

import math
import operator
import re

import casadi as ca
import numpy as np

__all__ = [
    "Trajectory",
    "smooth_step",
    "composite_step",
    "polynomial_step",
    "PROFILES",
    "profile_smoothness",
    "line",
    "helix",
    "arc",
    "pose",
    "constant",
    "double_composite_step",
    "with_noise",
]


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
        if n not in self._mapped:
            self._mapped[n] = self._function.map(n)
        out = self._mapped[n](times.reshape(1, n))
        result = []
        for k in which:
            values = out[k].full().T.reshape(n, self.dim)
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


def _rotation(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues), CasADi angle."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    K = ca.DM([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return ca.DM.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * (K @ K)


def pose(
    start,
    displacement,
    axis=(0, 0, 1),
    angle=0.0,
    profile="composite_step",
    translation_profile=None,
    t0=0.0,
    tf=1.0,
    smoothness=3,
    orientation=None,
    t=None,
):
    """Rest-to-rest pose of a rigid body: ``(x, d1, d2, d3)``, 12 components (thesis (5.11)).

    Parameters
    ----------
    start, displacement : array_like, shape (3,)
        Initial centre of mass and its total displacement.
    axis : array_like, shape (3,)
        Fixed world axis of the rotation.
    angle : float
        Total rotation about ``axis`` [rad].
    profile : str
        Time profile of the rotation (key of `PROFILES`).
    translation_profile : str, optional
        Profile of the translation; default ``profile``.  Ex. 5.3 uses the
        composite step for the angle and ``double_composite_step`` for the
        position.
    t0, tf : float, optional
        Start and end of the motion [s].
    smoothness : int, optional
        k of a polynomial profile.
    orientation : array_like, shape (3, 3), optional
        Initial rotation matrix (columns are the directors); default identity.
    t : casadi.SX, optional
        Time symbol; created if None.

    Returns
    -------
    Trajectory
        Directors ``d_i = R(t) R0 e_i`` with ``R(t)`` the rotation by
        ``angle y(t)`` about ``axis``; accelerations are exact by AD.
    """
    t = ca.SX.sym("t") if t is None else t
    start = _vector(start, "start", 3)
    displacement = _vector(displacement, "displacement", 3)
    R0 = np.eye(3) if orientation is None else np.asarray(orientation, float)
    if R0.shape != (3, 3) or not np.allclose(R0.T @ R0, np.eye(3), atol=1e-9) or np.linalg.det(R0) < 0:
        raise ValueError("orientation must be a rotation matrix")
    if not np.linalg.norm(np.asarray(axis, float)) > 0:
        raise ValueError("axis must be non-zero")
    y_rot = _profile(profile, t, t0, tf, smoothness)
    y_tr = _profile(translation_profile or profile, t, t0, tf, smoothness)
    R = _rotation(axis, angle * y_rot) @ ca.DM(R0)
    x = ca.DM(start) + y_tr * ca.DM(displacement)
    return Trajectory(ca.vertcat(x, R[:, 0], R[:, 1], R[:, 2]), t, t0=t0, tf=tf, name=f"pose/{profile}")


def _profile(kind, t, t0, tf, smoothness):
    profile_smoothness(kind, smoothness)
    if kind == "polynomial":
        return polynomial_step(t, t0, tf, smoothness)
    return PROFILES[kind](t, t0, tf)


def _vector(value, name, dim=None):
    value = np.asarray(value, dtype=float).reshape(-1)
    if value.size == 0 or (dim is not None and value.size != dim):
        raise ValueError(f"{name} must have {dim or 'at least 1'} components")
    return value


def line(start, displacement, profile="smooth_step", t0=0.0, tf=1.0, smoothness=3, t=None):
    """Straight rest-to-rest line start + y(t) displacement, eq. (4.102).

    Parameters
    ----------
    start, displacement : array_like
        Initial point and total displacement, both of shape (dim,).
    profile : str, optional
        Key of `PROFILES` giving y on [t0, tf].
    t0, tf : float, optional
        Start and end of the motion [s].
    smoothness : int, optional
        k of the polynomial profile.
    t : casadi.SX, optional
        Time symbol; created if None.

    Returns
    -------
    Trajectory
    """
    t = ca.SX.sym("t") if t is None else t
    start = _vector(start, "start")
    displacement = _vector(displacement, "displacement", start.size)
    y = _profile(profile, t, t0, tf, smoothness)
    return Trajectory(ca.DM(start) + y * ca.DM(displacement), t, t0=t0, tf=tf, name=f"line/{profile}")


def helix(
    start,
    radius=1.0,
    turns=1.0,
    height=5.0,
    axis=(0, 0, 1),
    profile="composite_step",
    t0=2.0,
    tf=8.0,
    smoothness=3,
    t=None,
):
    """Helix about an axis through the start point, thesis eq. (4.103).

    Parameters
    ----------
    start : array_like
        Initial point, shape (3,).
    radius, turns, height : float, optional
        Radius, number of revolutions and rise along the axis.
    axis : array_like, optional
        Axis direction, shape (3,), normalised internally.
    profile, t0, tf, smoothness, t
        As in `line`; the profile is the phase phi.

    Returns
    -------
    Trajectory
        start + radius ((cos(2 pi turns phi) - 1) e1 + sin(2 pi turns phi) e2)
        + height phi a.

    Notes
    -----
    a is the normalised axis, e1 the first of the unit vectors x, y, z not
    nearly parallel to a, projected orthogonally to a and normalised, and
    e2 = a x e1.  For the z axis this is (4.103), whose phase
    -1/2 cos(pi y) + 1/2 (y the smooth step) is the composite step.
    """
    t = ca.SX.sym("t") if t is None else t
    start, a = _vector(start, "start", 3), _vector(axis, "axis", 3)
    if not np.linalg.norm(a) > 0:
        raise ValueError("axis must be non-zero")
    a = a / np.linalg.norm(a)
    for e in np.eye(3):
        e1 = e - (e @ a) * a
        # A tiny projection would make e1 hypersensitive to the axis.
        if np.linalg.norm(e1) > 1e-6:
            break
    e1 /= np.linalg.norm(e1)
    phi = _profile(profile, t, t0, tf, smoothness)
    angle = 2 * ca.pi * turns * phi
    expr = (
        ca.DM(start)
        + radius * (ca.cos(angle) - 1) * ca.DM(e1)
        + radius * ca.sin(angle) * ca.DM(np.cross(a, e1))
        + height * phi * ca.DM(a)
    )
    return Trajectory(expr, t, t0=t0, tf=tf, name=f"helix/{profile}")


def arc(start, center, sweep, profile="composite_step", t0=0.0, tf=1.0, smoothness=3, t=None):
    """Circular arc about ``center``, turning by ``sweep`` radians (thesis (4.104)).

    Parameters
    ----------
    start : array_like
        Initial point: (x, y) or (x, y, theta); a third component is an
        orientation that turns with the arc (a beam end that keeps its
        angle to the radius).
    center : array_like, shape (2,)
        Centre of the circle.
    sweep : float
        Angle travelled [rad]; positive counter-clockwise.
    profile, t0, tf, smoothness, t
        As in `line`.

    Returns
    -------
    Trajectory
        ``center + R (cos(a0 + sweep y), sin(a0 + sweep y))`` with ``R`` and
        ``a0`` from ``start``, plus ``theta0 + sweep y`` as third component.
        For ``start = (1, 0, 0)``, ``center = 0``, ``sweep = pi/2`` this is
        (4.104) with its first component corrected to ``cos(phi y)`` (the
        thesis prints ``1 - cos``, contradicting its start point (1, 0)).
    """
    t = ca.SX.sym("t") if t is None else t
    start = _vector(start, "start")
    if start.size not in (2, 3):
        raise ValueError("an arc needs a start point with 2 or 3 components")
    center = _vector(center, "center", 2)
    rel = start[:2] - center
    radius = float(np.hypot(*rel))
    if not radius > 0:
        raise ValueError("the start point of an arc must differ from its centre")
    a0 = float(np.arctan2(rel[1], rel[0]))
    y = _profile(profile, t, t0, tf, smoothness)
    angle = a0 + sweep * y
    parts = [center[0] + radius * ca.cos(angle), center[1] + radius * ca.sin(angle)]
    if start.size == 3:
        parts.append(start[2] + sweep * y)
    return Trajectory(ca.vertcat(*parts), t, t0=t0, tf=tf, name=f"arc/{profile}")


def constant(point, t=None):
    """Trajectory resting at `point`; its t0 and tf are None.

    Parameters
    ----------
    point : array_like, shape (dim,)
        The position.
    t : casadi.SX, optional
        Time symbol; created if None.

    Returns
    -------
    Trajectory
    """
    t = ca.SX.sym("t") if t is None else t
    return Trajectory(ca.SX(ca.DM(_vector(point, "point"))), t, name="constant")


def with_noise(traj, amplitude, seed=0, spacing=0.5, t0=None, tf=None):
    """Trajectory perturbed by smooth random noise, thesis Rem. 4.28.

    Parameters
    ----------
    traj : Trajectory
        Unperturbed trajectory.
    amplitude : float or array_like
        Bound of the random knot values, scalar or shape (dim,).
    seed : int, optional
        Seed of ``numpy.random.default_rng``; equal seeds give equal noise.
    spacing : float, optional
        Target knot distance (at least 4 knots are used).
    t0, tf : float, optional
        Perturbed interval; ``traj.t0`` and ``traj.tf`` by default.

    Returns
    -------
    Trajectory
        traj + w(t) n(t), n a cubic B-spline interpolant (one per component)
        of uniform random knot values in [-amplitude, amplitude], w a window.
        Its t0/tf span both motions if ``traj``'s are known, else are None.

    Notes
    -----
    w = c(t; t0, t0 + h) (1 - c(t; tf - h, tf)), c the composite step and
    h = min((tf - t0)/4, 10 spacing): the perturbation is exactly zero
    outside [t0, tf] and joins with three vanishing derivatives.  Clipping is
    not differentiable, so the spline may overshoot the knot values: the
    bound is its Lebesgue constant (about 1.55 for uniform knots) times
    `amplitude`; the tests check 1.5 `amplitude`.
    """
    t0 = traj.t0 if t0 is None else t0
    tf = traj.tf if tf is None else tf
    if t0 is None or tf is None:
        raise ValueError(f"trajectory '{traj.name}' has no known t0/tf; pass them to with_noise")
    t0, tf = _interval(t0, tf)
    if not spacing > 0:
        raise ValueError("spacing must be positive")
    amplitude = np.broadcast_to(np.asarray(amplitude, float), (traj.dim,))
    knots = np.linspace(t0, tf, max(int(round((tf - t0) / spacing)), 3) + 1)
    values = np.random.default_rng(seed).uniform(-1, 1, (traj.dim, knots.size))
    values *= amplitude[:, None]
    t = traj.t
    # A clamped argument keeps the spline within its knots, whatever
    # extrapolation CasADi would use.
    tc = ca.fmin(ca.fmax(t, t0), tf)
    base = re.sub(r"\W", "_", traj.name)
    noise = ca.vertcat(
        *[ca.interpolant(f"{base}_noise{i}", "bspline", [knots], values[i])(tc) for i in range(traj.dim)]
    )
    h = min(0.25 * (tf - t0), 10 * spacing)
    window = composite_step(t, t0, t0 + h) * (1 - composite_step(t, tf - h, tf))
    # Unknown limits of traj stay unknown: its motion may extend anywhere.
    known = traj.t0 is not None and traj.tf is not None
    return Trajectory(
        traj.expr + window * noise,
        t,
        t0=min(traj.t0, t0) if known else None,
        tf=max(traj.tf, tf) if known else None,
        name=f"{traj.name}+noise",
    )
