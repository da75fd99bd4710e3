"""The cascade planner of the rotational arm (thesis Sec. 5.2, Fig. 5.7, (5.13)-(5.18)).

tool path of P (5.13) -> space-time inverse dynamics of the flexible beam,
fully servo-constrained at its tip P and fully actuated at its clamp C ->
the path of joint C (5.14), the clamp angle ``theta(0, t)`` and the force and
torque the clamp must apply to the beam -> inverse kinematics (5.15) of the two
rigid links (least squares in CasADi) -> inverse dynamics of the links in
Pinocchio with the beam's reaction at C as an external wrench ((5.16)-(5.18)
are what ``rnea`` evaluates) -> the motor torques at A, B and C.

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


def build_chain(scene):
    """The two rigid links of an arm scene as a :class:`multibody.chain.PlanarChain` and its kinematics.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        An arm scene (its ``arm.*`` keys and ``gravity``).

    Returns
    -------
    chain : multibody.chain.PlanarChain
        Links 1 and 2 from the base A, with the hub's mass at the tip C.
    kinematics : multibody.inverse_kinematics.TwoLinkKinematics
        The inverse kinematics of C.
    """
    from multibody.chain import Link, PlanarChain
    from multibody.inverse_kinematics import TwoLinkKinematics

    links = [
        Link(
            scene[f"arm.link{i}.length"],
            scene[f"arm.link{i}.mass"],
            scene[f"arm.link{i}.com"],
            scene[f"arm.link{i}.inertia"],
        )
        for i in (1, 2)
    ]
    chain = PlanarChain(links, base=scene["arm.base"], gravity=scene["gravity"], tip_mass=scene["arm.hub.mass"])
    return chain, TwoLinkKinematics(links[0].length, links[1].length, scene["arm.base"])


def clamp_angle(scene, tip_angle, tol=1e-12, max_iterations=30):
    """Angle of the clamp C at rest for which the beam's tip hangs at ``tip_angle``.

    Under gravity the beam bends, so the clamp must be turned against the sag
    for the tool to start at its prescribed orientation.  The tip angle is
    a smooth function of the clamp angle; it is matched by the secant method,
    each step a static equilibrium of the clamped beam.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        An arm scene.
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

    from ffcontrol.kinds.beam import KIND as BEAM

    model = BEAM.model(scene)
    ns = scene["beam.elements"]

    def tip(theta0):
        try:
            X, _, _ = static_equilibrium(model, ns, anchor=[0.0, 0.0, theta0], held=[0, 1, 2])
        except EquilibriumError as exc:
            raise PlanError(f"beam '{scene['beam.name']}' on the arm: {exc}") from None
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
        f"beam '{scene['beam.name']}' on the arm: no clamp angle holds the tool at "
        f"{tip_angle:.4g} rad at rest (the beam is too soft for gravity: tip misses by {fb:.3g} rad)"
    )


def beam_problem(scene, anchor, trajectory=None):
    """The beam of an arm scene as its own inverse problem: clamped at C in the pose ``anchor`` at rest,
    fully servo-constrained at the tool P and fully actuated at C.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        An arm scene (its ``beam.*``, ``trajectory``, ``time``, ``solver`` and ``checks`` keys).
    anchor : sequence of 3 float
        The clamp's pose ``(x, y, theta)`` at rest [m, m, rad].
    trajectory : Trajectory or (casadi.SX, casadi.SX), optional
        The tool pose of P in world coordinates instead of the scene's ``trajectory`` table.

    Returns
    -------
    ffcontrol.problem.ContinuumProblem
    """
    from ffcontrol.kinds.beam import KIND as BEAM
    from ffcontrol.problem import ContinuumProblem, GivenPath, SolverOptions, TablePath, as_trajectory

    model = BEAM.model(scene)
    if trajectory is None:
        path, start = TablePath.from_scene(scene), tuple(scene["trajectory.start"])
    else:
        traj = as_trajectory(trajectory, 3)
        path, start = GivenPath(traj), tuple(traj.position(np.array([scene["time.start"]]))[0])
    every = (0, 1, 2)
    return ContinuumProblem(
        kind=BEAM.name,
        name=scene["beam.name"],
        scene_name=scene["scene.name"],
        model=model,
        elements=scene["beam.elements"],
        t_start=scene["time.start"],
        t_end=scene["time.end"],
        time_elements=scene["time.elements"],
        path=path,
        start=start,
        servo_components=every,
        actuated_components=every,
        equilibrium={"anchor": list(anchor), "held": list(every)},
        solver=SolverOptions.from_scene(scene),
    )


def plan_arm(scene, trajectory=None, linear_solver=None):
    """Solve the inverse dynamics of an arm scene: the motor torques at A, B and C.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        ``scene.kind = "arm"``.
    trajectory : Trajectory or (casadi.SX, casadi.SX), optional
        Tool pose ``(x, y, theta)`` of P in world coordinates instead of the
        scene's ``trajectory`` table.
    linear_solver : {"march", "direct"}, optional
        Linear solver of the beam's Newton iteration; ``solver.linear_solver``
        when omitted.

    Returns
    -------
    ArmPlan

    Raises
    ------
    PlanError
        A failed check of the beam (causality, mesh, hyperbolicity, Newton),
        or a path of C out of reach or through a singular pose.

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
    from ffcontrol.memory import require_fits

    require_fits(scene)  # from the mesh sizes, before the clamp's equilibria and the beam
    if trajectory is None:
        start = scene["trajectory.start"]
    else:
        from ffcontrol.problem import as_trajectory

        start = as_trajectory(trajectory, 3).position(np.array([scene["time.start"]]))[0]
    theta0 = clamp_angle(scene, start[2])
    t_clamp = time.perf_counter()
    beam = planner.plan_problem(beam_problem(scene, [0.0, 0.0, theta0], trajectory), linear_solver=linear_solver)
    t_beam = time.perf_counter()
    chain, kin = build_chain(scene)
    t = beam.t
    C, vC = beam.x[:, 0, :2], beam.v[:, 0, :2]
    theta, omega = beam.x[:, 0, 2], beam.v[:, 0, 2]
    aC = np.gradient(vC, t, axis=0, edge_order=2)
    alpha = np.gradient(omega, t, edge_order=2)
    try:
        q12, residual = kin.solve(t, C, elbow=scene["arm.elbow"], min_sin=scene["arm.singular_margin"])
    except KinematicsError as exc:
        raise PlanError(f"arm: {exc}") from None
    qd12, qdd12 = kin.rates(q12, vC, aC)
    q = np.column_stack([q12, theta - q12.sum(axis=1)])
    qd = np.column_stack([qd12, omega - qd12.sum(axis=1)])
    qdd = np.column_stack([qdd12, alpha - qdd12.sum(axis=1)])
    J_hub = scene["arm.hub.inertia"]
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
        elbow=scene["arm.elbow"],
        ik_residual_max_m=float(residual.max()),
        min_abs_sin_q2=SingularityMargin(
            value=float(sin2.min()),
            t=float(t[np.argmin(sin2)]),
            limit=scene["arm.singular_margin"],
        ),
        peak_torque_Nm={n: float(np.abs(u[:, i]).max()) for i, n in enumerate(("m_A", "m_B", "m_C"))},
        accelerations="central differences of the beam's nodal velocities at C",
    )
    return ArmPlan(
        scene_name=scene["scene.name"],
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
        elbow=scene["arm.elbow"],
        trajectory=beam.trajectory,
        stats=stats,
    )


def check_arm(scene):
    """What ``ffcontrol check`` says about an arm before the solve.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        An arm scene.

    Returns
    -------
    prep : dict
        :func:`ffcontrol.planner.prepare` of the beam sub-problem, clamped at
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

    start = np.asarray(scene["trajectory.start"], float)
    theta0 = clamp_angle(scene, start[2])
    sub = beam_problem(scene, [0.0, 0.0, theta0])
    chain, kin = build_chain(scene)
    inner, outer = kin.reach()
    lines = [
        f"  arm: links {chain.lengths[0]:g} m and {chain.lengths[1]:g} m from A = "
        f"({chain.base[0]:g}, {chain.base[1]:g}) m, reach {inner:.4g} .. {outer:.4g} m; "
        f"elbow {scene['arm.elbow']}; "
        f"clamp angle at rest {theta0:.4g} rad (tool at {start[2]:.4g} rad)"
    ]
    prep = planner.prepare_problem(sub)
    t = prep["mesh"].t
    P = prep["servo"].position(t)
    L = scene["beam.L"]
    sag = prep["X0"][0, :2] - (prep["X0"][-1, :2] - L * np.array([np.cos(start[2]), np.sin(start[2])]))
    C = P[:, :2] - L * np.column_stack([np.cos(P[:, 2]), np.sin(P[:, 2])]) + sag
    try:
        q, _ = kin.solve(t, C, elbow=scene["arm.elbow"], min_sin=scene["arm.singular_margin"])
        s2 = np.abs(np.sin(q[:, 1]))
        dist = np.linalg.norm(C - chain.base, axis=1)
        lines.append(
            f"  rigid-beam estimate of C's path: {dist.min():.4g} .. {dist.max():.4g} m from A, least "
            f"|sin q2| {s2.min():.3g} (limit {scene['arm.singular_margin']:g})"
        )
    except KinematicsError as exc:
        lines.append(f"  rigid-beam estimate of C's path: {exc}")
    return prep, sub, lines
