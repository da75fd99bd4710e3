"""The cascade planner of the cooperative transport (thesis Sec. 5.1, Ex. 5.3).

pose path of the rigid body -> servo equations (5.6) -> contact forces (5.8)
-> one space-time inverse problem per rope, with the attachment point's path
as servo constraint and the reaction of the contact force as prescribed end
force (Rem. 2.3) -> the applied force at each rope's top.

The body equations are algebraic once its motion is prescribed, so the four
rope problems are independent: they run through a
``concurrent.futures.Executor`` (a process pool by default, a
``dask.distributed`` cluster on request).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ffcontrol.errors import TransportError
from ffcontrol.executors import open_pool
from ffcontrol.plan_protocol import PlanMethods
from ffcontrol import trajectories as tr
from ffcontrol.transport_problem import ROPES
from ffcontrol.transport_statistics import TransportStats
from multibody.cosserat import RigidBody


@dataclass
class TransportPlan(PlanMethods):
    """Planned cooperative transport: the body's motion, its contact forces and four rope plans.

    Attributes
    ----------
    scene_name : str
        ``scene.name`` of the transport scene.
    t : ndarray (n_t + 1,)
        Time nodes [s].
    pose : ndarray (n_t + 1, 12)
        Prescribed ``(x, d1, d2, d3)`` of the body.
    contact : ndarray (n_t + 1, 4, 3)
        Forces the ropes apply to the body at its attachment points [N].
    stress : ndarray (n_t + 1, 6)
        Internal stress ``Lambda`` (components 11, 22, 33, 12, 13, 23).
    ropes : list of ffcontrol.planner.ContinuumPlan
        The four rope plans (``rope1`` .. ``rope4``).
    body : multibody.cosserat.RigidBody
        The transported body.
    trajectory : ffcontrol.trajectories.Trajectory
        The prescribed pose path (12 components).
    stats : ffcontrol.transport_statistics.TransportStats
        Run times, the executor, the stress kind, the least pull and the body's data
        (:meth:`~ffcontrol.transport_statistics.TransportStats.to_dict` without ``runtime_s`` is the
        ``body`` part of ``summary.json``).
    verification : ffcontrol.verify.Verification or None
        Set by :func:`ffcontrol.verify.verify`.
    problem : ffcontrol.transport_problem.TransportProblem
        The problem it solves (its body and ropes are what the forward check simulates).
    kind : str
        ``"transport"``.
    name : str
        ``"body"``.
    u : ndarray (n_t + 1, 12)
        Applied forces at the four rope tops, stacked; ``u_names`` names them.
    """

    scene_name: str
    t: np.ndarray
    pose: np.ndarray
    contact: np.ndarray
    stress: np.ndarray
    ropes: list
    body: RigidBody
    trajectory: object
    stats: TransportStats = None
    verification: object = None
    problem: object = None
    kind: str = "transport"
    name: str = "body"

    @property
    def u(self):
        """Applied forces at the four rope tops, side by side, shape (n_t + 1, 12) [N]."""
        return np.concatenate([r.u for r in self.ropes], axis=1)

    @property
    def u_names(self):
        """Names of the columns of :attr:`u` (``rope1.fx`` ...)."""
        return [n for r in self.ropes for n in r.u_names]

    def arrays(self):
        """Arrays for ``result.npz``: the body's (``body.*``) and every rope's."""
        out = {
            "t": self.t,
            "u": self.u,
            "u_names": np.array(self.u_names),
            "body.pose": self.pose,
            "body.contact": self.contact,
            "body.stress": self.stress,
            "body.attachments": self.body.attachments,
        }
        for r in self.ropes:
            out.update({k: v for k, v in r.arrays().items() if k not in ("t", "u", "u_names")})
        return out

    def summary(self):
        """Content of ``summary.json``: the body's statistics and one entry per rope."""
        st = self.stats
        out = {
            "scene": self.scene_name,
            "runtime_s": st.runtime_s,
            "newton_iterations": max(r.stats.newton.iterations for r in self.ropes),
            "unknowns": sum(r.stats.unknowns for r in self.ropes),
            "residual": max(r.stats.newton.residual for r in self.ropes),
            "units": "SI (m, s, kg, N)",
            "u_convention": "force applied by each actuator to the top (s = 0) of its rope, u = -n(0, t)",
            "body": {k: v for k, v in st.to_dict().items() if k != "runtime_s"},
            "subsystems": {r.name: r.subsystem_summary() for r in self.ropes},
        }
        if self.verification is not None:
            out["verification"] = self.verification.summary()
        return out


def _up(gravity):
    g = np.asarray(gravity, float)
    return -g / np.linalg.norm(g)


def optimal_stress(body, pose, acc, gravity, t, margin, cone_deg=None, smoothing=1.0):
    """Internal stress on the time grid that keeps every rope pulling (Rem. 5.1).

    Minimises ``sum |n|^2 + smoothing N sum |second difference of Lambda|^2`` (``N``
    time nodes) subject to ``n^k . up >= margin`` (and, if given, every ``n^k`` inside a cone
    of half angle ``cone_deg`` about up, as eight linear faces), a convex QP
    solved with OSQP through CasADi.  The contact forces are affine in
    ``Lambda`` (:meth:`RigidBody.contact_forces_affine`).

    Parameters
    ----------
    body : multibody.cosserat.RigidBody
        The transported body.
    pose, acc : ndarray (N, 12)
        The body's pose ``(x, d1, d2, d3)`` at the time nodes and its second time derivative.
    gravity : array_like, shape (3,)
        Gravitational acceleration [m/s^2]; "up" is against it.
    t : ndarray (N,)
        Time nodes [s].
    margin : float
        Least pull of every rope along up [N].
    cone_deg : float, optional
        Half angle of the cone about up that every contact force must stay in [deg].
    smoothing : float, optional
        Weight of the stress's second differences relative to the forces.

    Returns
    -------
    lam : ndarray (N, 6)
        Internal stress components (:data:`multibody.cosserat.STRESS_COMPONENTS`).

    Raises
    ------
    TransportError
        If no internal stress keeps all ropes taut (with the times and the
        missing force).
    """
    import scipy.sparse as sp

    N = len(t)
    up = _up(gravity)
    # the four pulls along 'up' add up to M (x'' - g) . up whatever the stress: a margin above a quarter of
    # that is infeasible, and is refused before OSQP spends its iterations finding out
    total = body.mass * (acc[:, :3] - np.asarray(gravity, float)) @ up
    j = int(np.argmin(total))
    if 4 * margin > total[j] + 1e-9 * max(1.0, margin):
        raise TransportError(
            f"stress.margin: no internal stress keeps all ropes pulling with stress.margin = "
            f"{margin:g} N: the motion leaves the four ropes {total[j]:.4g} N of pull along 'up' "
            f"at t = {t[j]:.4g} s, so one of them misses it by at least {margin - total[j] / 4:.3g} N "
            f"(lower the margin or slow the maneuver)"
        )
    n0, dn = body.contact_forces_affine(pose, acc, gravity)
    nv, n_slack = 6 * N, 4 * N
    # contact forces as an affine map of lam: n = A_f lam + b_f (block diagonal in time)
    A_f = sp.block_diag([dn[j].reshape(6, 12).T for j in range(N)], format="csr")
    b_f = n0.reshape(-1)
    # second differences of lam in time
    D2 = sp.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(N - 2, N))
    D = sp.kron(D2, sp.identity(6), format="csr")
    weight = smoothing * N  # smoothness matters as much as the forces on any grid
    big = 1e6
    H = sp.block_diag([2 * (A_f.T @ A_f + weight * D.T @ D), 2 * big * sp.identity(n_slack)], format="csc")
    g = np.concatenate([2 * A_f.T @ b_f, np.zeros(n_slack)])

    def along(direction):
        """Rows giving direction . n^k for every rope and time."""
        return sp.kron(sp.identity(n_slack), np.asarray(direction, float)[None, :], format="csr")

    # every rope pulls: up . n + s >= margin, s >= 0 (slack s reports infeasibility)
    Up = along(up)
    blocks = [sp.hstack([Up @ A_f, sp.identity(n_slack)])]
    lb, ub = [margin - Up @ b_f], [np.full(n_slack, np.inf)]
    if cone_deg is not None:
        tan = np.tan(np.radians(cone_deg))
        e1 = np.cross(up, [1.0, 0, 0]) if abs(up[0]) < 0.9 else np.cross(up, [0, 1.0, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(up, e1)
        for a in np.arange(8) * np.pi / 4:  # eight faces of a pyramid inside the cone
            C = along(tan * up - (np.cos(a) * e1 + np.sin(a) * e2))
            blocks.append(sp.hstack([C @ A_f, tan * sp.identity(n_slack)]))
            lb.append(-(C @ b_f))
            ub.append(np.full(n_slack, np.inf))
    blocks.append(sp.hstack([sp.csr_matrix((n_slack, nv)), sp.identity(n_slack)]))
    lb.append(np.zeros(n_slack))
    ub.append(np.full(n_slack, np.inf))
    A = sp.vstack(blocks, format="csc")
    lba, uba = np.concatenate(lb), np.minimum(np.concatenate(ub), 1e20)
    Hd, Ad = ca.DM(H), ca.DM(A)
    solver = ca.conic(
        "stress",
        "osqp",
        {"h": Hd.sparsity(), "a": Ad.sparsity()},
        {
            "osqp": {"verbose": False, "eps_abs": 1e-8, "eps_rel": 1e-8, "max_iter": 100000, "polish": True},
            "error_on_fail": False,
        },
    )
    sol = solver(h=Hd, g=ca.DM(g), a=Ad, lba=ca.DM(lba), uba=ca.DM(uba))
    x = np.asarray(sol["x"]).ravel()
    lam, slack = x[:nv].reshape(N, 6), x[nv:].reshape(N, 4)
    worst = float(slack.max())
    if worst > 1e-4 * max(1.0, margin):
        j, k = np.unravel_index(np.argmax(slack), slack.shape)
        raise TransportError(
            f"stress.kind: no internal stress keeps all ropes pulling with stress.margin = "
            f"{margin:g} N: rope {k + 1} misses it by {worst:.3g} N at t = {t[j]:.4g} s "
            f"(lower the margin, widen the cone or slow the maneuver)"
        )
    return lam


def _stress_expression(t_sym, times, lam):
    """``Lambda(t)`` through the grid values: a cubic spline, so the end forces keep AD derivatives."""
    tc = ca.fmin(ca.fmax(t_sym, times[0]), times[-1])
    return ca.vertcat(*[ca.interpolant(f"lambda{c}", "bspline", [times], lam[:, c])(tc) for c in range(6)])


def body_expressions(body, pose_traj, lam_expr, gravity):
    """Contact forces (5.8) and attachment paths as CasADi expressions of the pose's time symbol.

    Parameters
    ----------
    body : multibody.cosserat.RigidBody
        The transported body.
    pose_traj : ffcontrol.trajectories.Trajectory
        The pose path ``(x, d1, d2, d3)``; its time symbol ``t`` is the variable of the results.
    lam_expr : casadi.SX or casadi.DM, shape (6,)
        Internal stress components as an expression of the same time symbol (or constant).
    gravity : array_like, shape (3,)
        Gravitational acceleration [m/s^2].

    Returns
    -------
    forces : list of 4 casadi.SX, shape (3,)
        Forces ``n^k`` the ropes apply to the body [N].
    points : list of 4 casadi.SX, shape (3,)
        World positions of the attachment points [m].
    """
    t = pose_traj.t
    g = pose_traj.expr
    acc = ca.jacobian(ca.jacobian(g, t), t)
    d = [g[3 + 3 * i : 6 + 3 * i] for i in range(3)]
    a = [acc[3 + 3 * i : 6 + 3 * i] for i in range(3)]
    L = lam_expr
    Lm = [[L[0], L[3], L[4]], [L[3], L[1], L[5]], [L[4], L[5], L[2]]]
    E = body.euler
    f = [body.mass * acc[:3] - body.mass * ca.DM(gravity)]
    for i in range(3):
        f.append(sum(E[i, j] * a[j] for j in range(3)) + sum(Lm[i][j] * d[j] for j in range(3)))
    fbar = ca.vertcat(*f)
    n = ca.mtimes(ca.DM(body.Q), fbar)
    forces = [n[3 * k : 3 * k + 3] for k in range(4)]
    points = [g[:3] + sum(body.attachments[k, i] * d[i] for i in range(3)) for k in range(4)]
    return forces, points


def rope_problem(problem, k, attachment, end_force):
    """The inverse problem of rope ``k`` (1..4): the transport's rope data, its end on the body's
    attachment point and loaded by the reaction of the contact force.

    Parameters
    ----------
    problem : ffcontrol.transport_problem.TransportProblem
        The transport (its rope data, gravity, time window and solver options).
    k : int
        Number of the rope, 1 to 4; the rope is called ``<rope.name>{k}`` (``rope1`` ...).
    attachment : ffcontrol.trajectories.Trajectory
        The path of the attachment point, which the rope's end ``s = L`` follows [m].
    end_force : ffcontrol.trajectories.Trajectory
        Force of the body on the rope's end ``s = L`` [N].

    Returns
    -------
    ffcontrol.problem.ContinuumProblem
        Solved with the transport's :class:`~ffcontrol.problem.SolverOptions`, its method included.
    """
    from ffcontrol.kinds.rope import KIND as ROPE
    from ffcontrol.problem import ContinuumProblem, GivenPath
    from flexible.models.base import EndCondition

    name = f"{problem.rope.name}{k}"
    every = (0, 1, 2)
    return ContinuumProblem(
        kind=ROPE.name,
        name=name,
        scene_name=f"{problem.scene_name}_{name}",
        model=problem.rope.model(problem.gravity, EndCondition("force", force=end_force)),
        elements=problem.rope.elements,
        t_start=problem.t_start,
        t_end=problem.t_end,
        time_elements=problem.time_elements,
        path=GivenPath(attachment),
        start=tuple(attachment.position(np.array([problem.t_start]))[0]),
        servo_components=every,
        actuated_components=every,
        equilibrium={"anchor": None, "direction": None},
        solver=problem.solver,
    )


def _solve_rope(problem):
    """One rope's inverse problem (top level, so process pools can pickle it)."""
    from ffcontrol.planner import plan_problem

    return plan_problem(problem)


def prepare_transport(problem):
    """Everything before the rope solves: pose, internal stress, contact forces, rope jobs.

    Parameters
    ----------
    problem : ffcontrol.transport_problem.TransportProblem
        The transport (:func:`ffcontrol.transport_problem.from_scene` makes one of a scene).

    Returns
    -------
    dict
        ``body``, ``pose_traj``, ``times``, ``pose``, ``stress`` (grid values), ``contact``
        (N, 4, 3), ``jobs`` (one :class:`~ffcontrol.problem.ContinuumProblem` per rope) and ``up`` (the unit
        vector against gravity).

    Raises
    ------
    TransportError, ValueError
        As :func:`plan_transport`.
    """
    body, pose_traj, opts = problem.body, problem.pose, problem.stress
    if pose_traj.dim != 12:
        raise ValueError(f"a pose path has 12 components (x, d1, d2, d3), got {pose_traj.dim}")
    gravity = np.asarray(problem.gravity, float)
    times = np.linspace(problem.t_start, problem.t_end, problem.time_elements + 1)
    pose, _, acc = pose_traj.evaluate(times)
    R = pose[:, 3:].reshape(-1, 3, 3)
    if np.max(np.abs(R @ R.transpose(0, 2, 1) - np.eye(3))) > 1e-8:
        raise ValueError("the directors of the pose path are not orthonormal")
    if opts.trajectory is not None:
        stress = opts.trajectory
        if stress.dim != 6:
            raise ValueError(f"an internal stress has 6 components, got {stress.dim}")
        lam_grid = stress.position(times)
        # the stress enters the body expressions in the pose's time symbol
        lam_expr = ca.Function("lam", [stress.t], [stress.expr])(pose_traj.t)
    elif opts.kind == "optimal":
        lam_grid = optimal_stress(body, pose, acc, gravity, times, opts.margin, opts.cone, opts.smoothing)
        lam_expr = _stress_expression(pose_traj.t, times, lam_grid)
    else:
        lam_grid = np.tile(opts.components, (len(times), 1))
        lam_expr = ca.DM(list(opts.components))
    forces, points = body_expressions(body, pose_traj, lam_expr, gravity)
    up = _up(gravity)
    jobs, contact = [], []
    for k in range(ROPES):
        n_k = tr.Trajectory(forces[k], pose_traj.t, t0=pose_traj.t0, tf=pose_traj.tf, name=f"contact force {k + 1}")
        p_k = tr.Trajectory(points[k], pose_traj.t, t0=pose_traj.t0, tf=pose_traj.tf, name=f"attachment {k + 1}")
        n_samples = n_k.position(times)
        contact.append(n_samples)
        pull = n_samples @ up
        if pull.min() <= 0:
            j = int(np.argmin(pull))
            raise TransportError(
                f"stress.lambda: rope {k + 1} would have to push the body at t = {times[j]:.4g} s (its pull along "
                f"'up' is {pull[j]:.3g} N); a rope only pulls: choose another stress.lambda or stress.kind = optimal"
            )
        eta = tr.Trajectory(-forces[k], pose_traj.t, t0=pose_traj.t0, tf=pose_traj.tf, name=f"end force {k + 1}")
        jobs.append(rope_problem(problem, k + 1, p_k, eta))
    return dict(
        body=body,
        pose_traj=pose_traj,
        times=times,
        pose=pose,
        stress=lam_grid,
        contact=np.stack(contact, axis=1),
        jobs=jobs,
        up=up,
    )


def plan_transport(problem):
    """Plan a cooperative transport.

    Parameters
    ----------
    problem : ffcontrol.transport_problem.TransportProblem
        The transport: :func:`ffcontrol.transport_problem.from_scene` makes it of a scene (``scene.kind =
        "transport"``), with any pose path, a prescribed ``Lambda(t)``, workers or an executor given in
        Python; the pose's directors must stay orthonormal.

    Returns
    -------
    TransportPlan

    Raises
    ------
    TransportError
        No internal stress that keeps the ropes taut, a rope that would have to push.
    ffcontrol.planner.PlanError
        A rope problem fails its checks (it names the rope), or the plan cannot fit in memory.
    ffcontrol.scene.SceneError
        The dask scheduler does not answer within the executor's timeout.
    """
    t_wall = time.perf_counter()

    require_fits(problem)  # from the mesh sizes, before anything is built
    # the executor first: an unreachable dask scheduler is refused before any work
    pool, how, close = open_pool(problem.executor, jobs=ROPES)
    try:
        prep = prepare_transport(problem)
        jobs, up = prep["jobs"], prep["up"]
        t_ropes = time.perf_counter()
        ropes = [_solve_rope(j) for j in jobs] if pool is None else list(pool.map(_solve_rope, jobs))
    finally:
        close()
    t_done = time.perf_counter()
    contact = prep["contact"]
    stats = TransportStats(
        runtime_s=t_done - t_wall,
        body_s=t_ropes - t_wall,
        ropes_s=t_done - t_ropes,
        executor=how,
        stress_kind=problem.stress.kind,
        min_pull_N=float((contact @ up).min()),
        mass=prep["body"].mass,
        euler_tensor=prep["body"].euler.tolist(),
    )
    return TransportPlan(
        scene_name=problem.scene_name,
        t=prep["times"],
        pose=prep["pose"],
        contact=contact,
        stress=prep["stress"],
        ropes=ropes,
        body=prep["body"],
        trajectory=prep["pose_traj"],
        stats=stats,
        problem=problem,
    )


def require_fits(problem, available=None, out=None):
    """Refuse a transport that cannot fit in memory, from its mesh sizes alone; warn when it might not.

    Parameters
    ----------
    problem : ffcontrol.transport_problem.TransportProblem
    available : int, optional
        Bytes available (default :func:`ffcontrol.memory.available_bytes`).
    out : file, optional
        Where to write the warning line; default a :class:`~ffcontrol.memory.MemoryWarning`.

    Returns
    -------
    ffcontrol.memory.MemoryEstimate
        Its ``key`` is the mesh key whose doubling grows the estimate most, as for a scene.

    Raises
    ------
    ffcontrol.errors.PlanError
        As :func:`ffcontrol.memory.require_fits`.
    """
    from ffcontrol.memory import footprint_estimate, require_estimate_fits

    sizes = {"rope.elements": problem.rope.elements, "time.elements": problem.time_elements}
    from ffcontrol.transport_problem import footprint, resized

    est = footprint_estimate(lambda changes: footprint(resized(problem, changes)), sizes)
    return require_estimate_fits(est, available, out)
