"""Cooperative transport: rigid body as Cosserat point, allocation, internal stress, cascade planner."""

from pathlib import Path

import numpy as np
import pytest

from ffcontrol import load_scene, trajectories as tr
from ffcontrol.cascade import TransportError, plan_transport
from ffcontrol.scene import SceneError
from ffcontrol.transport_problem import ExecutorOptions, StressOptions, from_scene
from multibody.cosserat import DegenerateAttachmentError, RigidBody, stress_matrix
from transport_problems import ex5_3, ex5_3_pose

EX = str(Path(__file__).resolve().parents[1] / "examples" / "ex5_3_cooperative.toml")
SMALL = ["rope.elements=5", "time.elements=60"]


def _skew_axial(S):
    return np.array([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]]).T


@pytest.mark.parametrize("seed", range(4))
def test_contact_forces_satisfy_newton_euler(seed):
    """Independent check of (5.6)/(5.8): for random attachments, motions and internal stresses,
    sum n^k = M x'' - M g and sum (P^k - x) x n^k = d/dt (J_world omega)."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(4, 3))
    J = np.diag(rng.uniform(0.5, 2.0, 3))
    body = RigidBody(rng.uniform(0.5, 3.0), X, inertia=J)
    traj = tr.pose(
        rng.normal(size=3),
        rng.normal(size=3),
        axis=rng.normal(size=3),
        angle=rng.uniform(-3, 3),
        profile="composite_step",
        translation_profile="polynomial",
        t0=0.0,
        tf=2.0,
        smoothness=4,
    )
    t = np.linspace(0.1, 1.9, 23)
    g, gv, ga = traj.evaluate(t)
    lam = rng.normal(size=(len(t), 6))
    gravity = np.array([0.0, 0.0, -9.81])
    n = body.contact_forces(g, ga, lam, gravity)
    np.testing.assert_allclose(n.sum(axis=1), body.mass * (ga[:, :3] - gravity), atol=1e-10)
    R = g[:, 3:].reshape(-1, 3, 3).transpose(0, 2, 1)  # columns are the directors
    Rd = gv[:, 3:].reshape(-1, 3, 3).transpose(0, 2, 1)
    Rdd = ga[:, 3:].reshape(-1, 3, 3).transpose(0, 2, 1)
    Rt = R.transpose(0, 2, 1)
    omega = _skew_axial(Rd @ Rt)
    alpha = _skew_axial(Rdd @ Rt + Rd @ Rd.transpose(0, 2, 1))
    Jw = R @ body.inertia @ Rt
    rate = np.einsum("nij,nj->ni", Jw, alpha) + np.cross(omega, np.einsum("nij,nj->ni", Jw, omega))
    arms = body.attachment_points(g) - g[:, None, :3]
    np.testing.assert_allclose(np.cross(arms, n).sum(axis=1), rate, atol=1e-9)
    # the internal stress does not change the resultant force and moment
    n2 = body.contact_forces(g, ga, lam + 5.0, gravity)
    np.testing.assert_allclose(n2.sum(axis=1), n.sum(axis=1), atol=1e-10)
    np.testing.assert_allclose(np.cross(arms, n2).sum(axis=1), np.cross(arms, n).sum(axis=1), atol=1e-9)


def test_euler_tensor_of_a_box_and_symmetric_stress():
    body = RigidBody(2.0, [[1, 1, -1], [-1, -1, 1], [1, -1, 1], [-1, 1, 1]], box=[2.0, 4.0, 6.0])
    np.testing.assert_allclose(body.euler, 2.0 * np.diag([4.0, 16.0, 36.0]) / 12)
    np.testing.assert_allclose(body.inertia, 2.0 / 12 * np.diag([16 + 36, 4 + 36, 4 + 16]))
    L = stress_matrix([1, 2, 3, 4, 5, 6])
    assert np.allclose(L, L.T) and L[0, 1] == 4 and L[1, 2] == 6


@pytest.mark.parametrize(
    "points",
    [
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]],  # in a plane
        [[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]],  # on a line
    ],
)
def test_degenerate_attachments_are_refused(points):
    with pytest.raises(DegenerateAttachmentError, match="tetrahedron"):
        RigidBody(1.0, points, box=[1, 1, 1])
    with pytest.raises(SceneError, match="body.attachments"):
        from_scene(load_scene(EX, SMALL + [f"body.attachments={points}"]))


def test_thesis_stress_makes_two_ropes_push_and_the_optimum_keeps_all_taut():
    """(5.12), Lambda_33 = M g, unloads ropes 1 and 2 at rest and makes them push during Ex. 5.3;
    the optimised stress keeps every rope pulling with at least the margin."""
    with pytest.raises(TransportError, match="would have to push"):
        plan_transport(ex5_3(stress=StressOptions(components=(0.0, 0.0, 9.81, 0.0, 0.0, 0.0))))
    p = plan_transport(ex5_3(stress=StressOptions("optimal", margin=2.0, cone=40.0)))
    up = np.array([0.0, 0.0, 1.0])
    pull = p.contact @ up
    assert pull.min() > 2.0 - 1e-6
    horizontal = np.linalg.norm(p.contact[..., :2], axis=-1)
    assert np.all(horizontal <= np.tan(np.radians(40.0)) * pull + 1e-6)
    # the resultant is the body's, whatever the stress: weight at rest
    np.testing.assert_allclose(p.contact[0].sum(axis=0), [0, 0, 9.81], atol=1e-9)


def test_no_stress_can_beat_the_weight_share():
    """Four pulls that each exceed a quarter of the weight cannot balance the weight: refused with the numbers."""
    with pytest.raises(TransportError, match="misses it by"):
        plan_transport(ex5_3(stress=StressOptions("optimal", margin=3.0)))


def test_unreachable_pose_is_refused():
    """Dropping the cube faster than gravity would need ropes that push."""
    drop = ex5_3_pose(tf=2.0, displacement=(0.0, 0.0, -4.0))
    with pytest.raises(TransportError):
        plan_transport(ex5_3(pose=drop, stress=StressOptions("optimal", margin=0.1)))


def test_cascade_is_consistent_with_the_whole_system():
    """At rest the four tops carry cube and ropes; over the rest-to-rest maneuver the total applied
    impulse balances the total weight (rope and body momentum vanish at both ends)."""
    problem = ex5_3()
    p = plan_transport(problem)
    U = np.stack([r.u for r in p.ropes], axis=1)
    m = problem.body.mass + 4 * problem.rope.rhoA * problem.rope.L
    np.testing.assert_allclose(U[0].sum(axis=0), [0, 0, m * 9.81], atol=1e-8)
    impulse = np.trapezoid(U.sum(axis=1) - m * np.array([0, 0, 9.81]), p.t, axis=0)
    # measured 3.4e-10 of m g T here (2.4e-8 at 30, 5.3e-12 at 120 time elements: it vanishes fast)
    assert np.max(np.abs(impulse)) < 1e-9 * m * 9.81 * (p.t[-1] - p.t[0])
    # each rope's end follows its attachment point up to the weak servo constraint's O(h_t^2)
    # (an L2 projection in time: 6 mm at h_t = 0.2 s, 1.5 mm at 0.1 s)
    for r, k in zip(p.ropes, range(4)):
        np.testing.assert_allclose(r.x[:, -1], p.body.attachment_points(p.pose)[:, k], atol=1e-2)


@pytest.mark.slow
def test_serial_process_and_dask_give_identical_plans():
    serial = plan_transport(ex5_3())
    pooled = plan_transport(ex5_3(executor="process"))
    from distributed import Client, LocalCluster

    with (
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        dasked = plan_transport(ex5_3(executor=client.get_executor()))
    assert pooled.stats.executor == "process pool (2 workers)" and serial.stats.executor == "serial"
    for other in (pooled, dasked):
        np.testing.assert_array_equal(other.u, serial.u)
        for a, b in zip(other.ropes, serial.ropes):
            np.testing.assert_array_equal(a.x, b.x)


def test_python_pose_and_time_varying_stress():
    """Any CasADi pose path and a time function for Lambda can be given in Python; a Lambda that
    ramps between two admissible constants gives contact forces between theirs: the contact forces
    are affine in Lambda (5.8), so along the same pose they are the constants' plans' contact forces
    interpolated with the ramp's own weight y(t) (measured: equal to round-off, the two constants'
    contact forces 0.75 N apart)."""
    import casadi as ca

    t = ca.SX.sym("t")
    y = tr.composite_step(t, 1.0, 9.0)
    phi = np.pi * y
    R = ca.vertcat(ca.cos(phi), ca.sin(phi), 0, -ca.sin(phi), ca.cos(phi), 0, 0, 0, 1)
    pose = tr.Trajectory(ca.vertcat(2 * y, 0 * y, 0.5 * y, R), t, t0=1.0, tf=9.0, name="custom pose")
    lam = tr.Trajectory(ca.vertcat(0, 0, 4.0 + 1.5 * y, 0, 0, 0), t, t0=1.0, tf=9.0, name="stress")
    p = plan_transport(ex5_3(pose=pose, stress=StressOptions(trajectory=lam)))
    np.testing.assert_allclose(
        p.stress[:, 2], 4.0 + 1.5 * np.asarray(ca.Function("y", [t], [y]).map(len(p.t))(p.t)).ravel(), atol=1e-12
    )
    np.testing.assert_allclose(p.pose[-1, :3], [2.0, 0.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(p.contact[0].sum(axis=0), [0, 0, 9.81], atol=1e-9)
    low, high = (
        plan_transport(ex5_3(pose=pose, stress=StressOptions(components=(0.0, 0.0, v, 0.0, 0.0, 0.0)))).contact
        for v in (4.0, 5.5)
    )
    weight = ((p.stress[:, 2] - 4.0) / 1.5)[:, None, None]
    assert np.abs(high - low).max() > 0.5  # the premise: the stress matters
    np.testing.assert_allclose(p.contact, low + weight * (high - low), atol=1e-12 * np.abs(p.contact).max())
    assert np.all(np.minimum(low, high) - 1e-12 <= p.contact) and np.all(p.contact <= np.maximum(low, high) + 1e-12)
    bad = tr.Trajectory(ca.vertcat(0 * t, 0 * t, 0 * t, 2 * R), t)
    with pytest.raises(ValueError, match="orthonormal"):
        plan_transport(ex5_3(pose=bad))


def test_check_command_of_a_transport_scene(capsys):
    from ffcontrol.cli import main

    assert main(["check", EX]) == 0
    out = capsys.readouterr().out
    assert "least pull" in out and out.count("travel time") == 4
    assert main(["check", EX, "--set", "stress.lambda=[0.0, 0.0, 9.81, 0.0, 0.0, 0.0]"]) == 3
    assert "would have to push" in capsys.readouterr().err


@pytest.mark.parametrize("stem", ["ex5_3_cooperative", "ex5_3_cooperative_optimal"])
def test_a_problem_in_python_is_the_scenes_problem(example, stem):
    """Ex. 5.3 written in Python (tests/transport_problems.py) is the problem of its example scene:
    the same plan to round-off, with the constant and with the optimised internal stress."""
    scene = load_scene(example(stem), SMALL)
    from_file = plan_transport(from_scene(scene, executor="serial"))
    stress = StressOptions("optimal", margin=1.5, cone=40.0) if "optimal" in stem else None
    in_python = plan_transport(ex5_3(stress=stress))
    np.testing.assert_allclose(in_python.u, from_file.u, rtol=0, atol=1e-12 * np.abs(from_file.u).max())
    np.testing.assert_allclose(in_python.stress, from_file.stress, rtol=0, atol=1e-12)
    assert in_python.u_names == from_file.u_names and in_python.scene_name == "python"
    assert from_file.problem.rope == in_python.problem.rope and from_file.problem.solver == in_python.problem.solver
    assert from_file.problem.stress.kind == in_python.problem.stress.kind == scene["stress.kind"]


def test_scene_overrides_reach_the_problem(example):
    """from_scene reads the solver, the executor and the overrides of the planner's options."""
    sets = SMALL + ['solver.method="stfem"', "solver.tolerance=1e-9", "solver.workers=3", "rope.law=linear"]
    problem = from_scene(load_scene(example("ex5_3_cooperative"), sets), workers=1)
    assert problem.solver.method == "stfem" and problem.solver.tolerance == 1e-9
    assert problem.rope.law == "linear" and (problem.rope.elements, problem.time_elements) == (5, 60)
    assert problem.executor == ExecutorOptions("process", 1, 10.0, "solver.executor")
    assert problem.executor.parallel == 1 and ExecutorOptions("process", 9).parallel == 4
    with pytest.raises(SceneError, match=r"^--executor: must be serial"):
        from_scene(load_scene(example("ex5_3_cooperative"), SMALL), executor="bogus")


def test_the_simultaneous_newton_gives_the_same_ropes():
    """solver.method reaches every rope: the simultaneous Newton solves the same discrete equations as
    space stepping (measured 1e-14 relative)."""
    recursive = plan_transport(ex5_3())
    simultaneous = plan_transport(ex5_3(method="stfem"))
    assert [r.stats.method for r in recursive.ropes] == ["stfem-recursive"] * 4
    assert [r.stats.method for r in simultaneous.ropes] == ["stfem"] * 4
    assert np.abs(simultaneous.u - recursive.u).max() < 1e-8 * np.abs(recursive.u).max()


def test_characteristics_converge_to_the_same_ropes():
    """With solver.method = "moc" the ropes are solved by characteristics, a different discretisation
    that converges to the same actuation at second order: measured 2.84e-3 relative at (3, 36), 7.76e-4
    at (6, 72)."""
    gaps = []
    for n_s, n_t in ((3, 36), (6, 72)):
        recursive = plan_transport(ex5_3(n_s, n_t))
        moc = plan_transport(ex5_3(n_s, n_t, method="moc"))
        assert {r.stats.method for r in moc.ropes} == {"moc"}
        gaps.append(np.abs(moc.u - recursive.u).max() / np.abs(recursive.u).max())
    assert gaps[0] < 5e-3 and gaps[1] < gaps[0] / 3, gaps  # the ratio is 3.7
