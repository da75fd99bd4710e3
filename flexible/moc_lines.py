"""What the march of the method of characteristics knows about a space line.

The material's characteristic speeds at a contact force, the known line
interpolated in time, the exact data of the servo end ``s = L`` and the rest
state before the time window (see :mod:`flexible.characteristics`).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded


class _ClampedCubic:
    """The cubic spline through ``(x_i, y_i)`` with zero slope at both ends, and its first derivative.

    The same arithmetic as ``scipy.interpolate.CubicSpline(x, y, axis=0, bc_type="clamped")`` (the
    tridiagonal system for the nodal slopes, the local power basis, intervals closed on the left), without
    importing ``scipy.interpolate``, which brings ``scipy.optimize`` and ``scipy.special`` and costs a
    method-of-characteristics plan more than its solve on a small mesh.
    """

    def __init__(self, x, y):
        n = len(x)
        dx = np.diff(x)
        dxr = dx.reshape((n - 1,) + (1,) * (y.ndim - 1))
        slope = np.diff(y, axis=0) / dxr
        A = np.zeros((3, n))  # the banded storage of solve_banded((1, 1), ...)
        b = np.empty(y.shape, dtype=float)
        A[1, 1:-1] = 2 * (dx[:-1] + dx[1:])
        A[0, 2:] = dx[:-1]
        A[-1, :-2] = dx[1:]
        b[1:-1] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
        A[1, 0] = A[1, -1] = 1.0  # clamped: the end slopes are given, and zero
        b[0] = b[-1] = 0.0
        m = slope.shape[0] + 1
        s = solve_banded((1, 1), A, b.reshape(m, -1), overwrite_ab=True, overwrite_b=True, check_finite=False)
        s = s.reshape(b.shape)
        t = (s[:-1] + s[1:] - 2 * slope) / dxr
        self._x = x
        self._c = (t / dxr, (slope - s[:-1]) / dxr - t, s[:-1], y[:-1])

    def __call__(self, xi, nu=0):
        """Values (``nu = 0``) or first derivatives (``nu = 1``) at ``xi`` (any shape) -> ``xi.shape + y.shape[1:]``."""
        xi = np.asarray(xi, dtype=float)
        flat = xi.ravel()
        i = np.clip(np.searchsorted(self._x, flat, side="right") - 1, 0, len(self._x) - 2)
        h = (flat - self._x[i]).reshape((-1,) + (1,) * (self._c[0].ndim - 1))
        c3, c2, c1, c0 = (c[i] for c in self._c)
        # ascending powers, as the evaluation of scipy's piecewise polynomials sums them
        if nu == 0:
            out = c0 + c1 * h + c2 * (h * h) + c3 * (h * h * h)
        else:
            out = c1 + c2 * h * 2.0 + c3 * (h * h) * 3.0
        return out.reshape(xi.shape + self._c[0].shape[1:])


class _Material:
    """Characteristic speeds and their derivatives as functions of the contact force.

    The state holds ``n``; the stretch follows from the model's inverse law
    ``v = V(|n|)`` (``model.stretch_for_tension``) and the speeds from
    ``model.analytic_wave_speeds``.  Derivatives use
    ``H = (N / v)(I - e e^T) + N'(v) e e^T`` (4.5)/(4.22), i.e.
    ``rhoA c_L^2 = N'`` and ``rhoA c_T^2 = N / v``: ``dV/dN = 1 / (rhoA c_L^2)``
    and ``d c_T / dv = (c_L^2 - c_T^2) / (2 v c_T)``; ``d c_L / dv`` needs
    ``N''`` and is a central difference of the model's closed form (it only
    enters the Newton matrix, not the converged solution).
    """

    def __init__(self, model):
        self.model = model
        self.d = model.n_fields
        self.rhoA = model.rhoA

    def __call__(self, n):
        """Tension, direction, stretch, speeds and ``dc/dN`` at contact forces ``n`` (..., d)."""
        if self.d == 1:
            N = n[..., 0]  # signed: a bar carries compression as well
            e = np.ones_like(n)
        else:
            N = np.linalg.norm(n, axis=-1)
            with np.errstate(invalid="ignore", divide="ignore"):
                e = n / N[..., None]
        v = self.model.stretch_for_tension(N)
        c_long, c_trans = self.model.analytic_wave_speeds(v)
        dv_dN = 1.0 / (self.rhoA * c_long**2)
        step = 1e-6 * np.abs(v)
        dcl_dv = (self.model.analytic_wave_speeds(v + step)[0] - self.model.analytic_wave_speeds(v - step)[0]) / (
            2 * step
        )
        if self.d == 1:
            return N, e, v, c_long[..., None], (dcl_dv * dv_dN)[..., None]
        with np.errstate(invalid="ignore", divide="ignore"):
            dct_dv = (c_long**2 - c_trans**2) / (2 * v * c_trans)
        c = np.stack([c_long, c_trans], axis=-1)
        dc = np.stack([dcl_dv, dct_dv], axis=-1) * dv_dN[..., None]
        return N, e, v, c, dc


class _Line:
    """Known space line: a state ``z(t) = (v, n)`` on the time nodes, interpolated.

    The cubic spline runs over the window padded with a few nodes of the
    rest states on either side and has zero slope at the padded ends, so
    it is exactly constant beyond them, as a system at rest is; the window
    contains the pre- and post-actuation (Rem. 4.9).
    """

    PAD = 3

    def __init__(self, t, Z, before, after, kind="cubic"):
        h = t[1] - t[0]
        k = np.arange(1, self.PAD + 1)
        tt = np.concatenate([t[0] - h * k[::-1], t, t[-1] + h * k])
        ZZ = np.concatenate([np.repeat(before[None], self.PAD, 0), Z, np.repeat(after[None], self.PAD, 0)])
        self.lo, self.hi = tt[0], tt[-1]
        self.kind = kind
        if kind == "cubic":
            self._spline = _ClampedCubic(tt, ZZ)
        else:
            self._tt, self._ZZ, self._h = tt, ZZ, h

    def __call__(self, times):
        """State and its time derivative at ``times`` (any shape) -> (..., 2d) each."""
        tc = np.clip(times, self.lo, self.hi)
        if self.kind == "cubic":
            return self._spline(tc), self._spline(tc, 1)
        if self.kind == "lagrange":  # the cubic through nodes i-1 .. i+2, x = offset from node i
            i = np.clip(np.floor((tc - self.lo) / self._h).astype(int), 1, len(self._tt) - 3)
            x = ((tc - self._tt[i]) / self._h)[..., None]
            Z = [self._ZZ[i + k] for k in (-1, 0, 1, 2)]
            w = [
                -x * (x - 1) * (x - 2) / 6,
                (x + 1) * (x - 1) * (x - 2) / 2,
                -(x + 1) * x * (x - 2) / 2,
                (x + 1) * x * (x - 1) / 6,
            ]
            dw = [
                -(3 * x**2 - 6 * x + 2) / 6,
                (3 * x**2 - 4 * x - 1) / 2,
                -(3 * x**2 - 2 * x - 2) / 2,
                (3 * x**2 - 1) / 6,
            ]
            return sum(a * b for a, b in zip(w, Z)), sum(a * b for a, b in zip(dw, Z)) / self._h
        i = np.clip(((tc - self.lo) / self._h).astype(int), 0, len(self._tt) - 2)
        w = ((tc - self._tt[i]) / self._h)[..., None]
        slope = (self._ZZ[i + 1] - self._ZZ[i]) / self._h
        return self._ZZ[i] + w * self._h * slope, slope


class _ServoLine:
    """The line ``s = L``: exact boundary data and their exact time derivatives.

    The data are known at any time, so the feet need no interpolation here;
    Newton's matrix then needs their exact slopes (a spline slope would not
    match the kink of ``gamma'`` of the smooth step (4.101)).
    """

    def __init__(self, data):
        self._data = data

    def __call__(self, times):
        z, dz = self._data(times.ravel())
        return z.reshape(times.shape + (-1,)), dz.reshape(times.shape + (-1,))


def _servo_data(model, servo):
    """``z(L, t) = (gamma', n_L)`` with ``n_L = M g + eta - M gamma''`` and its time derivative."""
    import casadi as ca

    t_sym = servo.t
    jerk = ca.Function("jerk", [t_sym], [ca.jacobian(ca.jacobian(ca.jacobian(servo.expr, t_sym), t_sym), t_sym)])
    mapped = {}
    inertia = model.end_inertia()
    force = model.end._force
    has_force = model.end.kind == "force"
    eta_rate = getattr(force, "velocity", None) if has_force else None

    def data(times):
        _, vel, acc = servo.evaluate(times)
        z = np.concatenate([vel, model.end_load(times) - inertia * acc], axis=1)
        if np.any(inertia):
            if len(times) not in mapped:
                mapped[len(times)] = jerk.map(len(times))
            jrk = mapped[len(times)](times.reshape(1, -1)).full().T.reshape(len(times), -1)
        else:
            jrk = np.zeros_like(acc)
        dn = -inertia * jrk
        if has_force:
            if eta_rate is not None:
                dn = dn + eta_rate(times)
            else:  # a plain callable: central difference of the prescribed force
                h = 1e-6 * max(1.0, float(np.max(np.abs(times))))
                dn = dn + (model.end.force(times + h, model.n_fields) - model.end.force(times - h, model.n_fields)) / (
                    2 * h
                )
        return z, np.concatenate([acc, dn], axis=1)

    return data


def _rest_forces(model, s, t_start, servo, x0, n_rest):
    """Contact forces of the resting string at the nodes ``s`` (thesis sign)."""
    d = model.n_fields
    for name, a in (("n_rest", n_rest), ("x0", x0)):
        if a is not None and np.shape(a) != (len(s), d):
            raise ValueError(f"{name} must have shape {(len(s), d)} (one row per node of s), got {np.shape(a)}")
    if n_rest is not None:
        return np.asarray(n_rest, float)
    if x0 is not None:
        # consistent loads make the element forces of the discrete equilibrium
        # exact at element midpoints, and the static force is linear in s:
        # averaging and linear extrapolation recover it at the nodes
        x0 = np.asarray(x0, float)
        h = np.diff(s)[:, None]
        n_el = model.stress(0.5 * (x0[1:] + x0[:-1]), np.diff(x0, axis=0) / h)[0]
        out = np.empty((len(s), d))
        out[1:-1] = 0.5 * (n_el[1:] + n_el[:-1])
        if len(n_el) == 1:
            out[0] = out[-1] = n_el[0]
        else:
            out[0] = 1.5 * n_el[0] - 0.5 * n_el[1]
            out[-1] = 1.5 * n_el[-1] - 0.5 * n_el[-2]
        return out
    # statics n_s = -rhoA g with n(L) the resting end force: every node carries
    # the weight hanging below it
    acc = servo.acceleration(np.array([t_start]))[0]
    n_end = model.end_load(np.array([t_start]))[0] - model.end_inertia() * acc
    return n_end[None, :] + model.body_force[None, :] * (model.length - s)[:, None]
