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

The pieces of the march: :mod:`flexible.moc_lines` (the material and the
known lines), :mod:`flexible.moc_newton` (Newton on a new line) and
:mod:`flexible.moc_checks` (the refusals); this module, the entry point,
also gives their error, :class:`CharacteristicsError`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from flexible.moc_checks import (
    CharacteristicsError,
    _check_inversion,
    _check_slack,
    _directions,
    _slack_error,
)
from flexible.moc_lines import _Line, _Material, _rest_forces, _servo_data, _ServoLine
from flexible.moc_newton import _LineSolver, _NewtonFailure

__all__ = ["CharacteristicsError", "MOCResult", "solve_characteristics"]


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


def _uniform(a, name):
    a = np.asarray(a, float)
    if a.ndim != 1 or len(a) < 2 or not np.all(np.diff(a) > 0):
        raise ValueError(f"{name} must be an increasing 1-D array of at least two nodes")
    h = (a[-1] - a[0]) / (len(a) - 1)
    if np.max(np.abs(np.diff(a) - h)) > 1e-9 * h:
        raise ValueError(f"{name} must be uniform")
    return a, h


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
