"""Rotational arm (Sec. 5.2): Pinocchio chain, least-squares inverse kinematics, the cascade, bad input."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from arm_problems import START, arm_problem, tool_arc
from ffcontrol import arm_problem as problem
from ffcontrol.arm import plan_arm
from ffcontrol.cli import main
from ffcontrol.scene import load_scene
from multibody.chain import Link, PlanarChain
from multibody.inverse_kinematics import TwoLinkKinematics, KinematicsError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "ex5_arm.toml"


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def perp(r):
    return np.stack([-r[..., 1], r[..., 0]], axis=-1)


def newton_euler(links, base, gravity, q, qd, qdd, tip_force, tip_torque):
    """Planar Newton-Euler by hand: kinematics outwards, forces and moments inwards.

    ``links`` are (length, mass, com, inertia about com); returns the torque of
    every joint's motor on its distal link.
    """
    n = len(links)
    g = np.asarray(gravity, float)
    theta, omega, alpha = np.cumsum(q), np.cumsum(qd), np.cumsum(qdd)
    p, a_p = [np.asarray(base, float)], [np.zeros(2)]
    c, a_c = [], []
    for i, (l, _, com, _inertia) in enumerate(links):
        e = np.array([np.cos(theta[i]), np.sin(theta[i])])
        r_c = com * e
        c.append(p[i] + r_c)
        a_c.append(a_p[i] + alpha[i] * perp(r_c) - omega[i] ** 2 * r_c)
        p.append(p[i] + l * e)
        a_p.append(a_p[i] + alpha[i] * perp(l * e) - omega[i] ** 2 * l * e)
    tau = np.zeros(n)
    f_next, tau_next = np.asarray(tip_force, float), float(tip_torque)  # what the outside puts on the tip
    for i in reversed(range(n)):
        l, m, com, inertia = links[i]
        # f_i: force of the proximal body on link i at joint i; -f_{i+1} from the distal side
        f_i = m * a_c[i] - m * g - f_next
        moment = cross(p[i] - c[i], f_i) + cross(p[i + 1] - c[i], f_next) + tau_next
        tau[i] = inertia * alpha[i] - moment
        f_next, tau_next = -f_i, -tau[i]  # what link i puts on link i - 1
    return tau


def test_pinocchio_torques_match_planar_newton_euler():
    rng = np.random.default_rng(3)
    raw = [(0.7, 2.0, 0.3, 0.05), (0.5, 1.2, 0.31, 0.02)]
    hub = 0.4
    chain = PlanarChain([Link(*r) for r in raw], base=(0.2, -0.1), gravity=(0.3, -9.81), tip_mass=hub)
    # the hub is a point mass at the tip: fold it into link 2 by hand for the independent computation
    l2, m2, c2, i2 = raw[1]
    m = m2 + hub
    com = (m2 * c2 + hub * l2) / m
    folded = [raw[0], (l2, m, com, i2 + m2 * (c2 - com) ** 2 + hub * (l2 - com) ** 2)]
    for _ in range(5):
        q, qd, qdd = rng.normal(size=(3, 2)) * [[1.5], [2.0], [5.0]]
        F, N = rng.normal(size=2) * 3, rng.normal()
        tau = chain.inverse_dynamics(q[None], qd[None], qdd[None], F[None], np.array([N]))[0]
        ref = newton_euler(folded, chain.base, chain.gravity, q, qd, qdd, F, N)
        np.testing.assert_allclose(tau, ref, rtol=1e-12, atol=1e-12)
    # the tip frame of Pinocchio sits where the closed-form kinematics put it
    np.testing.assert_allclose(chain.tip_placement(q)[0], chain.joints(q)[-1], atol=1e-14)


def test_inverse_kinematics_recovers_a_known_joint_motion():
    """C(t) from an analytic q(t); the least-squares IK and the rates give q, qd, qdd back."""
    kin = TwoLinkKinematics(0.8, 0.55, base=(0.1, 0.2))
    t = np.linspace(0.0, 2.0, 161)
    q = np.column_stack([0.3 + 0.9 * np.sin(t), -1.4 + 0.5 * t**2 / 4])
    qd = np.column_stack([0.9 * np.cos(t), 0.25 * t])
    qdd = np.column_stack([-0.9 * np.sin(t), 0.25 * np.ones_like(t)])
    th1, th2 = q[:, 0], q[:, 0] + q[:, 1]
    w1, w2 = qd[:, 0], qd[:, 0] + qd[:, 1]
    a1, a2 = qdd[:, 0], qdd[:, 0] + qdd[:, 1]
    e1, e2 = np.column_stack([np.cos(th1), np.sin(th1)]), np.column_stack([np.cos(th2), np.sin(th2)])
    C = kin.base + 0.8 * e1 + 0.55 * e2
    v = 0.8 * w1[:, None] * perp(e1) + 0.55 * w2[:, None] * perp(e2)
    a = 0.8 * (a1[:, None] * perp(e1) - w1[:, None] ** 2 * e1) + 0.55 * (a2[:, None] * perp(e2) - w2[:, None] ** 2 * e2)
    q_ik, residual = kin.solve(t, C, elbow="up")
    assert residual.max() < 1e-13
    np.testing.assert_allclose(q_ik, q, atol=1e-11)
    qd_ik, qdd_ik = kin.rates(q_ik, v, a)
    np.testing.assert_allclose(qd_ik, qd, atol=1e-9)
    np.testing.assert_allclose(qdd_ik, qdd, atol=1e-8)
    # the other branch reaches the same points with the elbow mirrored
    q_down, residual = kin.solve(t, C, elbow="down")
    assert residual.max() < 1e-13 and np.all(q_down[:, 1] > 0)
    chain = PlanarChain([Link(0.8, 1.0), Link(0.55, 1.0)], base=kin.base)
    np.testing.assert_allclose(chain.joints(q_down)[:, -1], C, atol=1e-13)
    np.testing.assert_allclose(np.asarray(kin.forward(q_ik[7])).ravel(), chain.tip_placement(q_ik[7])[0], atol=1e-14)


def test_ik_refuses_unreachable_and_singular_targets():
    kin = TwoLinkKinematics(0.6, 0.6)
    t = np.array([0.0, 0.5, 1.0])
    with pytest.raises(KinematicsError, match=r"t = 0.5 s is out of reach.*1.3"):
        kin.solve(t, np.array([[1.0, 0.0], [1.3, 0.0], [1.0, 0.0]]))
    with pytest.raises(KinematicsError, match=r"singular pose at t = 1 s.*stretched"):
        kin.solve(t, np.array([[1.0, 0.0], [1.1, 0.0], [1.1999, 0.0]]))
    with pytest.raises(KinematicsError, match="folded"):
        TwoLinkKinematics(0.6, 0.5).solve(t, np.array([[0.5, 0.0], [0.3, 0.0], [0.1005, 0.0]]))
    with pytest.raises(ValueError, match="l1 must be a positive"):
        TwoLinkKinematics(0.0, 0.5)
    with pytest.raises(ValueError, match="length must be a positive"):
        Link(0.0, 1.0)


def _rigid_arm_torques(arm, plan):
    """Inverse dynamics of the same arm with a rigid third link, all in Pinocchio."""
    import pinocchio as pin

    beam = arm.beam
    L, rA, rI = beam.length, beam.rhoA, beam.rhoI
    me, Je = beam.end_mass, beam.end_rot_inertia
    m3 = rA * L + me
    c3 = (rA * L * L / 2 + me * L) / m3
    i3 = (
        rA * L**3 / 12 + rI * L + rA * L * (L / 2 - c3) ** 2 + me * (L - c3) ** 2 + Je + arm.hub_inertia
    )  # the massless part of the hub turns with link 3
    chain, kin = arm.chain, arm.kinematics
    rigid = PlanarChain(list(chain.links) + [Link(L, m3, c3, i3)], base=chain.base, gravity=chain.gravity)
    # the hub's mass sits at C, the tip of link 2: a point body there
    rigid.model.appendBodyToJoint(
        2,
        pin.Inertia(arm.hub_mass, np.array([chain.links[1].length, 0.0, 0.0]), np.zeros((3, 3))),
        pin.SE3.Identity(),
    )
    rigid.data = rigid.model.createData()
    P, Pd, Pdd = plan.trajectory.evaluate(plan.t)
    th, w, al = P[:, 2], Pd[:, 2], Pdd[:, 2]
    e = np.column_stack([np.cos(th), np.sin(th)])
    C = P[:, :2] - L * e
    vC = Pd[:, :2] - L * w[:, None] * perp(e)
    aC = Pdd[:, :2] - L * al[:, None] * perp(e) + L * w[:, None] ** 2 * e
    q12, _ = kin.solve(plan.t, C, elbow=arm.elbow)
    qd12, qdd12 = kin.rates(q12, vC, aC)
    q = np.column_stack([q12, th - q12.sum(1)])
    qd = np.column_stack([qd12, w - qd12.sum(1)])
    qdd = np.column_stack([qdd12, al - qdd12.sum(1)])
    return rigid.inverse_dynamics(q, qd, qdd)


def test_stiff_beam_limit_is_the_rigid_three_link_arm():
    """EA = GA = EI = 1e4 (200 x the example): the torques approach a rigid third link's within 1 %."""
    stiff = arm_problem(stiffness=1e4)
    plan = plan_arm(stiff)
    ref = _rigid_arm_torques(stiff, plan)
    err = np.abs(plan.u - ref).max(axis=0) / np.abs(ref).max(axis=0)
    assert err.max() < 0.01, err
    # and the example's beam is flexible enough to matter: the same comparison is far off
    soft = arm_problem()
    plan_soft = plan_arm(soft)
    err_soft = np.abs(plan_soft.u - _rigid_arm_torques(soft, plan_soft)).max(axis=0) / np.abs(ref).max(axis=0)
    assert err_soft.max() > 5 * err.max()


def test_arm_at_rest_holds_gravity_by_moment_balance():
    """With the tool held still, m_A and m_C balance the weight moments about A and C."""
    from ffcontrol import trajectories as tr

    arm = arm_problem(n_t=20, trajectory=tr.constant(START))
    plan = plan_arm(arm)
    beam, links = arm.beam, arm.chain.links
    g = beam.gravity
    np.testing.assert_allclose(plan.u, np.broadcast_to(plan.u[0], plan.u.shape), atol=1e-9)
    x = plan.beam.x[0]
    mid = 0.5 * (x[1:, :2] + x[:-1, :2])
    h = beam.length / arm.beam_elements
    A, C, P = plan.joints[0, 0], plan.joints[0, 2], x[-1, :2]
    # beam (midpoint rule, as the beam's discrete weak form integrates its body force) and tool about C
    weight = beam.rhoA * h * g
    m_C = -(np.sum(cross(mid - C, weight)) + cross(P - C, beam.end_mass * g))
    assert plan.u[0, 2] == pytest.approx(m_C, rel=1e-9)
    # everything about A: links at their centres, hub at C, beam, tool
    B = plan.joints[0, 1]
    c1 = A + plan.chain.links[0].com * (B - A) / np.linalg.norm(B - A)
    c2 = B + plan.chain.links[1].com * (C - B) / np.linalg.norm(C - B)
    m_A = -(
        cross(c1 - A, links[0].mass * g)
        + cross(c2 - A, links[1].mass * g)
        + cross(C - A, arm.hub_mass * g)
        + np.sum(cross(mid - A, weight))
        + cross(P - A, beam.end_mass * g)
    )
    assert plan.u[0, 0] == pytest.approx(m_A, rel=1e-9)
    # the tool starts at its prescribed orientation although the beam sags under gravity
    assert x[-1, 2] == pytest.approx(START[2], abs=1e-10)
    assert plan.stats.clamp_angle_at_rest_rad > 0.01


def test_the_examples_problem_in_python_plans_as_its_scene(example):
    """``from_scene`` of both examples is the problem written in Python: the same torques to round-off."""
    for stem, case in (("ex5_arm", "vertical"), ("ex5_arm_horizontal", "horizontal")):
        scene = load_scene(example(stem), ["time.elements=30", "beam.elements=4"])
        from_file = plan_arm(problem.from_scene(scene))
        in_python = plan_arm(arm_problem(case, n_s=4, n_t=30))
        assert from_file.problem.scene_name == stem and in_python.scene_name == "python"
        np.testing.assert_allclose(in_python.u, from_file.u, rtol=0, atol=1e-12 * np.abs(from_file.u).max())
        np.testing.assert_allclose(in_python.q, from_file.q, rtol=0, atol=1e-12)


def test_an_arm_problem_refuses_parts_that_disagree():
    arm = arm_problem(n_s=4, n_t=30)
    assert (arm.kinematics.l1, arm.kinematics.l2) == (0.6, 0.6) and arm.hub_mass == 0.3  # derived from the chain
    with pytest.raises(ValueError, match="two rigid links"):
        dataclasses.replace(arm, chain=PlanarChain([Link(0.6, 2.0)], base=(0.3, -0.3)), kinematics=None)
    with pytest.raises(ValueError, match="kinematics must be those of its chain"):
        dataclasses.replace(arm, kinematics=TwoLinkKinematics(0.6, 0.5, (0.3, -0.3)))
    with pytest.raises(ValueError, match="beam's gravity"):
        dataclasses.replace(arm, beam=arm_problem("horizontal").beam)


def test_python_trajectory_gives_the_same_plan():
    scene = load_scene(EXAMPLE, ["time.elements=30", "beam.elements=4"])
    ref = plan_arm(problem.from_scene(scene))
    again = plan_arm(problem.from_scene(scene, trajectory=tool_arc("vertical")))
    assert again.problem.start == ref.problem.start == START
    np.testing.assert_allclose(again.u, ref.u, rtol=1e-10, atol=1e-10)
    # the links end exactly where the beam's clamp is, all along the path
    assert ref.ik_residual.max() < 1e-12
    np.testing.assert_allclose(ref.joints[:, 2], ref.beam.x[:, 0, :2], atol=1e-12)


def test_check_reports_the_arm(capsys):
    assert main(["check", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    assert "reach 0 .. 1.2 m; elbow down" in out
    assert "rigid-beam estimate of C's path" in out and "least |sin q2|" in out


def test_joint_rates_are_consistent_with_the_angles():
    """qd from the beam's velocities at C and the time derivative of the IK angles agree to second order."""
    gaps = []
    for nt in (120, 240):
        plan = plan_arm(arm_problem(n_t=nt))
        dq = np.gradient(plan.q, plan.t, axis=0, edge_order=2)
        gaps.append(np.abs(dq - plan.qd).max() / np.abs(plan.qd).max())
    assert gaps[1] < 0.01
    assert np.log2(gaps[0] / gaps[1]) > 1.8, gaps


@pytest.mark.parametrize(
    "override, pattern, code",
    [
        (["arm.link1.length=0.0"], "arm.link1.length: must be > 0", 2),
        (["arm.link1.length=0.3", "arm.link2.length=0.3"], "out of reach", 3),
        (["arm.link1.length=0.42", "arm.link2.length=0.42", "arm.singular_margin=0.5"], "singular pose", 3),
        (["arm.elbow='sideways'"], "arm.elbow: must be one of up, down", 2),
        (
            ["trajectory.origin='equilibrium'"],
            "trajectory.start: does not apply when scene.kind = 'arm', trajectory.origin",
            2,
        ),
        (["gravity=[0.0, 0.0, -9.81]"], "gravity: an arm scene is planar", 2),
    ],
)
def test_bad_arm_input_is_refused_without_files(tmp_path, capsys, override, pattern, code):
    out = tmp_path / "out"
    rc = main(["plan", str(EXAMPLE), "--out", str(out), *sum((["--set", o] for o in override), [])])
    err = capsys.readouterr().err
    assert rc == code, err
    assert pattern in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
