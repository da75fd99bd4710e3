"""Plans of the discrete examples of thesis Ch. 3: the overhead crane and the oscillator on a carriage.

They are not flexible, but they show in two or three coordinates what
Ch. 3 says about every semi-discrete model: the realisation of the servo
constraint (Tab. 3.1) decides the index of the DAE and whether internal
dynamics remain.  The planners solve the typed problems of
:mod:`ffcontrol.discrete_problem` (:func:`plan_crane`, :func:`plan_carriage`).  Each plan

* computes the actuation **exactly** from the prescribed path and its
  derivatives by AD — the crane's flat inverse (:func:`multibody.crane.inverse`),
  the carriage's normal-form inverse (:func:`flexible.sequential.normal_form.linear_inverse`);
* repeats it by the **sequential route**, BDF2 on the servo-constrained DAE
  (:func:`flexible.sequential.bdf.bdf_dae`): for the crane in redundant coordinates
  both as it stands (index 5) and reduced by minimal extension (Ex. 3.22,
  index 3); for the carriage on (3.56) with the servo constraint;
* reports the realisation class, the index and the internal dynamics;
* is verified (``--verify``) by a forward integration of its equations in
  other coordinates, driven by the actuation interpolated in time (the
  crane in generalised coordinates ``(s, l, phi)``, the carriage in
  ``(x_1, s)``), and the tracking error of the prescribed point.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ffcontrol.plan_protocol import PlanMethods
from ffcontrol import trajectories as tr
from ffcontrol.discrete_statistics import (
    CarriageStats,
    CraneRealisation,
    CraneStats,
    Realisation,
    SequentialRoute,
    TimedValue,
)
from ffcontrol.errors import PlanError


@dataclass
class DiscretePlan(PlanMethods):
    """Planned actuation of a crane or a carriage.

    Attributes
    ----------
    kind : {"crane", "carriage"}
        The system; also the plan's :attr:`name`.
    scene_name : str
        The problem's ``scene_name`` (``scene.name`` of its scene).
    t : ndarray (N,)
        Time nodes [s].
    q : ndarray (N, n)
        Coordinates named by ``q_names`` (world frame, y up).
    q_names : list of str
        ``["s", "l", "phi", "x", "y"]`` for the crane, ``["x1", "s", "x2"]`` for the carriage.
    u : ndarray (N, m)
        Actuation named by ``u_names``: the crane's force on the trolley [N]
        and torque on the pulley [N m] (positive winds the rope up), the
        carriage's horizontal force [N].
    u_names : list of str
        Names of the columns of ``u`` (``crane.F``, ``crane.M``; ``carriage.F``).
    u_sequential : dict
        Actuation of each sequential route that ran (name -> (N, m) array).
    gamma : ndarray (N, d)
        Prescribed position of the tracked point.
    trajectory : ffcontrol.trajectories.Trajectory
        The prescribed path, world frame.
    stats : ffcontrol.discrete_statistics.CraneStats or ffcontrol.discrete_statistics.CarriageStats
        Realisation class, index, sequential routes, peaks and run time (its ``to_dict`` is the plan's part
        of ``summary.json``).
    verification : ffcontrol.verify.Verification or None
        Set by :func:`ffcontrol.verify.verify`.
    problem : ffcontrol.discrete_problem.CraneProblem or ffcontrol.discrete_problem.CarriageProblem
        The problem it solves (its parameters are what the forward check simulates).
    """

    kind: str
    scene_name: str
    t: np.ndarray
    q: np.ndarray
    q_names: list
    u: np.ndarray
    u_names: list
    u_sequential: dict
    gamma: np.ndarray
    trajectory: object
    stats: CraneStats | CarriageStats = None
    verification: object = None
    problem: object = None

    @property
    def name(self):
        """The plan's name: its kind, ``"crane"`` or ``"carriage"``."""
        return self.kind

    def arrays(self):
        """Arrays for ``result.npz``."""
        out = {
            "t": self.t,
            "u": self.u,
            "u_names": np.array(self.u_names),
            "gamma": self.gamma,
            f"{self.kind}.q": self.q,
            f"{self.kind}.q_names": np.array(self.q_names),
        }
        out.update({f"{self.kind}.u_{k}": v for k, v in self.u_sequential.items()})
        return out

    def summary(self):
        """Content of ``summary.json``."""
        out = {
            "scene": self.scene_name,
            "kind": self.kind,
            "runtime_s": self.stats.runtime_s,
            "units": "SI (m, s, kg, N, rad)",
            **{k: v for k, v in self.stats.to_dict().items() if k != "runtime_s"},
        }
        if self.verification is not None:
            out["verification"] = self.verification.summary()
        return out


def _at_rest_at_start(traj, t):
    _, v, a = traj.evaluate(t[:1])
    if np.abs(v).max() > 1e-9 or np.abs(a).max() > 1e-9:
        raise PlanError(
            f"trajectory.t0: the system starts at rest at time.start = {t[0]:g} s, so the motion "
            f"must start there or later (velocity {np.abs(v).max():.3g} m/s at time.start)"
        )


def _sequential(residual, n_q, n_w, t, q0, w_exact, columns, index, method="bdf2", degree=None):
    """Run a route on a DAE of index ``index``: ``"bdf2"``, ``"cg"`` (the continuous Galerkin method of
    Rem. 4.21) or ``"dg"`` (the discontinuous one of Rem. 4.22, of ``degree``); its actuation and its
    record (None and why it failed)."""
    from flexible.sequential.bdf import DAEError, bdf_dae
    from flexible.sequential.continuous_galerkin import continuous_galerkin
    from flexible.sequential.discontinuous_galerkin import discontinuous_galerkin

    solver = {"bdf2": bdf_dae, "cg": continuous_galerkin, "dg": discontinuous_galerkin}[method]
    extra = {} if degree is None else {"degree": degree}
    try:
        _, w, info = solver(residual, n_q, n_w, t, q0, w0=w_exact[0], **extra)
    except DAEError as exc:
        return None, SequentialRoute(index=index, failed=str(exc))
    u = w[:, columns]
    exact = w_exact[:, columns]
    diff = np.abs(u - exact).max(axis=0) / np.maximum(np.abs(exact).max(axis=0), 1e-300)
    return u, SequentialRoute(
        index=index,
        max_relative_difference=diff.tolist(),
        step_condition=info.get("step_condition"),
        newton_iterations=info["iterations"],
        runtime_s=info["runtime_s"],
        degree=info.get("degree"),
    )


def _chosen(problem, exact, u_sequential, route, record):
    """The actuation of the problem's method: the exact inverse, or the route ``route`` of
    ``u_sequential`` (``record`` its record); the exact inverse joins the routes when it is not the
    plan's own."""
    if problem.method == "exact":
        return exact
    if u_sequential.get(route) is None:
        raise PlanError(f"solver.method: {problem.method!r} failed on this grid: {record.failed}")
    u_sequential["exact"] = exact
    return u_sequential[route]


def _dg_degree(problem, index):
    """The discontinuous Galerkin method's degree: the problem's, or the index (order 2); a degree too
    low for the actuation to converge is refused."""
    from flexible.sequential.discontinuous_galerkin import lowest_degree

    degree = index if problem.degree is None else problem.degree
    if degree < lowest_degree(index):
        raise PlanError(
            f"solver.degree: the discontinuous Galerkin method's actuation converges at order degree + 2 - "
            f"index; on these index-{index} equations it needs degree >= {lowest_degree(index)} (got {degree})"
        )
    return degree


def _z_down(traj):
    """The world path ``(x, y)`` as the thesis's ``(x, z)`` with ``z = -y`` pointing down."""
    return tr.Trajectory(ca.vertcat(traj.expr[0], -traj.expr[1]), traj.t, t0=traj.t0, tf=traj.tf, name=traj.name)


def plan_crane(problem):
    """Actuation of the overhead crane (Ex. 3.17) that moves its load along the problem's path.

    Parameters
    ----------
    problem : ffcontrol.discrete_problem.CraneProblem
        The crane's parameters, the load's path in world coordinates (the rail is the x axis, y up,
        the load below the rail) and the time window.

    Returns
    -------
    DiscretePlan
        ``q = (s, l, phi, x, y)``; ``u = (F, M)``; ``stats`` has the
        realisation class in both coordinate sets, the index, and the
        sequential routes' differences to the flat inverse.

    Raises
    ------
    PlanError
        The rope goes slack, the load reaches the rail, or the motion starts
        before the time window.
    """
    from multibody import crane

    t_wall = time.perf_counter()
    p = problem.parameters
    t = problem.grid()
    world = problem.trajectory
    _at_rest_at_start(world, t)
    path = _z_down(world)
    try:
        r = crane.inverse(path, t, p)
    except ValueError as exc:
        raise PlanError(str(exc)) from None
    gamma = world.position(t)
    w_exact = np.column_stack([r["lam"], r["F"], r["M"]])
    q0 = np.array([r["s"][0], r["l"][0], gamma[0, 0], -gamma[0, 1]])
    seq, u_seq = {}, {}
    chosen = (None, None)  # the actuation's key and record of the scene's method (none: the exact inverse)
    for name, extended in (("minimal_extension", True), ("index5", False)):
        R, na = crane.extended_residual(path, p, extended=extended)
        w_ref = np.column_stack([w_exact, np.zeros((len(t), na - 3))]) if extended else w_exact
        if extended:
            w_ref[:, 3:] = path.acceleration(t)
        index = 3 if extended else r["index"]
        # each route: its record in stats.sequential, its actuation's key (crane.u_<key>), method, degree
        routes = [(name, "bdf2_" + name, "bdf2", None)]
        if not extended:  # the global Galerkin method in time on the index-5 original
            routes.append(("cg_index5", "cg_index5", "cg", None))
        elif problem.method == "dg":  # and the discontinuous one on the minimal extension
            routes.append(("dg_minimal_extension", "dg_minimal_extension", "dg", _dg_degree(problem, index)))
        for record, key, method, degree in routes:
            u, seq[record] = _sequential(R, 4, na, t, q0, w_ref, [1, 2], index, method=method, degree=degree)
            if u is not None:
                u_seq[key] = u
            if method == problem.method and (method != "bdf2" or extended):  # BDF2 plans on the extension
                chosen = (key, seq[record])
    u = _chosen(problem, np.column_stack([r["F"], r["M"]]), u_seq, *chosen)
    realisation = {}
    for coords in ("redundant", "generalised"):
        rank, cls = crane.realisation(coords, q=[r["s"][0], r["l"][0], r["phi"][0]], p=p)
        realisation[coords] = Realisation(rank=rank, of=2, class_=cls)
    tension = r["lam"] * r["l"]
    stats = CraneStats(
        realisation=CraneRealisation(**realisation),
        index=r["index"],
        derivatives_of_path=r["derivatives"],
        reduced_index=3,
        sequential=seq,
        method=problem.method,
        time_steps=len(t) - 1,
        rope_tension_min_N=TimedValue(value=float(tension.min()), t=float(t[np.argmin(tension)])),
        peak_force_N=float(np.abs(r["F"]).max()),
        peak_torque_Nm=float(np.abs(r["M"]).max()),
        parameters=p,
        runtime_s=time.perf_counter() - t_wall,
    )
    q = np.column_stack([r["s"], r["l"], r["phi"], gamma])
    return DiscretePlan(
        kind="crane",
        scene_name=problem.scene_name,
        t=t,
        q=q,
        q_names=["s", "l", "phi", "x", "y"],
        u=u,
        u_names=["crane.F", "crane.M"],
        u_sequential=u_seq,
        gamma=gamma,
        trajectory=world,
        stats=stats,
        problem=problem,
    )


def plan_carriage(problem):
    """Force on the carriage of Ex. 3.15 that moves the oscillator's mass along a prescribed horizontal path.

    Parameters
    ----------
    problem : ffcontrol.discrete_problem.CarriageProblem
        The oscillator's parameters, the mass's horizontal path (world frame) and the time window.

    Returns
    -------
    DiscretePlan
        ``q = (x_1, s, x_2)`` (carriage, spring stretch, tracked mass); ``u = (F,)``.

    Raises
    ------
    PlanError
        The motion starts before the time window, the time steps are too long for the
        internal dynamics, or the actuation is not finite on the time grid.
    """
    from flexible.sequential.diagnostics import diagnose
    from flexible.sequential.normal_form import linear_inverse

    t_wall = time.perf_counter()
    t = problem.grid()
    world = problem.trajectory
    _at_rest_at_start(world, t)
    x_rest = float(world.position(t[:1])[0, 0])
    M, K, B, H = problem.parameters.matrices()
    relative = world.shifted([-x_rest])
    d = diagnose(M, K, B, H)
    # the internal dynamics are integrated by RK4 in 8 steps per time step: stable for |zero| h / 8 < 2.8
    h, fastest = float(t[1] - t[0]), max((abs(z) for z in d.zeros), default=0.0)
    if fastest * h / 8 > 2.5:
        raise PlanError(
            f"time.elements: time steps of {h:.4g} s are too long for the carriage's internal dynamics "
            f"(zeros up to {fastest:.4g} rad/s): use at least "
            f"{int(np.ceil(fastest * (t[-1] - t[0]) / 20))} time elements"
        )
    f, q, info = linear_inverse(M, K, B, H, relative, t)
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(q))):
        raise PlanError(
            "time.elements: the carriage's actuation is not finite on this time grid; use more time elements"
        )
    tt, qs, qd, qa, w = (ca.SX.sym(n, k) for n, k in (("t", 1), ("q", 2), ("qd", 2), ("qa", 2), ("w", 1)))
    g = ca.substitute(relative.expr[0], relative.t, tt)
    R = ca.Function(
        "carriage_dae",
        [tt, qs, qd, qa, w],
        [ca.vertcat(ca.DM(M) @ qa + ca.DM(K) @ qs - ca.DM(B.T) @ w, ca.DM(H) @ qs - g)],
    )
    routes = [("bdf2", None), ("cg", None)] + ([("dg", _dg_degree(problem, d.index))] if problem.method == "dg" else [])
    seq, u_seq = {}, {}
    for method, degree in routes:
        u, seq[method] = _sequential(R, 2, 1, t, np.zeros(2), f[:, None], [0], d.index, method=method, degree=degree)
        if u is not None:
            u_seq[method] = u
    u = _chosen(problem, f[:, None], u_seq, problem.method, seq.get(problem.method))
    zeros = [[float(z.real), float(z.imag)] for z in d.zeros]
    stats = CarriageStats(
        realisation=Realisation(rank=d.rank, of=1, class_=d.realisation, norm_P=float(np.abs(d.P).max())),
        index=d.index,
        relative_degree=d.relative_degree,
        internal_dynamics=d.internal_dynamics,
        internal_dynamics_size=info["internal_dynamics_size"],
        zeros=zeros,
        derivatives_of_path=info["derivatives"],
        sequential=seq,
        method=problem.method,
        time_steps=len(t) - 1,
        peak_force_N=float(np.abs(f).max()),
        angle_rad=problem.parameters.angle,
        runtime_s=time.perf_counter() - t_wall,
    )
    x1 = q[:, 0] + x_rest
    gamma = world.position(t)
    return DiscretePlan(
        kind="carriage",
        scene_name=problem.scene_name,
        t=t,
        q=np.column_stack([x1, q[:, 1], gamma[:, 0]]),
        q_names=["x1", "s", "x2"],
        u=u,
        u_names=["carriage.F"],
        u_sequential=u_seq,
        gamma=gamma,
        trajectory=world,
        stats=stats,
        problem=problem,
    )


def _path_length(points):
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


def _driven_rk4(ode, y0, t, u, substeps):
    """Integrate ``y' = ode(y, u(t))`` with ``u`` linear between the nodes ``t``: RK4, ``substeps`` per interval.

    One CasADi ``mapaccum`` runs all intervals in a single call; the states at the nodes are returned.
    """
    n_y, n_u = len(y0), u.shape[1]
    y, ua, ub, h = ca.SX.sym("y", n_y), ca.SX.sym("ua", n_u), ca.SX.sym("ub", n_u), ca.SX.sym("h")
    yk = y
    for j in range(substeps):
        th0, th1 = j / substeps, (j + 1) / substeps
        dt = h / substeps

        def uu(th):
            return ua + th * (ub - ua)

        k1 = ode(yk, uu(th0))
        k2 = ode(yk + dt / 2 * k1, uu((th0 + th1) / 2))
        k3 = ode(yk + dt / 2 * k2, uu((th0 + th1) / 2))
        k4 = ode(yk + dt * k3, uu(th1))
        yk = yk + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    step = ca.Function("step", [y, ua, ub, h], [yk])
    N = len(t) - 1
    run = step.mapaccum("run", N)
    Y = np.asarray(run(np.asarray(y0, float), u[:-1].T, u[1:].T, np.diff(t)[None, :]))
    return np.vstack([np.asarray(y0, float)[None, :], Y.T])


def _verification(result, options, ode, y0, model, simulated_point, size):
    """Forward integration driven by the plan's actuation (linear in time), in other coordinates than the plan's.

    RK4 with ``options.steps`` steps over the window (default four per time element of the plan's
    problem), the actuation linear between the plan's nodes; ``simulated_point`` maps the states to
    the tracked point.
    """
    from ffcontrol.verify.options import VerifyOptions
    from ffcontrol.verify.result import Verification

    t_wall = time.perf_counter()
    n = (options or VerifyOptions()).steps_or(4 * result.problem.time_elements)
    substeps = max(1, -(-n // (len(result.t) - 1)))
    Y = _driven_rk4(ode, y0, result.t, result.u, substeps)
    if not np.all(np.isfinite(Y)):
        bad = int(np.argmax(~np.all(np.isfinite(Y), axis=1)))
        raise RuntimeError(f"the forward integration became non-finite at t = {result.t[bad]:.4g} s")
    simulated = simulated_point(Y)
    prescribed = result.trajectory.position(result.t)
    error = np.linalg.norm(simulated - prescribed, axis=1)
    return Verification(
        t=result.t.copy(),
        prescribed=prescribed,
        simulated=simulated,
        error=error,
        distance=_path_length(prescribed),
        runtime_s=time.perf_counter() - t_wall,
        size=size,
        settings={
            "model": model,
            "integrator": f"RK4, {substeps} steps per time node interval",
            "steps": substeps * (len(result.t) - 1),
            "elements": 0,
            "actuation": "linear between the plan's time nodes",
        },
    )


def verify_crane(result, options=None):
    """The crane's plan driven forward in generalised coordinates (s, l, phi).

    Parameters
    ----------
    result : DiscretePlan
        A crane plan; its problem's parameters are simulated.
    options : ffcontrol.verify.options.VerifyOptions, optional
        ``steps``: RK4 steps over the window, default four per time element.

    Returns
    -------
    ffcontrol.verify.Verification
        The load's simulated path against the prescribed one; the size is the rope length
        at the start.

    Raises
    ------
    RuntimeError
        The integration became non-finite.
    """
    from multibody.crane import generalised_model

    p = result.problem.parameters
    Mf, rest, load, _ = generalised_model(p)

    def ode(y, u):
        return ca.vertcat(y[3:], ca.solve(Mf(y[:3]), rest(y[:3], y[3:]) + ca.vertcat(u[0], u[1] / p.pulley_radius, 0)))

    def point(Y):
        xz = np.asarray(load.map(len(Y))(Y[:, :3].T)).T
        return np.column_stack([xz[:, 0], -xz[:, 1]])

    y0 = np.concatenate([result.q[0, :3], np.zeros(3)])
    # relative to the crane's rope length at the start
    return _verification(
        result,
        options,
        ode,
        y0,
        "crane in generalised coordinates (s, l, phi), Lagrange equations of (3.32) by CasADi AD",
        point,
        float(result.q[0, 1]),
    )


def verify_carriage(result, options=None):
    """The carriage's plan driven forward in the coordinates (x_1, s) of (3.56).

    Parameters
    ----------
    result : DiscretePlan
        A carriage plan; its problem's parameters are simulated.
    options : ffcontrol.verify.options.VerifyOptions, optional
        ``steps``: RK4 steps over the window, default four per time element.

    Returns
    -------
    ffcontrol.verify.Verification
        The tracked mass's simulated horizontal position against the prescribed one.

    Raises
    ------
    RuntimeError
        The integration became non-finite.
    """
    M, K, B, H = result.problem.parameters.matrices()
    Mi, Bc, Kc = ca.DM(np.linalg.inv(M)), ca.DM(B[0]), ca.DM(K)

    def ode(y, u):
        return ca.vertcat(y[2:], Mi @ (Bc * u[0] - Kc @ y[:2]))

    y0 = np.array([result.q[0, 0], 0.0, 0.0, 0.0])
    # the carriage has no length of its own: the error is relative to the distance travelled
    return _verification(
        result,
        options,
        ode,
        y0,
        "carriage (3.56) in (x_1, s)",
        lambda Y: (Y[:, 0] + H[0, 1] * Y[:, 1])[:, None],
        0.0,
    )
