"""The planner: scene -> checks -> space-time solve -> checked plan -> result files.

For a rope this is: static equilibrium (initial state and Newton's start),
causality and hyperbolicity checks with the numbers, the space-time inverse
solve (4.80)-(4.85), the slack check of the solution, and the results in the
sign convention of the project (the *applied* actuation ``u = -n(0, t)``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ffcontrol.plan_protocol import PlanMethods
from ffcontrol import kinds, problem
from flexible.analytic import bar_actuation
from flexible.models.string import String
from flexible.semidiscrete import static_equilibrium, EquilibriumError
from flexible.spacetime import (
    SpaceTimeMesh,
    SpaceTimeSystem,
    newton,
    NewtonError,
)
from flexible.spacetime.newton import SingularBlockError
from flexible.spacetime.recursive import SpaceStepping, contact_forces
from flexible.waves import element_wave_speeds, march_amplification, travel_time

from ffcontrol.continuum_checks import MAX_AMPLIFICATION, check_stretch, element_measure, mesh_message
from ffcontrol.statistics import (
    Amplification,
    ContinuumStats,
    EquilibriumStats,
    Extremum,
    MeshStats,
    NewtonStats,
    SpeedRange,
)
from ffcontrol.errors import PlanError  # noqa: E402,F401  (planner.PlanError is part of its API)


@dataclass
class ContinuumPlan(PlanMethods):
    """Solved inverse dynamics of one continuum (a rope or a planar beam).

    Attributes
    ----------
    name, scene_name : str
    t : ndarray (n_t + 1,)
        Time nodes [s].
    s : ndarray (n_s + 1,)
        Arc-length nodes [m].
    x, v : ndarray (n_t + 1, n_s + 1, m)
        Nodal fields and their rates: positions [m] (a beam adds the
        cross-section angle [rad]) and velocities.
    u : ndarray (n_t + 1, m)
        Actuation the actuator applies at ``s = 0``: ``u = -n(0, t) = -f(t)``
        of the thesis (2.10) [N]; for a beam also the torque ``-m(0, t)``
        [N m].  Components that are not actuated are zero.
    u_names : list of str
        Names of the components of ``u`` (``fx``, ``fy``, ``fz`` for a rope; ``fx``, ``fy``, ``m`` for
        a beam).
    gamma : ndarray (n_t + 1, d)
        Prescribed position of ``s = L`` at the time nodes [m].
    stretch : ndarray (n_t + 1, n_s)
        Element stretch at the time nodes: ``v = |x_s|`` for a rope, the
        axial stretch ``gamma3`` for a beam.
    u_analytic : ndarray or None
        Applied actuation of the analytic bar solution (2.22), if it applies.
    motion_window : (float, float) or None
        Start and end of the prescribed motion [s].
    travel_time : float
        Wave travel time between the ends along the initial configuration [s].
    end_mass : float
        Point mass at ``s = L`` [kg] (0 for a free end).
    kind : str
        The kind of the scene (``"rope"`` or ``"beam"``), for :func:`ffcontrol.kinds.of`.
    field_names : tuple of str
        Names of the ``m`` nodal fields (``x``, ``y``, ``z`` for a rope; ``x``, ``y``, ``theta`` for
        a beam).
    trajectory : ffcontrol.trajectories.Trajectory
        The prescribed motion ``gamma(t)`` of ``s = L`` (absolute).
    contact : ndarray (n_t + 1, n_s + 1, m) or None
        Contact force ``n(s_i, t)`` along every space line (thesis sign; the
        slab-boundary forces of Rem. 4.19): the actuation ``f = -u`` at
        ``s = 0``, the end condition at ``s = L``.  ``None`` with partial
        servo constraints.
    stats : ffcontrol.statistics.ContinuumStats
        Solver statistics and checks (:meth:`~ffcontrol.statistics.ContinuumStats.to_dict` is the per-rope
        part of ``summary.json``).
    verification : ffcontrol.verify.Verification or None
        Set by :func:`ffcontrol.verify.verify` (``--verify``).
    problem : ffcontrol.problem.ContinuumProblem
        The problem it solves (its model is what the forward check simulates).
    carrier : ffcontrol.carrier.Carrier or None
        The carrier that moves a rope's top (``rope.carrier.mass``), if the scene has one.
    """

    name: str
    scene_name: str
    t: np.ndarray
    s: np.ndarray
    x: np.ndarray
    v: np.ndarray
    u: np.ndarray
    u_names: list
    gamma: np.ndarray
    stretch: np.ndarray
    u_analytic: np.ndarray | None
    motion_window: tuple | None
    travel_time: float
    end_mass: float = 0.0
    kind: str = "rope"
    field_names: tuple = ("x", "y", "z")
    trajectory: object = None
    contact: np.ndarray | None = None
    stats: ContinuumStats = None
    verification: object = None
    problem: object = None
    carrier: object = None

    def arrays(self):
        """Arrays for ``result.npz``."""
        out = {
            "t": self.t,
            "u": self.u,
            "u_names": np.array(self.u_names),
            f"{self.name}.x": self.x,
            f"{self.name}.v": self.v,
            f"{self.name}.s": self.s,
            f"{self.name}.gamma": self.gamma,
            f"{self.name}.stretch": self.stretch,
        }
        if self.u_analytic is not None:
            out[f"{self.name}.u_analytic"] = self.u_analytic
        if self.contact is not None:
            out[f"{self.name}.contact"] = self.contact
        if self.carrier is not None:
            out.update(self.carrier.arrays(self.name))
        return out

    def subsystem_summary(self):
        """Its entry under ``"subsystems"`` of ``summary.json``: its statistics and checks, its carrier."""
        out = {k: v for k, v in self.stats.to_dict().items() if k != "runtime_s"}
        if self.carrier is not None:
            out["carrier"] = self.carrier.summary()
        return out

    def summary(self):
        """Content of ``summary.json``."""
        st = self.stats
        out = {
            "scene": self.scene_name,
            "runtime_s": st.runtime_s,
            "newton_iterations": st.newton.iterations,
            "unknowns": st.unknowns,
            "residual": st.newton.residual,
            "units": "SI (m, s, kg, N)",
            "u_convention": "force (and for a beam torque) applied by the actuator at s = 0, "
            "u = -n(0, t) (and -m(0, t))",
            "subsystems": {self.name: self.subsystem_summary()},
        }
        if self.verification is not None:
            out["verification"] = self.verification.summary()
        return out


def _window(traj, t_start, t_end):
    w = traj.motion_window(t_start, t_end)
    return None if w is None else (float(w[0]), float(w[1]))


def prepare(scene, trajectory=None, end_force=None):
    """Everything before the solve: model, equilibrium, trajectory and checks.

    Parameters
    ----------
    scene : Scene
    trajectory : Trajectory or (casadi.SX, casadi.SX), optional
        Replaces the scene's ``trajectory`` table: any CasADi expression of
        time.  With ``trajectory.origin = "equilibrium"`` it is the
        displacement of the tracked end from its equilibrium position (zero
        at ``time.start``); with ``"absolute"`` it is the position itself.
    end_force : Trajectory, optional
        Prescribed force at ``s = L`` (``rope.end.kind = "force"``) in place
        of the scene's ``rope.end.force`` table.

    Returns
    -------
    dict
        ``model``, ``mesh``, ``X0``, ``f0``, ``servo`` (Trajectory),
        ``window``, ``travel_time``, ``speeds`` and equilibrium info.

    Raises
    ------
    PlanError
        Initial state not hyperbolic (slack or compressed rope), or a time
        window that violates causality.
    """
    return prepare_problem(problem.from_scene(scene, trajectory, end_force))


def prepare_problem(prob, reuse=None):
    """Everything before the solve of a :class:`~ffcontrol.problem.ContinuumProblem`; see :func:`prepare`.

    Parameters
    ----------
    prob : ffcontrol.problem.ContinuumProblem
    reuse : dict, optional
        What an earlier call found for the same model, mesh, window and checks (a
        :class:`~ffcontrol.repeat.Planner` keeps it): the static equilibrium, its wave speeds and the
        mesh checks do not depend on the path, so they are taken from here, and stored here the first
        time.

    Returns
    -------
    dict
        As :func:`prepare`.

    Raises
    ------
    PlanError
        As :func:`prepare`.
    """
    key = _path_free_key(prob)
    if reuse is not None and reuse.get("model") is prob.model and reuse.get("key") == key:
        fixed = reuse["fixed"]
    else:
        fixed = _prepare_path_free(prob)
        if reuse is not None:  # the model itself is kept: its identity is part of the key
            reuse.update(model=prob.model, key=key, fixed=fixed)
    continuum = kinds.get(prob.kind)
    kind, name, model = prob.kind, prob.name, prob.model
    servo_c, actuated_c = list(prob.servo_components), list(prob.actuated_components)
    t_start, t_end = prob.t_start, prob.t_end
    X0 = fixed["X0"]
    servo = prob.path(prob.start if prob.start is not None else X0[-1])
    g0 = servo.position(np.array([t_start]))[0]
    if np.max(np.abs(g0 - X0[-1])[servo_c]) > 1e-9 * (1 + np.max(np.abs(X0))):
        raise PlanError(
            f"trajectory: at time.start = {t_start:g} s it is at {np.round(g0, 6).tolist()}, not at "
            f"the {kind}'s end {np.round(X0[-1], 6).tolist()} (start the motion later)"
        )
    tau = fixed["travel_time"]
    window = _window(servo, t_start, t_end)
    if model.end.kind == "force":
        wf = _window(model.end._force, t_start, t_end)
        if wf is not None:
            window = wf if window is None else (min(window[0], wf[0]), max(window[1], wf[1]))
    if prob.solver.check_causality and window is not None:
        need0, need1 = window[0] - tau, window[1] + tau
        tol = 1e-9 * (1 + abs(t_end))
        if need0 < t_start - tol or need1 > t_end + tol:
            key = "time.start" if need0 < t_start - tol else "time.end"
            raise PlanError(
                f"{key}: time window [{t_start:g}, {t_end:g}] s is too short: the motion on "
                f"[{window[0]:g}, {window[1]:g}] s needs [{need0:.4g}, {need1:.4g}] s because waves take "
                f"{tau:.4g} s between s = L and s = 0 (Rem. 4.9); set time.start <= {need0:.4g} and "
                f"time.end >= {need1:.4g}"
            )
    length0 = float(np.sum(np.linalg.norm(np.diff(X0[:, : continuum.positions(model)], axis=0), axis=1)))
    return dict(
        fixed,
        name=name,
        kind=kind,
        model=model,
        servo=servo,
        window=window,
        length0=length0,
        servo_components=servo_c,
        actuated_components=actuated_c,
    )


def _path_free_key(prob):
    """What the path-free part of a preparation depends on, besides the model object itself."""
    return (
        prob.elements,
        prob.time_elements,
        prob.t_start,
        prob.t_end,
        prob.start,
        repr(sorted(prob.equilibrium.items())),
        prob.solver.check_mesh,
        prob.solver.method,
    )


def _prepare_path_free(prob):
    """Static equilibrium, its wave speeds, travel time and the mesh check: none depends on the path."""
    kind, name, model, ns = prob.kind, prob.name, prob.model, prob.elements
    t_start = prob.t_start
    try:
        X0, f0, eq_info = static_equilibrium(model, ns, t=t_start, **prob.equilibrium)
    except EquilibriumError as exc:
        raise PlanError(f"{kind} '{name}': {exc}") from None
    s = np.linspace(0.0, model.length, ns + 1)
    stretch0 = element_measure(model, s, X0)
    check_stretch(name, model, s, stretch0[None, :], np.array([t_start]), "in its initial equilibrium")
    if prob.start is not None:
        X0 = X0 - X0[-1] + np.asarray(prob.start, float)
    c2 = element_wave_speeds(model, s, X0)
    tau = travel_time(model, s, X0)
    mesh = SpaceTimeMesh(model.length, ns, prob.time_elements, t_start, prob.t_end)
    c_slow = np.sqrt(np.clip(c2[:, 0], 0, None))
    amplification = float(np.prod(march_amplification(c_slow, mesh.h_s, mesh.h_t)))
    # the reverse Courant condition belongs to the space-time FEM; characteristics have none
    if prob.solver.check_mesh and prob.solver.method != "moc" and amplification > MAX_AMPLIFICATION:
        raise PlanError(mesh_message(c_slow, mesh, amplification, "along the initial configuration"))
    return dict(
        amplification=amplification,
        mesh=mesh,
        X0=X0,
        f0=f0,
        travel_time=tau,
        wave_speeds=np.sqrt(np.clip(c2, 0, None)),
        equilibrium=eq_info,
        stretch0=stretch0,
    )


def _solve_stfem(options, prep, linear_solver=None):
    """The space-time FEM solve (4.80)-(4.85), recursive or simultaneous; see :func:`plan`."""
    model, mesh, name = prep["model"], prep["mesh"], prep["name"]
    system = SpaceTimeSystem(
        model,
        mesh,
        prep["X0"],
        np.zeros_like(prep["X0"]),
        prep["f0"],
        prep["servo"].position,
        time_quadrature=options.time_quadrature,
        servo_components=prep["servo_components"],
        actuated_components=prep["actuated_components"],
    )
    method = options.method
    if method == "stfem-recursive" and not system.complete:
        method = "stfem"  # partial servo: both ends couple, nothing to step along
    force_scale = max(np.abs(system.f_ext).max(), np.abs(system.gamma_load).max(), model.EA * mesh.h_t, 1e-300)
    # the tolerance is relative to the residual of the resting initial line (the thesis's start);
    # Newton starts from that line carried rigidly with the prescribed end
    scale = float(np.max(np.abs(system.residual(system.initial_guess()))))
    pose, rate, _ = prep["servo"].evaluate(mesh.t)
    which = "banded slab LU" if method == "stfem-recursive" else (linear_solver or options.linear_solver)
    if method == "stfem" and not system.complete:
        which = "direct"
    try:
        if method == "stfem-recursive":
            X, V, F = system.unpack(system.initial_guess(pose, rate))
            try:
                F, slabs = SpaceStepping(system).solve(
                    X,
                    V,
                    tol=options.tolerance,
                    scale=scale,
                    atol=1e-14 * force_scale,
                    max_iterations=options.max_iterations,
                )
            except NewtonError as exc:  # X holds the lines found so far: a slack one explains it best
                raise NewtonError(str(exc), system.pack(X, V, F)) from None
            z = system.pack(X, V, F)
            r_abs = float(np.max(np.abs(system.residual(z))))
            info = {
                "iterations": int(max(slabs["iterations"])),
                "residual": r_abs / scale,
                "residual_abs": r_abs,
                "history": [],
                "per_slab": slabs["iterations"],
                "total_iterations": int(sum(slabs["iterations"])),
            }
        else:
            from flexible.spacetime.march import BlockForwardSubstitution, DirectSolver

            solver = BlockForwardSubstitution(system.block_ranges()) if which == "march" else DirectSolver()
            z, info = newton(
                system.jacobian,
                system.residual,
                system.initial_guess(pose, rate),
                solver,
                tol=options.tolerance,
                max_iterations=options.max_iterations,
                atol=1e-14 * force_scale,
                scale=scale,
            )
    except (NewtonError, SingularBlockError) as exc:
        z_last = getattr(exc, "z", None)
        if z_last is not None:  # a slack iterate explains a stalled Newton better than its residual
            x_last = system.unpack(z_last)[0].transpose(1, 0, 2)
            check_stretch(
                name,
                model,
                mesh.s,
                element_measure(model, mesh.s, x_last),
                mesh.t,
                "during the maneuver",
                failure=str(exc),
            )
        raise PlanError(f"{prep['kind']} '{name}': {exc}") from None
    X, V, F = system.unpack(z)
    # n(s_i, t) along every space line (Rem. 4.19); needs full data at both ends
    contact = contact_forces(system, X, V) if system.complete else None
    return dict(
        x=X.transpose(1, 0, 2),
        v=V.transpose(1, 0, 2),
        u=-F,
        contact=contact,
        info=info,
        method=method,
        linear_solver=which,
        unknowns=system.size,
        nonzeros=None if method == "stfem-recursive" else int(system.nnz),
        # Rem. 4.20: the simultaneous iteration matrix against one slab's (both with the velocities kept)
        iteration_matrix={
            "simultaneous": system.size,
            "slab": 2 * mesh.n_t * model.n_fields if system.complete else None,
        },
    )


def _solve_moc(options, prep):
    """The method of characteristics (Sec. 4.1, Rem. 4.8) on the mesh's nodes; see :func:`plan`."""
    from flexible.characteristics import solve_characteristics, CharacteristicsError

    model, mesh, name = prep["model"], prep["mesh"], prep["name"]
    if not isinstance(model, String):
        raise PlanError(f"solver.method: 'moc' solves ropes and bars only (this is a {prep['kind']})")
    if not model.constant_inertia:
        raise PlanError(f"solver.method: 'moc' needs a constant inertia ({prep['kind']} '{name}' has none)")
    try:
        r = solve_characteristics(
            model,
            mesh.s,
            mesh.t,
            prep["servo"],
            x0=prep["X0"],
            tol=min(options.tolerance, 1e-10),
            max_iterations=options.max_iterations,
        )
    except CharacteristicsError as exc:
        raise PlanError(f"rope '{name}': {exc}") from None
    d = model.n_fields
    info = {
        "iterations": int(np.max(r.iterations)),
        "residual": float(r.residual),
        "residual_abs": None,
        "history": [],
        "per_slab": [int(k) for k in r.iterations],
        "total_iterations": int(np.sum(r.iterations)),
    }
    per_node = 2 * d + len(r.families)  # the states and the feet of the characteristics through the node
    return dict(
        x=r.x,
        v=r.v,
        u=r.u,
        contact=r.n,
        info=info,
        method="moc",
        linear_solver="per-node Newton (all time nodes of a line at once)",
        unknowns=mesh.n_s * (mesh.n_t + 1) * per_node,
        nonzeros=None,
        iteration_matrix={"simultaneous": None, "slab": None, "node": per_node},
        net=r.net,
    )


def plan(scene, linear_solver=None, trajectory=None, end_force=None):
    """Solve the inverse dynamics of a scene.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
    linear_solver : {"march", "direct"}, optional
        Overrides ``solver.linear_solver``.
    trajectory : Trajectory or (casadi.SX, casadi.SX), optional
        Prescribed motion given in Python instead of the scene's table; see
        :func:`prepare`.
    end_force : Trajectory, optional
        Prescribed force at ``s = L`` (``rope.end.kind = "force"``) given in
        Python instead of the scene's table, e.g. by the cascade planner.

    Returns
    -------
    Plan

    Raises
    ------
    PlanError
        Failed checks, slack solution, or Newton failure.
    """
    from ffcontrol.memory import require_fits

    require_fits(scene, linear_solver=linear_solver)  # from the mesh sizes, before the equilibrium or any array
    return plan_problem(problem.from_scene(scene, trajectory, end_force), linear_solver)


def plan_problem(prob, linear_solver=None, reuse=None):
    """Solve the inverse dynamics of a :class:`~ffcontrol.problem.ContinuumProblem`; see :func:`plan`.

    Parameters
    ----------
    prob : ffcontrol.problem.ContinuumProblem
    linear_solver : {"march", "direct"}, optional
        Overrides ``prob.solver.linear_solver``.
    reuse : dict, optional
        What does not depend on the path, kept between plans (see :func:`prepare_problem`).

    Returns
    -------
    ContinuumPlan

    Raises
    ------
    PlanError
        As :func:`plan`.
    """
    if prob.solver.extrapolate:  # two plans, combined (ffcontrol.extrapolation)
        from ffcontrol.extrapolation import extrapolated

        return extrapolated(prob, lambda p, r: plan_problem(p, linear_solver, r), reuse)
    t_wall = time.perf_counter()
    prep = prepare_problem(prob, reuse)
    model, mesh, name = prep["model"], prep["mesh"], prep["name"]
    t_setup = time.perf_counter()
    solver = prob.solver
    solved = _solve_moc(solver, prep) if solver.method == "moc" else _solve_stfem(solver, prep, linear_solver)
    t_solved = time.perf_counter()
    x, v, contact, info = solved["x"], solved["v"], solved["contact"], solved["info"]
    stretch = element_measure(model, mesh.s, x)
    vmin, s_min, t_min = check_stretch(name, model, mesh.s, stretch, mesh.t, "during the maneuver")
    # the stretch changes the wave speeds: the stability estimate on every time line of the solution
    x_mid, p_el = 0.5 * (x[:, 1:] + x[:, :-1]), np.diff(x, axis=1) / mesh.h_s
    c_all = np.sqrt(
        np.clip(
            model.squared_wave_speeds(x_mid.reshape(-1, model.n_fields), p_el.reshape(-1, model.n_fields))[:, 0],
            0,
            None,
        )
    )
    mu = march_amplification(c_all, mesh.h_s, mesh.h_t).reshape(len(mesh.t), mesh.n_s)
    amp_t = np.prod(mu, axis=1)
    amplification = float(amp_t.max())
    if solver.check_mesh and solved["method"] != "moc" and amplification > MAX_AMPLIFICATION:
        j = int(np.argmax(amp_t))
        raise PlanError(
            mesh_message(
                c_all.reshape(len(mesh.t), -1)[j], mesh, amplification, f"at t = {mesh.t[j]:.4g} s of the solution"
            )
        )
    # the solver's actuation and contact forces are conjugate to the fields; the plan reports them as the
    # model's physical stresses (a spatial beam's moment in the world frame, not conjugate to its rotation vector)
    u = model.physical_stress(x[:, 0], solved["u"])
    if contact is not None:
        contact = model.physical_stress(x, contact)
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(x))):
        raise PlanError(f"{prep['kind']} '{name}': the solution is not finite")
    gamma = prep["servo"].position(mesh.t)
    u_analytic = None
    analytic_error = None
    if (
        isinstance(model, String)
        and model.n_fields == 1
        and model.law == "linear"
        and not np.any(model.gravity)
        and model.end.kind == "free"
    ):
        u_analytic = -bar_actuation(
            model.EA, model.rhoA, model.length, lambda tt: prep["servo"].velocity(tt)[:, 0], mesh.t
        )[:, None]
        scale = np.max(np.abs(u_analytic))
        if scale > 0:
            analytic_error = float(np.max(np.abs(u - u_analytic)) / scale)
    runtime = time.perf_counter() - t_wall
    continuum = kinds.get(prep["kind"])
    stats = ContinuumStats(
        runtime_s=runtime,
        setup_s=t_setup - t_wall,
        solve_s=t_solved - t_setup,
        unknowns=solved["unknowns"],
        nonzeros=solved["nonzeros"],
        method=solved["method"],
        iteration_matrix=solved["iteration_matrix"],
        mesh=MeshStats(mesh.n_s, mesh.n_t, mesh.h_s, mesh.h_t, mesh.t_start, mesh.t_end),
        newton=NewtonStats(
            **{
                k: info[k]
                for k in ("iterations", "residual", "residual_abs", "history", "per_slab", "total_iterations")
                if k in info
            }
        ),
        linear_solver=solved["linear_solver"],
        equilibrium=EquilibriumStats(
            length=prep["length0"],
            u0=(-model.physical_stress(prep["X0"][0], prep["f0"])).tolist(),
            load_steps=prep["equilibrium"]["load_steps"],
            iterations=prep["equilibrium"]["iterations"],
            min_stretch=float(prep["stretch0"].min()),
            max_stretch=float(prep["stretch0"].max()),
        ),
        wave_speeds=SpeedRange(float(prep["wave_speeds"].min()), float(prep["wave_speeds"].max())),
        travel_time_s=prep["travel_time"],
        motion_window=prep["window"],
        march_amplification=Amplification(prep["amplification"], amplification, MAX_AMPLIFICATION),
        min_stretch=Extremum(vmin, s_min, t_min),
        max_stretch=float(stretch.max()),
        servo_error_max=float(np.max(np.abs(x[:, -1] - gamma)[:, prep["servo_components"]])),
        measure=model.measure_name,
        analytic_relative_error_max=analytic_error,
        **continuum.component_stats(prep["servo_components"], prep["actuated_components"]),
    )
    names = continuum.actuation_names(model)
    return ContinuumPlan(
        name=name,
        scene_name=prob.scene_name,
        t=mesh.t,
        s=mesh.s,
        x=x,
        v=v,
        u=u,
        u_names=[f"{name}.{c}" for c in names],
        gamma=gamma,
        stretch=stretch,
        u_analytic=u_analytic,
        motion_window=prep["window"],
        travel_time=prep["travel_time"],
        end_mass=continuum.end_mass(model),
        kind=prep["kind"],
        field_names=model.field_names,
        trajectory=prep["servo"],
        contact=contact,
        stats=stats,
        problem=prob,
    )
