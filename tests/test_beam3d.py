"""The spatial beam planned in space-time: it reduces to the planar beam of Ex. 4.29, its torsion follows the
bar's analytic actuation (2.22) at order 2, a stiff beam needs the Newton-Euler wrench of the rigid body it
becomes, the applied force balances the weight over a rest-to-rest maneuver, and the actuation turns with a
rigidly turned problem."""

import numpy as np
import pytest

from ffcontrol import load_scene, plan
from ffcontrol.errors import SceneError
from ffcontrol.rigid_motion import frame_motion
from flexible.analytic import bar_actuation
from flexible.models.beam3d import rotation_matrix


def _rates(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


def test_the_planar_example_in_space_is_ex_4_29(example):
    sets = ["beam.elements=5", "time.elements=25"]
    spatial = plan(load_scene(example("beam3d_planar"), sets))
    planar = plan(load_scene(example("ex4_29_beam_circle"), sets))
    scale = np.abs(planar.u).max()
    assert spatial.u_names == [f"beam.{c}" for c in ("fx", "fy", "fz", "mx", "my", "mz")]
    np.testing.assert_allclose(spatial.u[:, [0, 1, 5]], planar.u, rtol=0, atol=1e-6 * scale)
    assert np.abs(spatial.u[:, 2:5]).max() < 1e-12 * scale


def test_torsion_follows_the_bars_analytic_actuation_at_order_two(example):
    """Twist alone obeys the wave equation with c = sqrt(GJ / rhoJ): mx is (2.22) with EA -> GJ, rhoA -> rhoJ
    (measured 1.5e-2, 3.8e-3 of its peak at 10 x 40 and 20 x 80)."""
    errors = []
    for n in (10, 20):
        p = plan(load_scene(example("beam3d_twist"), [f"beam.elements={n}", f"time.elements={4 * n}"]))
        exact = -bar_actuation(1.0, 1.0, 1.0, lambda t: p.trajectory.velocity(t)[:, 3], p.t).ravel()
        errors.append(np.abs(p.u[:, 3] - exact).max() / np.abs(exact).max())
        assert np.abs(p.u[:, [0, 1, 2, 4, 5]]).max() < 1e-9 * np.abs(exact).max()
    assert _rates(errors)[0] > 1.9 and errors[-1] < 5e-3, errors


def test_the_applied_force_balances_the_weight_over_a_rest_to_rest_maneuver(example):
    """The linear momentum of the beam and its end body is zero before and after the maneuver, so the time
    integral of the applied force is the weight's impulse with the opposite sign (the discrete balance holds to
    the solver's tolerance: measured 4e-9 of the weight's impulse)."""
    p = plan(load_scene(example("beam3d_spatial"), ["beam.elements=8", "time.elements=40"]))
    m = p.problem.model
    weight = (m.rhoA * m.length + m.end_mass) * m.gravity * (p.t[-1] - p.t[0])
    impulse = np.sum(0.5 * (p.u[1:, :3] + p.u[:-1, :3]) * np.diff(p.t)[:, None], axis=0)
    assert np.abs(impulse + weight).max() < 1e-6 * np.abs(weight).max()


def test_a_stiff_beam_needs_the_newton_euler_wrench_of_its_rigid_body(example):
    """With every stiffness 10^4 times that of the example, beam and end body move as one rigid body along
    the prescribed pose; the wrench it needs (force and moment about s = 0, computed here from the motion's
    accelerations) is the plan's to the time discretisation (measured 1.0e-3 and 1.4e-4 of its peak at 80 and
    160 time elements)."""
    k = 1e4
    stiff = [f"beam.EA={200 * k}", f"beam.GA=[{100 * k}, {80 * k}]", f"beam.EI=[{10 * k}, {8 * k}]", f"beam.GJ={6 * k}"]
    errors = []
    for nt in (80, 160):
        scene = load_scene(example("beam3d_spatial"), stiff + ["beam.elements=8", f"time.elements={nt}"])
        p = plan(scene)
        force, moment = _rigid_wrench(p, scene)
        errors.append(
            max(
                np.abs(p.u[:, :3] - force).max() / np.abs(force).max(),
                np.abs(p.u[:, 3:] - moment).max() / np.abs(moment).max(),
            )
        )
    assert errors[-1] < 3e-4 and _rates(errors)[0] > 1.5, errors


def test_the_actuation_turns_with_a_rigidly_turned_problem(example):
    """The same problem turned by Q (gravity, anchor, motion) needs Q times the force and the moment.  The
    interpolated rotation vectors make the discrete problem invariant only up to the mesh's error, which falls
    at order 2 (measured 3.8e-4 and 9.2e-5 of the moment's peak at 8 x 40 and 16 x 80)."""
    psi = np.array([0.3, -0.5, 0.7])
    Q = rotation_matrix(psi)
    turned = [
        f"gravity={(Q @ [0.0, 0.0, -9.81]).tolist()}",
        f"pose.displacement={(Q @ [0.3, 0.2, 0.25]).tolist()}",
        f"pose.axis={(Q @ [1.0, 1.0, 1.0]).tolist()}",
        f"beam.anchor={[0.0, 0.0, 0.0] + psi.tolist()}",
    ]
    errors = []
    for n in (8, 16):
        mesh = [f"beam.elements={n}", f"time.elements={5 * n}"]
        a = plan(load_scene(example("beam3d_spatial"), mesh))
        b = plan(load_scene(example("beam3d_spatial"), mesh + turned))
        want = a.u.reshape(-1, 2, 3) @ Q.T
        errors.append(np.abs(b.u.reshape(-1, 2, 3) - want).max() / np.abs(want).max())
    assert errors[-1] < 2e-4 and _rates(errors)[0] > 1.8, errors


def test_the_twist_verified_in_exudyn_converges_at_order_two(example):
    """Exudyn's beam (its own SE(3) element, lumped inertia) driven by the plan's moment turns the tip as
    prescribed: the orientation error falls at order 2 (measured 1.26e-2 and 3.1e-3 rad at 10 x 40 and
    20 x 80, forward meshes twice as fine)."""
    from ffcontrol.verify.beam3d import verify_beam3d

    errors = []
    for n in (10, 20):
        p = plan(load_scene(example("beam3d_twist"), [f"beam.elements={n}", f"time.elements={4 * n}"]))
        v = verify_beam3d(p)
        errors.append(v.settings["max_orientation_error_rad"])
        assert v.settings["max_position_error_m"] < 1e-9
    assert _rates(errors)[0] > 1.8 and errors[-1] < 5e-3, errors


def test_the_spatial_maneuver_verified_in_exudyn_converges_at_order_two(example):
    """Under gravity, turning and translating with its end body: the forward model tracks the pose, and the
    orientation error falls at order 2 (measured 8.7e-2 and 2.1e-2 rad at 5 x 25 and 10 x 50)."""
    errors = []
    for n in (5, 10):
        p = plan(load_scene(example("beam3d_spatial"), [f"beam.elements={n}", f"time.elements={5 * n}"]))
        v = p.verify()
        assert v.passed
        errors.append(v.settings["max_orientation_error_rad"])
    assert _rates(errors)[0] > 1.7 and errors[-1] < 0.04, errors


def test_space_stepping_and_the_simultaneous_newton_solve_the_same_problem(example):
    mesh = ["beam.elements=5", "time.elements=25"]
    stepped = plan(load_scene(example("beam3d_spatial"), mesh))
    simultaneous = plan(load_scene(example("beam3d_spatial"), mesh + ['solver.method="stfem"']))
    assert (stepped.stats.method, simultaneous.stats.method) == ("stfem-recursive", "stfem")
    np.testing.assert_allclose(simultaneous.u, stepped.u, rtol=0, atol=1e-9 * np.abs(stepped.u).max())


def test_a_turn_near_a_full_one_and_the_characteristics_are_refused(example):
    with pytest.raises(SceneError, match="^pose.angle: the orientation turns"):
        plan(load_scene(example("beam3d_twist"), ["pose.angle=6.2"]))
    with pytest.raises(SceneError, match="^solver.method: the method of characteristics has no spatial beam"):
        load_scene(example("beam3d_twist"), ['solver.method="moc"'])


def _rigid_wrench(p, scene):
    """Force and moment about the base point (world frame) that move the plan's beam, frozen in its
    equilibrium shape, and its end body along the prescribed tip pose: Newton-Euler of the rigid body."""
    m = p.problem.model
    X0 = p.x[0]
    R0 = rotation_matrix(X0[-1, 3:])
    tip0 = X0[-1, :3]
    pose = frame_motion(
        tip0,
        scene["pose.displacement"],
        axis=scene["pose.axis"],
        angle=scene["pose.angle"],
        center=scene["pose.center"],
        orientation=R0,
        profile=scene["pose.profile"],
        t0=scene["pose.t0"],
        tf=scene["pose.tf"],
    )
    P, V, A = pose.evaluate(p.t)
    g = np.asarray(scene["gravity"], float)
    xs, ws = np.polynomial.legendre.leggauss(40)
    s, ws = 0.5 * (xs + 1) * m.length, 0.5 * ws * m.length
    shape = np.stack([np.interp(s, p.s, X0[:, k]) for k in range(3)], axis=1)
    body = (shape - tip0) @ R0  # the points in the tip's frame
    base = (X0[0, :3] - tip0) @ R0
    sections = np.diag([m.rhoJ, m.rhoI2, m.rhoI3]) * m.length
    force, moment = np.zeros((len(p.t), 3)), np.zeros((len(p.t), 3))
    for j in range(len(p.t)):
        R, dR, ddR = (a[j, 3:].reshape(3, 3).T for a in (P, V, A))
        W = dR @ R.T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        dW = (ddR - W @ W @ R) @ R.T
        alpha = np.array([dW[2, 1], dW[0, 2], dW[1, 0]])
        r = body @ R.T
        x, a = P[j, :3] + r, A[j, :3] + np.cross(alpha, r) + np.cross(w, np.cross(w, r))
        f = (ws[:, None] * m.rhoA * (a - g)).sum(axis=0) + m.end_mass * (A[j, :3] - g)
        mo = (ws[:, None] * m.rhoA * np.cross(x, a - g)).sum(axis=0) + m.end_mass * np.cross(P[j, :3], A[j, :3] - g)
        for J in (R @ sections @ R.T, R @ m.end_rot_inertia @ R.T):
            mo += J @ alpha + np.cross(w, J @ w)
        force[j], moment[j] = f, mo - np.cross(P[j, :3] + R @ base, f)
    return force, moment
