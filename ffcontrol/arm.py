"""The cascade planner of the rotational arm (thesis Sec. 5.2, Fig. 5.7, (5.13)-(5.18)).

tool path of P (5.13) -> space-time inverse dynamics of the flexible beam,
fully servo-constrained at its tip P and fully actuated at its clamp C ->
the path of joint C (5.14), the clamp angle ``theta(0, t)`` and the force and
torque the clamp must apply to the beam -> inverse kinematics (5.15) of the two
rigid links (least squares in CasADi) -> inverse dynamics of the links in
Pinocchio with the beam's reaction at C as an external wrench ((5.16)-(5.18)
are what ``rnea`` evaluates) -> the motor torques at A, B and C.

:func:`plan_arm` solves an :class:`ffcontrol.arm_problem.ArmProblem`; the beam's own
problem is built from it (:func:`beam_problem`).

Signs: every torque is the one the motor applies to the *distal* body (link 1
at A, link 2 at B, the hub with the beam at C), counter-clockwise positive; its
reaction acts on the proximal body.  The thesis's (5.17) writes ``m_C - m_B``
with the opposite orientation for ``m_B``; the numbers here are what an
Exudyn model with action/reaction torque pairs applies (``--verify``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ffcontrol.arm_statistics import ArmStats, SingularityMargin
from ffcontrol.plan_protocol import PlanMethods
from ffcontrol import planner
from ffcontrol.planner import PlanError


@dataclass
class ArmPlan(PlanMethods):
    """Planned rotational arm: the beam plan, the rigid links' motion and the three motor torques.

    Attributes
    ----------
    scene_name : str
        ``scene.name`` of the arm scene.
    t : ndarray (n_t + 1,)
        Time nodes [s].
    beam : ffcontrol.planner.ContinuumPlan
        Space-time solution of the flexible arm (its ``u`` is the force and
        torque the hub applies to the beam at C).
    chain : multibody.chain.PlanarChain
        The two rigid links, with the hub's mass at their tip.
    q, qd, qdd : ndarray (n_t + 1, 3)
        Relative joint angles ``(q1, q2, q3)`` at A, B, C [rad], rates and
        accelerations; ``q1 = Theta_1``, ``q1 + q2 = Theta_2`` of (5.15),
        ``q1 + q2 + q3 = theta(0, t)`` the clamp angle.
    u : ndarray (n_t + 1, 3)
        Motor torques ``(m_A, m_B, m_C)`` [N m].
    joints : ndarray (n_t + 1, 3, 2)
        Positions of A, B and C [m].
    ik_residual : ndarray (n_t + 1,)
        ``|F(q) - gamma_C|`` of the inverse kinematics [m].
    wrench_C : ndarray (n_t + 1, 3)
        Force and torque that the hub and beam apply to link 2 at C [N, N m].
    hub_inertia : float
        Rotary inertia of the hub about C [kg m^2].
    elbow : {"up", "down"}
        Branch of the inverse kinematics (``arm.elbow``).
    trajectory : ffcontrol.trajectories.Trajectory
        The prescribed tool pose of P.
    stats : ffcontrol.arm_statistics.ArmStats
        Run times, the clamp angle at rest, the inverse-kinematics residual, the
        least ``|sin q2|`` and the peak torques (the arm's part of ``summary.json``).
    verification : ffcontrol.verify.Verification or None
        Set by :func:`ffcontrol.verify.verify`.
    kind, name : str
        ``"arm"``.
    u_names : list of str
        Names of the columns of ``u``.
    problem : ffcontrol.arm_problem.ArmProblem
        The problem it solves (its chain, hub and beam are what the forward check simulates).
    """

    scene_name: str
    t: np.ndarray
    beam: object
    chain: object
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    u: np.ndarray
    joints: np.ndarray
    ik_residual: np.ndarray
    wrench_C: np.ndarray
    hub_inertia: float
    elbow: str
    trajectory: object
    stats: ArmStats = None
    verification: object = None
    kind: str = "arm"
    name: str = "arm"
    u_names: list = field(default_factory=lambda: ["arm.m_A", "arm.m_B", "arm.m_C"])
    problem: object = None

    @property
    def gamma(self):
        """Prescribed tool pose ``(x, y, theta)`` of P at the time nodes."""
        return self.beam.gamma

    def arrays(self):
        """Arrays for ``result.npz``."""
        out = {
            "t": self.t,
            "u": self.u,
            "u_names": np.array(self.u_names),
            "arm.q": self.q,
            "arm.qd": self.qd,
            "arm.qdd": self.qdd,
            "arm.joints": self.joints,
            "arm.ik_residual": self.ik_residual,
            "arm.wrench_C": self.wrench_C,
            "arm.link_lengths": self.chain.lengths,
        }
        out.update({k: v for k, v in self.beam.arrays().items() if k not in ("t", "u", "u_names")})
        out[f"{self.beam.name}.u"] = self.beam.u
        return out

    def summary(self):
        """Content of ``summary.json``."""
        st = self.stats
        bs = self.beam.stats
        out = {
            "scene": self.scene_name,
            "runtime_s": st.runtime_s,
            "newton_iterations": bs.newton.iterations,
            "unknowns": bs.unknowns,
            "residual": bs.newton.residual,
            "units": "SI (m, s, kg, N, rad)",
            "u_convention": "motor torques m_A, m_B, m_C [N m], each applied to the distal body (link 1, "
            "link 2, the hub clamping the beam), counter-clockwise positive; the reaction "
            "acts on the proximal body",
            "subsystems": {
                self.beam.name: {k: v for k, v in bs.to_dict().items() if k != "runtime_s"},
                "arm": {k: v for k, v in st.to_dict().items() if k != "runtime_s"},
            },
        }
        if self.verification is not None:
            out["verification"] = self.verification.summary()
        return out


def clamp_angle(problem, tip_angle, tol=1e-12, max_iterations=30):
    """Angle of the clamp C at rest for which the beam's tip hangs at ``tip_angle``.

    Under gravity the beam bends, so the clamp must be turned against the sag
    for the tool to start at its prescribed orientation.  The tip angle is
    a smooth function of the clamp angle; it is matched by the secant method,
    each step a static equilibrium of the clamped beam.

    Parameters
    ----------
    problem : ffcontrol.arm_problem.ArmProblem
        The arm (its beam's model, mesh and name).
    tip_angle : float
        Prescribed angle of the beam's tip at rest [rad].
    tol : float, optional
        Tolerance on the tip's miss [rad]; after the first step it is scaled by
        ``1 + |tip_angle|``.
    max_iterations : int, optional
        Most secant steps.

    Returns
    -------
    float
        Clamp angle [rad].

    Raises
    ------
    ffcontrol.errors.PlanError
        No static equilibrium, or the secant method does not converge (a beam
        too soft for gravity).
    """
    from flexible.semidiscrete import static_equilibrium, EquilibriumError

    model, ns = problem.beam, problem.beam_elements

    def tip(theta0):
        try:
            X, _, _ = static_equilibrium(model, ns, anchor=[0.0, 0.0, theta0], held=[0, 1, 2])
        except EquilibriumError as exc:
            raise PlanError(f"beam '{problem.beam_name}' on the arm: {exc}") from None
        return X[-1, 2] - tip_angle

    a, fa = tip_angle, tip(tip_angle)
    if abs(fa) < tol:
        return a
    b = a - fa
    fb = tip(b)
    for _ in range(max_iterations):
        if abs(fb) < tol * (1 + abs(tip_angle)):
            return b
        if fb == fa:
            break
        a, b, fa = b, b - fb * (b - a) / (fb - fa), fb
        fb = tip(b)
    raise PlanError(
        f"beam '{problem.beam_name}' on the arm: no clamp angle holds the tool at "
        f"{tip_angle:.4g} rad at rest (the beam is too soft for gravity: tip misses by {fb:.3g} rad)"
    )


def beam_problem(problem, anchor):
    """The beam of an arm as its own inverse problem: clamped at C in the pose ``anchor`` at rest,
    fully servo-constrained at the tool P and fully actuated at C.

    Parameters
    ----------
    problem : ffcontrol.arm_problem.ArmProblem
        The arm (its beam, tool path, time window and solver options).
    anchor : sequence of 3 float
        The clamp's pose ``(x, y, theta)`` at rest [m, m, rad].

    Returns
    -------
    ffcontrol.problem.ContinuumProblem
    """
    from ffcontrol.kinds.beam import KIND as BEAM
    from ffcontrol.problem import ContinuumProblem

    every = (0, 1, 2)
    return ContinuumProblem(
        kind=BEAM.name,
        name=problem.beam_name,
        scene_name=problem.scene_name,
        model=problem.beam,
        elements=problem.beam_elements,
        t_start=problem.t_start,
        t_end=problem.t_end,
        time_elements=problem.time_elements,
        path=problem.path,
        start=tuple(problem.start),
        servo_components=every,
        actuated_components=every,
        equilibrium={"anchor": list(anchor), "held": list(every)},
        solver=problem.solver,
    )


def require_fits(problem, available=None):
    """Refuse an arm whose plan cannot fit in memory, from its mesh sizes alone.

    Parameters
    ----------
    problem : ffcontrol.arm_problem.ArmProblem
    available : int, optional
        Bytes available (default :func:`ffcontrol.memory.available_bytes`).

    Returns
    -------
    ffcontrol.memory.MemoryEstimate

    Raises
    ------
    PlanError
        The estimate exceeds the available memory; the message names the mesh key whose
        refinement grows it most.
    """
    from ffcontrol.arm_problem import footprint
    from ffcontrol.memory import footprint_estimate, require_estimate_fits

    sizes = problem.mesh_sizes
    return require_estimate_fits(
        footprint_estimate(lambda changes: footprint(problem.solver, {**sizes, **changes}), sizes), available
    )


def plan_arm(problem):
    """Solve the inverse dynamics of an arm: the motor torques at A, B and C.

    Parameters
    ----------
    problem : ffcontrol.arm_problem.ArmProblem
        From :func:`ffcontrol.arm_problem.from_scene` (which takes a trajectory given in Python
        and the beam's linear solver as overrides) or built in Python.

    Returns
    -------
    ArmPlan

    Raises
    ------
    PlanError
        A plan too large for the memory, a failed check of the beam (causality, mesh,
        hyperbolicity, Newton), or a path of C out of reach or through a singular pose.

    Notes
    -----
    The joint rates come from the beam's nodal velocities at C through
    ``qd = J^-1 v_C``; accelerations ``a_C`` and the clamp's angular
    acceleration are the second-order central differences of those nodal
    velocities on the time grid (the space-time solution is piecewise linear
    in time, so it has no nodal acceleration of its own).
    """
    from multibody.inverse_kinematics import KinematicsError

    t_wall = time.perf_counter()
    require_fits(problem)  # from the mesh sizes, before the clamp's equilibria and the beam
    theta0 = clamp_angle(problem, problem.start[2])
    t_clamp = time.perf_counter()
    beam = planner.plan_problem(beam_problem(problem, [0.0, 0.0, theta0]))
    t_beam = time.perf_counter()
    chain, kin = problem.chain, problem.kinematics
    t = beam.t
    C, vC = beam.x[:, 0, :2], beam.v[:, 0, :2]
    theta, omega = beam.x[:, 0, 2], beam.v[:, 0, 2]
    aC = np.gradient(vC, t, axis=0, edge_order=2)
    alpha = np.gradient(omega, t, edge_order=2)
    try:
        q12, residual = kin.solve(t, C, elbow=problem.elbow, min_sin=problem.singular_margin)
    except KinematicsError as exc:
        raise PlanError(f"arm: {exc}") from None
    qd12, qdd12 = kin.rates(q12, vC, aC)
    q = np.column_stack([q12, theta - q12.sum(axis=1)])
    qd = np.column_stack([qd12, omega - qd12.sum(axis=1)])
    qdd = np.column_stack([qdd12, alpha - qdd12.sum(axis=1)])
    J_hub = problem.hub_inertia
    # hub about C: m_C - u_m = J_hub alpha; the hub's mass rides on link 2 (PlanarChain tip_mass)
    m_C = beam.u[:, 2] + J_hub * alpha
    wrench = np.column_stack([-beam.u[:, :2], -m_C])
    tau = chain.inverse_dynamics(q12, qd12, qdd12, tip_force=wrench[:, :2], tip_torque=wrench[:, 2])
    u = np.column_stack([tau, m_C])
    if not np.all(np.isfinite(u)):
        raise PlanError("arm: the joint torques are not finite")
    joints = chain.joints(q12)
    sin2 = np.abs(np.sin(q12[:, 1]))
    runtime = time.perf_counter() - t_wall
    stats = ArmStats(
        runtime_s=runtime,
        clamp_s=t_clamp - t_wall,
        beam_s=t_beam - t_clamp,
        rigid_s=runtime - (t_beam - t_wall),
        clamp_angle_at_rest_rad=float(theta0),
        elbow=problem.elbow,
        ik_residual_max_m=float(residual.max()),
        min_abs_sin_q2=SingularityMargin(
            value=float(sin2.min()),
            t=float(t[np.argmin(sin2)]),
            limit=problem.singular_margin,
        ),
        peak_torque_Nm={n: float(np.abs(u[:, i]).max()) for i, n in enumerate(("m_A", "m_B", "m_C"))},
        accelerations="central differences of the beam's nodal velocities at C",
    )
    return ArmPlan(
        scene_name=problem.scene_name,
        t=t,
        beam=beam,
        chain=chain,
        q=q,
        qd=qd,
        qdd=qdd,
        u=u,
        joints=joints,
        ik_residual=residual,
        wrench_C=wrench,
        hub_inertia=J_hub,
        elbow=problem.elbow,
        trajectory=beam.trajectory,
        stats=stats,
        problem=problem,
    )


def check_arm(problem):
    """What ``ffcontrol check`` says about an arm before the solve.

    Parameters
    ----------
    problem : ffcontrol.arm_problem.ArmProblem
        The arm.

    Returns
    -------
    prep : dict
        :func:`ffcontrol.planner.prepare_problem` of the beam sub-problem, clamped at
        the angle that holds the tool at its start orientation (the beam's own
        checks, for ``ffcontrol check`` to report).
    sub : ffcontrol.problem.ContinuumProblem
        That beam sub-problem.
    lines : list of str
        The links, their reach, the pose at rest, and the inverse kinematics of
        the path C would take if the beam were rigid (a first look at reach and
        singularity; the plan itself uses the beam's computed path of C).
    """
    from multibody.inverse_kinematics import KinematicsError

    start = np.asarray(problem.start, float)
    theta0 = clamp_angle(problem, start[2])
    sub = beam_problem(problem, [0.0, 0.0, theta0])
    chain, kin = problem.chain, problem.kinematics
    inner, outer = kin.reach()
    lines = [
        f"  arm: links {chain.lengths[0]:g} m and {chain.lengths[1]:g} m from A = "
        f"({chain.base[0]:g}, {chain.base[1]:g}) m, reach {inner:.4g} .. {outer:.4g} m; "
        f"elbow {problem.elbow}; "
        f"clamp angle at rest {theta0:.4g} rad (tool at {start[2]:.4g} rad)"
    ]
    prep = planner.prepare_problem(sub)
    t = prep["mesh"].t
    P = prep["servo"].position(t)
    L = problem.beam.length
    sag = prep["X0"][0, :2] - (prep["X0"][-1, :2] - L * np.array([np.cos(start[2]), np.sin(start[2])]))
    C = P[:, :2] - L * np.column_stack([np.cos(P[:, 2]), np.sin(P[:, 2])]) + sag
    try:
        q, _ = kin.solve(t, C, elbow=problem.elbow, min_sin=problem.singular_margin)
        s2 = np.abs(np.sin(q[:, 1]))
        dist = np.linalg.norm(C - chain.base, axis=1)
        lines.append(
            f"  rigid-beam estimate of C's path: {dist.min():.4g} .. {dist.max():.4g} m from A, least "
            f"|sin q2| {s2.min():.3g} (limit {problem.singular_margin:g})"
        )
    except KinematicsError as exc:
        lines.append(f"  rigid-beam estimate of C's path: {exc}")
    return prep, sub, lines
