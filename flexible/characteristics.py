r"""Method of characteristics (MOC) for the inverse dynamics of the bar and the string.

Thesis Sec. 4.1: Ex. 4.1-4.3, (4.15)-(4.17), (4.26)-(4.29), Rem. 4.8 (Massau's
scheme), Rem. 4.10 (Riemann invariants (4.47)); results of Ex. 4.23.

The inverse problem
-------------------
A string (``d = 1``: the linear bar; ``d = 2, 3``: the geometrically exact
string) is driven at ``s = 0`` and its end ``s = L`` must follow
``gamma(t)``.  At ``s = L`` both the velocity ``v = gamma'`` and the contact
force are known for all ``t`` (thesis (2.11), Rem. 2.2, Rem. 2.3),

    n(L, t) = M (g - gamma''(t)) + eta(t)     (free end: 0; end mass (2.13))

which is ``model.end_load(t) - model.end_inertia() gamma''`` and the same
boundary force the space-time assembly uses.  So ``s = L`` carries full
Cauchy data on a line that is not characteristic, and the solution is
marched in *space*, from ``s = L`` to ``s = 0``, line by line; the actuation
is ``f(t) = n(0, t)`` (thesis sign (2.10)), the actuator applies
``u = -f`` (DESIGN.md Sec. 4).

First-order system, solved for ``z_s``
--------------------------------------
With ``v = x_t``, the stretch vector ``p = x_s`` and ``n = n(p)`` the
constitutive law (invertible under tension), momentum balance (2.1)
and the compatibility of mixed partials ``p_t = v_s`` read
``rhoA v_t = n_s + rhoA g`` and ``H^{-1} n_t = v_s`` with ``H = dn/dp``
(4.5), i.e. for ``z = (v, n)``

    z_s = B z_t + b,    B = [[0, H^{-1}], [rhoA I, 0]],    b = (0, -rhoA g),

which is (4.4)/(4.6) with the roles of ``s`` and ``t`` exchanged.  A left
eigenvector ``l^T B = mu l^T`` is ``l = (sigma rhoA c_i e_i, e_i)`` with
``H e_i = rhoA c_i^2 e_i`` and ``mu = sigma / c_i``, ``sigma = +-1``:
``c_i`` are the characteristic speeds (4.23)-(4.27) (for the string
``e_1`` along ``n`` carries the longitudinal speed, its orthogonal
complement the transverse one).  Along ``dt/ds = -mu``, i.e.
``ds/dt = -sigma c_i`` (4.15)/(4.26), the system reduces to the
compatibility condition ``l^T dz = l^T b ds``:

    e_i . (dn + sigma rhoA c_i dv) = -rhoA (e_i . g) ds,

the general form of (4.17) and (4.28).  For the bar (``e = 1``, ``c``
constant, ``g = 0``) it states that the Riemann invariants (4.47)
``h_1 = n - rhoA c v`` (constant along ``ds/dt = +c``) and
``h_2 = n + rhoA c v`` (along ``ds/dt = -c``) are transported; the thesis's
``q`` in (4.47) is the velocity ``v``.  For ``d = 1`` and a nonlinear law the
invariants are ``Phi(n) -+ rhoA c_0 v`` with ``Phi(n) = int_0^n c_0 / c``.

Difference scheme (Massau, Rem. 4.8, in the form (4.29))
--------------------------------------------------------
The time nodes ``t_j`` of every space line ``s_k`` are fixed (the space-time
mesh of ffcontrol).  For a node ``Q = (s_{k-1}, t_j)`` each family
``(i, sigma)`` is traced back to the known line ``s_k``: its foot ``P``
lies at ``t_P = t_j - tau`` with ``tau = mu h_s = sigma h_s / c_i``.  The
state at ``P`` is interpolated in time from the known line (cubic spline;
outside the time window the system is at rest: before ``t_start`` at the
rest state, after ``t_end`` at the line's last state); on ``s = L`` the
exact boundary data are evaluated at the feet.  With ``c_i`` and
``e_i`` evaluated at the mean ``(z_P + z_Q) / 2`` (second order, the
trapezoidal rule along the characteristic) the ``2 d`` compatibility
equations are, for each sign,

    sum_i E_i [ (n_Q - n_P,i) + sigma rhoA c_i (v_Q - v_P,i) - rhoA h_s g ] = 0,

with ``E_i`` the spectral projectors of ``H`` (``e e^T`` and ``I - e e^T``
for the string, one per distinct speed, so the double transverse speed of
``d = 3`` needs no choice of basis), and for each family

    tau - sigma h_s / c_i(z_mean) = 0.

The foot times depend on the state: the characteristic net is part of the
unknowns (thesis after (4.29)) and is solved by Newton together with the
states; the nodes of a line do not couple, so Newton runs on all time nodes
at once with small dense systems (``2 d + 4`` unknowns per node, 4 for the
bar).  Positions follow from ``x(L) = gamma`` by the trapezoidal rule for
``x_s = p(n)``.

The rest state before the window is the statics ``n_s = -rhoA g`` from the
resting end force: ``n(s) = n(L) + rhoA g (L - s) = (M + rhoA (L - s)) g``
for a hanging string (pointing down, thesis sign; ``u = -n(0)`` holds it
up).  It is an exact steady state of the scheme: ``v = 0`` and
``n_Q - n_P = rhoA h_s g`` satisfy every compatibility equation whatever
the projectors.

Accuracy and stability
----------------------
For the linear bar with Courant number ``c h_t / h_s = 1`` (or ``1/m``) the
feet fall on time nodes, no interpolation is needed, and the scheme
transports the Riemann invariants exactly: it reproduces (2.22) to
round-off (Ex. 4.23: "the method of characteristics yields exact results in
the linear setting").  Otherwise each line adds the interpolation error
``O(h_t^4)``, i.e. ``O(h_t^4 / h_s)`` in all, on top of the ``O(h_s^2)`` of
the mean-state coefficients of a nonlinear string.  Interpolating a shifted
grid function is a semi-Lagrangian step whose amplification is at most one
for every shift (cubic spline, local cubic, linear), so there is no Courant
limit in either direction, unlike the space march of the ST-FEM
(theory.md Sec. 5.3).  The interpolant reaches a few nodes beyond the foot
(the spline all of them, with weights decaying by about 0.27 per node), so
a tiny precursor runs ahead of the cone of Rem. 4.9.

Hyperbolicity
-------------
With ``n`` as the unknown the tension ``|n|`` cannot become negative; a slack
or compressed string (Ex. 4.2) shows as ``n`` turning against the direction
of ``x_s`` one space or time step before, or as zero tension between a foot
and its node (no transverse speed).  Both are refused with ``s`` and ``t``.
The time window must contain the pre- and post-actuation (Rem. 4.9,
checked by :func:`ffcontrol.planner.prepare`): the scheme assumes rest
beyond it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline


class CharacteristicsError(ValueError):
    """The MOC cannot solve the problem as posed (slack string, Newton failure)."""


@dataclass
class MOCResult:
    """Solution of the inverse problem by the method of characteristics.

    Attributes
    ----------
    t : ndarray (n_t + 1,)
        Time nodes [s].
    s : ndarray (n_s + 1,)
        Arc-length nodes [m].
    x, v, n : ndarray (n_t + 1, n_s + 1, d)
        Positions, velocities and contact forces (thesis sign: ``n`` is the
        force of ``(s, L]`` on ``[0, s]``).
    f : ndarray (n_t + 1, d)
        ``n(0, t)``, the actuation in the thesis's sign (2.10).
    u : ndarray (n_t + 1, d)
        ``-f``, the force the actuator applies (DESIGN.md Sec. 4).
    stretch : ndarray (n_t + 1, n_s + 1)
        Nodal stretch ``|p|``.
    net : ndarray (n_s, n_t + 1, F)
        Characteristic net: for the line marched from ``s_k`` to ``s_{k-1}``
        (row ``n_s - k``) the offsets ``tau = t_Q - t_P`` of the feet of the
        ``F`` families listed in :attr:`families`.
    families : list of (int, str)
        ``(sigma, "long" | "trans")`` of each family; its slope is
        ``ds/dt = -sigma c``.
    riemann : ndarray (n_t + 1, n_s + 1, 2) or None
        For ``d = 1``: ``h_1 = Phi(n) - rhoA c_0 v`` (constant along
        ``ds/dt = +c``) and ``h_2 = Phi(n) + rhoA c_0 v`` (along
        ``ds/dt = -c``), (4.47); ``Phi(n) = n`` for the linear law.
    iterations : ndarray (n_s,) of int
        Newton iterations per marched line (from ``s = L`` towards 0).
    residual : float
        Largest scaled residual of the converged lines.
    runtime : float
        Wall time of the solve [s].
    """

    t: np.ndarray
    s: np.ndarray
    x: np.ndarray
    v: np.ndarray
    n: np.ndarray
    f: np.ndarray
    u: np.ndarray
    stretch: np.ndarray
    net: np.ndarray
    families: list
    riemann: np.ndarray | None
    iterations: np.ndarray
    residual: float
    runtime: float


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
            self._spline = CubicSpline(tt, ZZ, axis=0, bc_type="clamped")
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


def _uniform(a, name):
    a = np.asarray(a, float)
    if a.ndim != 1 or len(a) < 2 or not np.all(np.diff(a) > 0):
        raise ValueError(f"{name} must be an increasing 1-D array of at least two nodes")
    h = (a[-1] - a[0]) / (len(a) - 1)
    if np.max(np.abs(np.diff(a) - h)) > 1e-9 * h:
        raise ValueError(f"{name} must be uniform")
    return a, h


class _LineSolver:
    """Newton iteration for the nodes of one new line, vectorised over the time nodes."""

    def __init__(self, model, h_s, t, families, tol, max_iterations, max_halvings=6):
        self.mat = _Material(model)
        self.d = model.n_fields
        self.rhoA = model.rhoA
        self.g = np.asarray(model.gravity, float)
        self.h_s, self.t = h_s, t
        self.sigma = np.array([f[0] for f in families], float)
        self.group = np.array([0 if f[1] == "long" else 1 for f in families])
        self.F = len(families)
        self.nu = 2 * self.d + self.F
        self.tol, self.max_iterations, self.max_halvings = tol, max_iterations, max_halvings

    def residual(self, y, line, scale):
        """Scaled residual and Jacobian at unknowns ``y`` (J, nu) of all nodes."""
        d, F, rhoA, h_s = self.d, self.F, self.rhoA, self.h_s
        J = len(y)
        vQ, nQ, tau = y[:, :d], y[:, d : 2 * d], y[:, 2 * d :]
        zP, dzP = line(self.t[:, None] - tau)  # (J, F, 2d)
        vP, nP, dvP, dnP = zP[..., :d], zP[..., d:], dzP[..., :d], dzP[..., d:]
        n_mean = 0.5 * (nQ[:, None, :] + nP)
        N, e, _, c_all, dc_all = self.mat(n_mean)
        pick = self.group[None, :, None]
        c = np.take_along_axis(c_all, pick, axis=-1)[..., 0]  # (J, F)
        dc = np.take_along_axis(dc_all, pick, axis=-1)[..., 0]
        dc_dn = dc[..., None] * e  # (J, F, d)
        sig = self.sigma[None, :]
        dv = vQ[:, None, :] - vP
        w = (nQ[:, None, :] - nP) + (sig * rhoA * c)[..., None] * dv - rhoA * h_s * self.g
        eye = np.eye(d)
        if d == 1:
            proj = np.ones((J, F, 1, 1))
            G = np.zeros((J, F, 1, 1))
        else:
            ee = e[..., :, None] * e[..., None, :]
            long = (self.group == 0)[None, :, None, None]
            proj = np.where(long, ee, eye - ee)
            # d(E w)/d n_mean from de/dn = (I - e e^T) / |n|; the transverse
            # projector I - e e^T changes with the opposite sign
            ew = np.einsum("jfa,jfa->jf", e, w)
            G = ((e[..., :, None] * w[..., None, :] + ew[..., None, None] * eye) @ (eye - ee)) / N[..., None, None]
            G = np.where(long, G, -G)
        R = np.zeros((J, self.nu))
        Jac = np.zeros((J, self.nu, self.nu))
        dw_dnQ = eye + 0.5 * (sig * rhoA)[..., None, None] * dv[..., :, None] * dc_dn[..., None, :]
        dw_dtau = (
            dnP
            + (sig * rhoA * c)[..., None] * dvP
            - 0.5 * (sig * rhoA)[..., None] * dv * np.einsum("jfa,jfa->jf", dc_dn, dnP)[..., None]
        )
        for f in range(F):
            rows = slice(0, d) if self.sigma[f] > 0 else slice(d, 2 * d)
            P = proj[:, f]
            R[:, rows] += np.einsum("jab,jb->ja", P, w[:, f])
            Jac[:, rows, :d] += P * (self.sigma[f] * rhoA * c[:, f])[:, None, None]
            Jac[:, rows, d : 2 * d] += P @ dw_dnQ[:, f] + 0.5 * G[:, f]
            Jac[:, rows, 2 * d + f] += np.einsum("jab,jb->ja", P, dw_dtau[:, f]) - 0.5 * np.einsum(
                "jab,jb->ja", G[:, f], dnP[:, f]
            )
            k = 2 * d + f
            R[:, k] = tau[:, f] - self.sigma[f] * h_s / c[:, f]
            q = 0.5 * self.sigma[f] * h_s / c[:, f] ** 2
            Jac[:, k, d : 2 * d] = q[:, None] * dc_dn[:, f]
            Jac[:, k, k] = 1.0 - q * np.einsum("ja,ja->j", dc_dn[:, f], dnP[:, f])
        R *= scale
        Jac *= scale[..., None]
        return R, Jac

    def solve(self, y0, line, scale):
        """Newton with per-node step halving; returns (y, iterations, max scaled residual).

        Steps are halved where they do not decrease the node's 2-norm of the
        scaled residual, for which the Newton direction is a descent
        direction (the max-norm is not).
        """

        def merit(R):
            m = np.sum(R * R, axis=1)
            return np.where(np.isfinite(m), m, np.inf)

        y = y0.copy()
        R, Jac = self.residual(y, line, scale)
        err, phi = np.max(np.abs(R), axis=1), merit(R)
        for it in range(self.max_iterations + 1):
            if np.max(err) < self.tol:
                return y, it, float(np.max(err))
            if it == self.max_iterations or not np.all(np.isfinite(phi)):
                break
            with np.errstate(all="ignore"):
                try:
                    step = np.linalg.solve(Jac, -R[..., None])[..., 0]
                except np.linalg.LinAlgError:
                    break
            active = err >= self.tol  # converged nodes keep their values
            lam = np.where(active, 1.0, 0.0)
            for _ in range(self.max_halvings + 1):
                y_try = y + lam[:, None] * step
                with np.errstate(all="ignore"):
                    R_try, J_try = self.residual(y_try, line, scale)
                phi_try = merit(R_try)
                worse = active & ~(phi_try < phi)
                if not worse.any():
                    break
                lam[worse] *= 0.5
            y, R, Jac, phi = y_try, R_try, J_try, phi_try
            err = np.max(np.abs(R), axis=1)
        j = int(np.argmax(np.where(np.isfinite(err), err, np.inf)))
        raise _NewtonFailure(j, float(err[j]), y, it)


class _NewtonFailure(Exception):
    def __init__(self, j, err, y, iterations):
        super().__init__()
        self.j, self.err, self.y, self.iterations = j, err, y, iterations


def _riemann(model, mat, n, v):
    """Riemann invariants (4.47) of ``d = 1``: ``Phi(n) -+ rhoA c_0 v``."""
    c0 = mat(np.zeros((1, 1)))[3][0, 0]
    xi, w = np.polynomial.legendre.leggauss(8)
    xi, w = 0.5 * (xi + 1), 0.5 * w
    c = mat(n[..., 0][..., None, None] * xi[:, None])[3][..., 0]  # (..., 8)
    phi = n[..., 0] * np.sum(w * c0 / c, axis=-1)
    return np.stack([phi - model.rhoA * c0 * v[..., 0], phi + model.rhoA * c0 * v[..., 0]], axis=-1)


def solve_characteristics(
    model, s, t, servo, x0=None, n_rest=None, tol=1e-12, max_iterations=30, interpolation="cubic"
):
    """Inverse dynamics of a string or bar by the method of characteristics.

    Marches from the servo end ``s = L`` (known ``v`` and ``n``) to the
    actuated end ``s = 0`` along the characteristics (4.26) with the
    compatibility conditions (4.28)/(4.29); see the module docstring.

    Parameters
    ----------
    model : flexible.models.string.String
        Linear bar (``d = 1``) or string (``d = 2, 3``); its ``end`` gives the
        force at ``s = L``.
    s : ndarray (n_s + 1,)
        Uniform space nodes from 0 to ``L``.
    t : ndarray (n_t + 1,)
        Uniform time nodes (the window must contain pre- and post-actuation,
        Rem. 4.9: the system is at rest before ``t[0]`` and after ``t[-1]``).
    servo : ffcontrol.trajectories.Trajectory
        Prescribed absolute position ``gamma(t)`` of ``s = L``.
    x0 : ndarray (n_s + 1, d), optional
        Static equilibrium positions on the nodes ``s`` (e.g. from
        :func:`flexible.semidiscrete.static_equilibrium`); their element
        forces give the rest state before ``t[0]``.
    n_rest : ndarray (n_s + 1, d), optional
        Rest contact forces at the nodes (overrides ``x0``).  Default: the
        continuum statics ``n(s) = n(L) + rhoA g (L - s)``, an exact discrete
        steady state of the scheme.
    tol : float
        Newton tolerance on the scaled residual (forces relative to the
        line's force scale, foot offsets relative to ``h_s / c``).
    max_iterations : int
        Newton iterations per line.
    interpolation : {"cubic", "lagrange", "linear"}
        Interpolation of the known line at the feet: cubic spline (default,
        the most accurate), the local 4-point cubic (strictly local domain
        of dependence, 2-5 times larger errors), or linear (first order).

    Returns
    -------
    MOCResult

    Raises
    ------
    CharacteristicsError (a ValueError)
        Slack string (``d >= 2``: the tension reverses, stretch ``<= 1``),
        inverted bar, or Newton failure; the message gives ``s`` and ``t``.
    """
    t_wall = time.perf_counter()
    if not hasattr(model, "stretch_for_tension") or not hasattr(model, "analytic_wave_speeds"):
        raise ValueError("solve_characteristics needs a String model (stretch_for_tension, analytic_wave_speeds)")
    if interpolation not in ("cubic", "linear", "lagrange"):
        raise ValueError(f"interpolation must be 'cubic', 'lagrange' or 'linear' (got {interpolation!r})")
    s, h_s = _uniform(s, "s")
    t, _ = _uniform(t, "t")
    if abs(s[0]) > 1e-12 * model.length or abs(s[-1] - model.length) > 1e-9 * model.length:
        raise ValueError(f"s must run from 0 to L = {model.length:g}")
    d, rhoA = model.n_fields, model.rhoA
    if servo.dim != d:
        raise ValueError(f"trajectory has {servo.dim} components, the model has d = {d}")
    n_s, J = len(s) - 1, len(t)
    mat = _Material(model)
    families = [(1, "long"), (-1, "long")] if d == 1 else [(1, "long"), (1, "trans"), (-1, "long"), (-1, "trans")]
    solver = _LineSolver(model, h_s, t, families, tol, max_iterations)
    rest = _rest_forces(model, s, t[0], servo, x0, n_rest)
    servo_state = _servo_data(model, servo)
    Z = np.empty((n_s + 1, J, 2 * d))  # lines, from s = 0 (index 0) to s = L
    Z[n_s] = servo_state(t)[0]
    zero_v = np.zeros(d)
    net = np.empty((n_s, J, len(families)))
    iterations = np.zeros(n_s, int)
    residual = 0.0
    # direction of x_s on the known line: the slack test compares the new
    # line's force with it; at a free end n vanishes and x_s is the limit of
    # n(L - eps) = eps rhoA (g - gamma'') (momentum balance at the end)
    tangent = _directions(model, Z[n_s, :, d:], servo.acceleration(t))
    if d == 1:
        _check_inversion(model, s[n_s], t, Z[n_s, :, d:])
    elif model.end.kind != "free":  # a free end carries no force; it is not slack for that
        _check_slack(model, s[n_s], t, Z[n_s, :, d:])
    for k in range(n_s, 0, -1):
        known = Z[k]
        before = np.concatenate([zero_v, rest[k]])
        if k == n_s:
            line = _ServoLine(servo_state)
        else:
            line = _Line(t, known, before, known[-1], interpolation)
        # start from the line before, extrapolated linearly in s where possible
        guess = known.copy() if k == n_s else 2 * known - Z[k + 1]
        if k == n_s:  # n(L - h) ~ n(L) - h n_s(L) with n_s = rhoA (gamma'' - g)
            guess[:, d:] += rhoA * h_s * (model.gravity - servo.acceleration(t))
        c0 = mat(0.5 * (guess[:, None, d:] + known[:, None, d:]))[3][:, 0, :]
        c0 = np.where(np.isfinite(c0) & (c0 > 0), c0, np.nanmax(c0))
        tau0 = np.stack([sig * h_s / c0[:, 0 if grp == "long" else 1] for sig, grp in families], axis=1)
        y0 = np.concatenate([guess, tau0], axis=1)
        c_ref = float(np.nanmax(c0))
        force = max(
            np.max(np.abs(known[:, d:])),
            rhoA * c_ref * np.max(np.abs(known[:, :d])),
            rhoA * h_s * np.linalg.norm(model.gravity),
            1e-300,
        )
        scale = np.concatenate([np.full(2 * d, 1.0 / force), np.full(len(families), c_ref / h_s)])
        try:
            y, its, err = solver.solve(y0, line, scale[None, :])
        except _NewtonFailure as fail:
            if d >= 2:  # a slack iterate explains a failed Newton better than its residual
                _check_slack(model, s[k - 1], t, fail.y[:, d : 2 * d], tangent)
                if not np.isfinite(fail.err):  # zero tension between P and Q: no transverse speed
                    raise _slack_error(model, s[k - 1], t[fail.j], 0.0) from None
            raise CharacteristicsError(
                f"characteristics: Newton failed on the line s = {s[k - 1]:.4g} m at t = {t[fail.j]:.4g} s "
                f"(scaled residual {fail.err:.3g} after {fail.iterations} iterations)"
            ) from None
        Z[k - 1] = y[:, : 2 * d]
        net[n_s - k] = y[:, 2 * d :]
        iterations[n_s - k] = its
        residual = max(residual, err)
        n_new = Z[k - 1, :, d:]
        if d >= 2:
            _check_slack(model, s[k - 1], t, n_new, tangent)
        else:
            _check_inversion(model, s[k - 1], t, n_new)
        tangent = _directions(model, n_new, None, fallback=tangent)

    v = Z[..., :d].transpose(1, 0, 2)
    n = Z[..., d:].transpose(1, 0, 2)
    N, e, stretch, _, _ = mat(n)
    p = stretch[..., None] * e
    if d >= 2:
        # x_s at a force-free end: the limit direction (see `tangent` above)
        free = N[:, -1] <= 1e-14 * max(np.max(N), 1e-300)
        p[free, -1] = _directions(model, n[:, -1], servo.acceleration(t))[free]
    gamma = servo.position(t)
    steps = 0.5 * h_s * (p[:, 1:] + p[:, :-1])
    x = gamma[:, None, :] - np.concatenate([np.cumsum(steps[:, ::-1], axis=1)[:, ::-1], np.zeros((J, 1, d))], axis=1)
    riemann = _riemann(model, mat, n, v) if d == 1 else None
    f = n[:, 0].copy()
    return MOCResult(
        t=t,
        s=s,
        x=x,
        v=v,
        n=n,
        f=f,
        u=-f,
        stretch=stretch,
        net=net,
        families=families,
        riemann=riemann,
        iterations=iterations,
        residual=residual,
        runtime=time.perf_counter() - t_wall,
    )


def _directions(model, n, acc, fallback=None):
    """Unit direction of ``x_s`` from the contact force; where it vanishes, the end limit or ``fallback``."""
    if model.n_fields == 1:
        return np.ones_like(n)
    N = np.linalg.norm(n, axis=-1)
    small = N <= 1e-14 * max(np.max(N), 1e-300)
    with np.errstate(invalid="ignore", divide="ignore"):
        e = n / N[:, None]
    if np.any(small):
        if acc is not None:
            limit = model.gravity[None, :] - acc
            e[small] = (limit / np.linalg.norm(limit, axis=1)[:, None])[small]
        elif fallback is not None:
            e[small] = fallback[small]
    return e


def _slack_error(model, s_k, t_j, signed):
    """One-line refusal; ``signed`` is the tension along the previous direction of ``x_s`` (<= 0)."""
    stretch = float(model.stretch_for_tension(signed)) if np.isfinite(signed) else 1.0
    return CharacteristicsError(
        f"characteristics: the string goes slack at s = {s_k:.4g} m, t = {t_j:.4g} s (stretch {stretch:.4g} <= 1; "
        f"a string carries tension only, the problem is no longer hyperbolic, Ex. 4.2)"
    )


def _check_slack(model, s_k, t, n_line, tangent=None):
    """Refuse a line whose tension reverses against the known line or between time nodes.

    In ``z = (v, n)`` the tension is ``|n| >= 0`` by construction, and
    ``p = V(|n|) n / |n|`` always has a stretch ``>= 1``; a slack or
    compressed string shows instead as ``n`` turning against the direction
    ``x_s`` had one space step (``tangent``, the known line) or one time step
    before: the signed tension has gone through zero.
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        N = np.linalg.norm(n_line, axis=1)
        before = n_line[:-1] / N[:-1, None]
        along_time = np.concatenate([[np.inf], np.einsum("ja,ja->j", n_line[1:], before)])
        along_time[1:][~(N[:-1] > 0)] = 0.0  # no direction a time step before: slack there already
        along_space = np.full(len(N), np.inf) if tangent is None else np.einsum("ja,ja->j", n_line, tangent)
    signed = np.minimum(along_time, along_space)
    bad = ~(signed > 0) | ~(N > 0)
    if np.any(bad):
        j = int(np.argmax(bad))
        raise _slack_error(model, s_k, t[j], min(signed[j], 0.0))


def _check_inversion(model, s_k, t, n_line):
    """A bar (``d = 1``) is hyperbolic for every stretch ``> 0`` only."""
    v = model.stretch_for_tension(n_line[:, 0])
    if np.any(~(v > 0)):
        j = int(np.argmax(~(v > 0)))
        raise CharacteristicsError(
            f"characteristics: the bar is inverted at s = {s_k:.4g} m, t = {t[j]:.4g} s (stretch {v[j]:.4g} <= 0)"
        )
