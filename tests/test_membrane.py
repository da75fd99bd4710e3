"""The plane-stress membrane of Ex. 4.31 and the product space-time assembly it runs on."""

import json

import numpy as np
import pytest

from ffcontrol.cli import examples_dir, main
from ffcontrol.membrane import plan_membrane, prepare_membrane, traction_basis
from ffcontrol.scene import load_scene
from flexible.models.membrane import Membrane
from flexible.spacetime.elements import rectangle_mesh
from flexible.spacetime.product import ProductSystem

from membrane_problems import membrane_problem

EXAMPLE = examples_dir() / "ex4_31_membrane.toml"


def test_acoustic_tensor_at_rest_gives_the_wave_speeds_of_ex_4_7():
    """The AD tangent of the plane-stress law at F = I: acoustic eigenvalues rho c^2 = lambda_bar + 2 mu and
    mu in every direction, i.e. c_L = sqrt(E / (rho (1 - nu^2))) and c_T = sqrt(mu / rho) (Ex. 4.7 (i))."""
    m = Membrane(100.0, 0.3, 1.0)
    _, A = m.piola_tangent(np.eye(2)[None])
    for ang in np.linspace(0, np.pi, 7):
        n = np.array([np.cos(ang), np.sin(ang)])
        c = np.sqrt(np.linalg.eigvalsh(np.einsum("iajb,a,b->ij", A[0], n, n) / m.density))
        np.testing.assert_allclose(c, [np.sqrt(100 / 2.6), np.sqrt(100 / 0.91)], rtol=1e-12)
    cL, cT = m.wave_speeds()["plane_stress"]
    assert cL == pytest.approx(np.sqrt(100 / 0.91)) and cT == pytest.approx(np.sqrt(100 / 2.6))
    # plane strain: the 3-D lambda + 2 mu
    assert m.wave_speeds()["plane_strain"][0] == pytest.approx(np.sqrt(100 * 0.7 / (1.3 * 0.4)))


def test_patch_test_of_the_hexahedra():
    """A homogeneous deformation r = A s + b, constant in time: the internal force vanishes at interior nodes
    and equals P(A) nu integrated along the boundary at boundary nodes (exact for bilinear elements)."""
    m = Membrane(100.0, 0.3, 1.0)
    mesh = rectangle_mesh([0.5, 0.0], [0.5, 0.5], 3, 3)
    t = np.linspace(0, 1, 5)
    S = ProductSystem(
        m,
        mesh,
        t,
        mesh.nodes,
        0 * mesh.nodes,
        np.zeros((4, 2)),
        "left",
        "right",
        lambda s, tt: s[None] + 0 * tt[:, None, None],
    )
    A = np.array([[1.05, 0.1], [-0.03, 0.97]])
    X = np.repeat((mesh.nodes @ A.T + [0.2, -0.1])[None], len(t), axis=0)
    Fint = S.internal_force(X)[1:]  # (n_t, n_nodes, 2), per unit time weight
    P = m.piola(A[None])[0]
    w = np.full(len(t) - 1, t[1] - t[0])
    w[-1] /= 2
    expected = np.zeros((mesh.n_nodes, 2))
    h = 0.5 / 3
    for name, normal in (("left", [-1, 0]), ("right", [1, 0]), ("bottom", [0, -1]), ("top", [0, 1])):
        idx = mesh.boundaries[name]
        lengths = np.full(len(idx), h)
        lengths[[0, -1]] = h / 2
        expected[idx] += lengths[:, None] * (P @ np.array(normal, float))[None, :]
    np.testing.assert_allclose(Fint, w[:, None, None] * expected[None], atol=1e-12)


def test_product_assembly_reproduces_the_1d_space_time_system():
    """One mechanism for all models: the string of Ex. 4.24 on a Line2 mesh through the product assembly gives
    the planner's actuation and motion (its specialised 1-D system) to Newton tolerance."""
    from ffcontrol.planner import plan, prepare
    from flexible.spacetime.elements import interval_mesh
    from flexible.spacetime.march import DirectSolver
    from flexible.spacetime.newton import newton
    from flexible.spacetime.product import Continuum1DModel

    scene = load_scene(
        examples_dir() / "ex4_24_string_line.toml", ["rope.elements=8", "time.elements=30", "solver.method='stfem'"]
    )
    ref = plan(scene)
    prep = prepare(scene)
    servo = prep["servo"]
    S = ProductSystem(
        Continuum1DModel(prep["model"]),
        interval_mesh(prep["model"].length, 8),
        prep["mesh"].t,
        prep["X0"],
        0 * prep["X0"],
        -np.asarray(prep["f0"])[None],
        "start",
        "end",
        lambda s, t: servo.position(t)[:, None, :],
        space_quadrature=1,
    )
    z, info = newton(S.jacobian, S.residual, S.initial_guess(), DirectSolver(), tol=1e-12)
    X, _, F = S.unpack(z)
    np.testing.assert_allclose(F[:, 0], ref.u, atol=1e-9 * np.abs(ref.u).max())
    np.testing.assert_allclose(X, ref.x, atol=1e-9)


@pytest.fixture(scope="module")
def plan4():
    return plan_membrane(membrane_problem(4, 40))


def test_the_problem_in_python_is_the_scenes(plan4):
    """Ex. 4.31 written in Python (tests/membrane_problems.py) and read from its example file are the same
    problem: the same traction and motion to round-off, and the plan keeps the problem it solved."""
    from ffcontrol.membrane_problem import from_scene

    scene = load_scene(EXAMPLE, ["membrane.elements=[4, 4]", "time.elements=40"])
    problem = from_scene(scene)
    from_file = plan_membrane(problem)
    scale = np.abs(from_file.traction).max()
    assert scale > 0.1
    np.testing.assert_allclose(plan4.traction, from_file.traction, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(plan4.x, from_file.x, rtol=0, atol=1e-12)
    assert from_file.problem is problem and plan4.scene_name == "python"
    assert from_file.scene_name == "ex4_31_membrane" and problem.elements == (4, 4)
    assert problem.solver.linear_solver == "march" and problem.solver.tolerance == scene["solver.tolerance"]
    # one traction piece for four elements of the edge: nothing to march along, the chord method runs
    assert plan4.stats.linear_solver == from_file.stats.linear_solver == "chord"


def test_a_python_trajectory_replaces_the_scenes_table():
    """``from_scene(scene, trajectory=...)`` plans the given displacement of the edge; half of it needs
    about half the traction (the strains stay small); a trajectory with three components is refused."""
    from ffcontrol import trajectories as tr
    from ffcontrol.membrane_problem import from_scene

    scene = load_scene(EXAMPLE, ["membrane.elements=[2, 2]", "time.elements=20"])
    half = tr.line([0.0, 0.0], [0.5, 0.5], profile="composite_step", t0=2.0, tf=4.0)
    full, reduced = plan_membrane(from_scene(scene)), plan_membrane(from_scene(scene, trajectory=half))
    np.testing.assert_allclose(reduced.gamma, full.gamma / 2, atol=1e-14)
    ratio = np.abs(reduced.traction).max() / np.abs(full.traction).max()
    assert 0.45 < ratio < 0.55, ratio
    with pytest.raises(ValueError, match="3 components"):
        from_scene(scene, trajectory=tr.line([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]))


def test_direct_and_chord_newton_solve_the_same_equations():
    """A new LU at every Newton step (``linear_solver="direct"``) reaches the traction of the kept LU to the
    Newton tolerance, with one factorisation per iteration; an unknown linear solver is refused."""
    chord = plan_membrane(membrane_problem(2, 20, linear_solver="chord"))
    direct = plan_membrane(membrane_problem(2, 20, linear_solver="direct"))
    assert chord.stats.newton.factorisations == 1
    assert direct.stats.newton.factorisations == direct.stats.newton.iterations > 1
    np.testing.assert_allclose(direct.traction, chord.traction, rtol=0, atol=1e-8 * np.abs(chord.traction).max())
    assert (chord.stats.linear_solver, direct.stats.linear_solver) == ("chord", "direct")
    with pytest.raises(ValueError, match="'march', 'chord', 'direct'"):
        plan_membrane(membrane_problem(2, 20, linear_solver="banded"))


def test_discrete_momentum_balance(plan4):
    """Internal forces cancel in the sum over nodes, so the weak form makes C_t (total momentum) = M_t (total
    applied force) hold exactly on the time grid (momentum balance (2.93) of the discrete solution)."""
    from flexible.spacetime.product import _time_operators

    p = plan4
    mesh = rectangle_mesh([0.5, 0.0], [0.5, 0.5], 4, 4)
    t = p.t
    S = ProductSystem(
        Membrane(100.0, 0.3, 1.0),
        mesh,
        t,
        mesh.nodes,
        0 * mesh.nodes,
        np.zeros((2, 2)),
        "left",
        "right",
        lambda s, tt: s[None] + p.trajectory.position(tt)[:, None, :],
        basis=traction_basis(mesh.nodes[mesh.boundaries["left"], 1], p.traction_s2),
    )
    V = p.v.reshape(len(t), -1, 2)
    momentum = np.einsum("n,tnc->tc", S.M_s.sum(axis=0).A1, V)
    force = np.einsum("k,tkc->tc", S.M_f.sum(axis=0), p.traction)
    C, M = _time_operators(len(t) - 1, t[1] - t[0])
    np.testing.assert_allclose(C @ momentum, M @ force, atol=1e-9 * np.abs(M @ force).max())
    assert np.abs(force).max() > 0.1


@pytest.mark.slow
def test_membrane_self_convergence():
    """Refining space and time together, the traction converges (knot values at common times; measured
    differences 1.13 and 0.24 N/m, 2x2x20 -> 4x4x40 -> 8x8x80), and the prescribed edge's deviation from its
    target (only two moments of it are prescribed) falls with order 2 (0.0175, 0.0044, 0.0013 m)."""
    tc = np.linspace(0, 6, 21)
    F, dev = {}, {}
    for n in (2, 4, 8):
        p = plan_membrane(membrane_problem(n, 10 * n, check_mesh=False))
        F[n] = np.stack([np.interp(tc, p.t, p.traction[:, k, c]) for k in range(2) for c in range(2)])
        dev[n] = p.stats.edge_deviation_max_m
    d1, d2 = np.abs(F[2] - F[4]).max(), np.abs(F[4] - F[8]).max()
    assert d2 < d1 / 3, (d1, d2)
    assert np.log2(dev[2] / dev[4]) > 1.7 and np.log2(dev[4] / dev[8]) > 1.7, dev


@pytest.mark.slow
def test_nodal_traction_is_ill_conditioned():
    """With the thesis's nodal traction (traction_elements = n_2) the discrete problem is a Cauchy problem
    across the membrane: its condition number grows by about 1e6 from 2x2 to 3x3 elements (measured 5e8, 6e14),
    against a modest growth with a linear traction.  The thesis's unknown count (40 480 at 10 x 10 x 80) is
    that of the nodal traction."""
    m = Membrane(100.0, 0.3, 1.0)
    cond = {}
    for n in (2, 3):
        mesh = rectangle_mesh([0.5, 0.0], [0.5, 0.5], n, n)
        t = np.linspace(0, 6, 4 * n + 1)
        s2 = mesh.nodes[mesh.boundaries["left"], 1]
        for p in (1, n):
            S = ProductSystem(
                m,
                mesh,
                t,
                mesh.nodes,
                0 * mesh.nodes,
                np.zeros((p + 1, 2)),
                "left",
                "right",
                lambda s, tt: s[None] + 0 * tt[:, None, None],
                basis=traction_basis(s2, np.linspace(0, 0.5, p + 1)),
            )
            cond[n, p] = np.linalg.cond(S.jacobian(S.initial_guess())[0].toarray())
    assert cond[3, 3] / cond[2, 2] > 1e4, cond
    assert cond[3, 1] / cond[2, 1] < 1e2, cond
    prep = prepare_membrane(membrane_problem(10, 80, traction_elements=10))
    mesh = prep["mesh"]
    S = ProductSystem(
        m,
        mesh,
        prep["t"],
        mesh.nodes,
        0 * mesh.nodes,
        np.zeros((11, 2)),
        "left",
        "right",
        lambda s, tt: s[None] + 0 * tt[:, None, None],
        basis=traction_basis(mesh.nodes[mesh.boundaries["left"], 1], prep["knots"]),
    )
    assert S.size == 40480


def test_membrane_plans_from_the_cli(capsys, tmp_path):
    out = tmp_path / "m"
    assert (
        main(
            ["plan", str(EXAMPLE), "--set", "membrane.elements=[3, 3]", "--set", "time.elements=30", "--out", str(out)]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "membrane 3 x 3 x 30" in text and "1 factorisation" in text
    s = json.loads((out / "summary.json").read_text())
    assert s["unknowns"] == 4 * 16 * 30 + 2 * 2 * 30
    with np.load(out / "result.npz") as r:
        assert r["membrane.x"].shape == (31, 4, 4, 2) and r["membrane.traction"].shape == (31, 2, 2)
        assert np.all(np.isfinite(r["u"]))


@pytest.mark.parametrize(
    "override, message, code",
    [
        ("membrane.traction_elements=5", "membrane.traction_elements: at most", 2),
        ("membrane.nu=0.5", "membrane.nu", 2),
        ("membrane.size=[0.5, -0.5]", "membrane.size", 2),
        ("membrane.elements=[4]", "membrane.elements: must be two integers", 2),
        ("gravity=[0.0, -9.81]", "gravity: does not apply", 2),
        ("time.end=4.05", "time.start/time.end: the motion", 3),
        ("trajectory.kind='arc'", "trajectory.kind", 2),
    ],
)
def test_bad_membrane_input(capsys, tmp_path, override, message, code):
    out = tmp_path / "out"
    assert (
        main(["plan", str(EXAMPLE), "--set", "membrane.elements=[4, 4]", "--set", override, "--out", str(out)]) == code
    )
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_membrane_plan_verifies_forward(capsys, tmp_path):
    """The planned traction drives the independent Q4 model (twice as fine, lumped masses, central differences):
    its prescribed edge follows the target to 0.07 % of the 1.41 m path during the motion at 4 x 4 x 40, ten
    times closer than at 2 x 2 x 20 (measured 9.0e-3, 9.5e-4 m), with the energy balance of the forward run
    closed to 1e-4."""
    from ffcontrol.verify.membrane import verify_membrane

    errs = []
    for n in (2, 4):
        v = verify_membrane(plan_membrane(membrane_problem(n, 10 * n, check_mesh=False)))
        errs.append(v.settings["max_tracking_error_during_motion_m"])
        assert v.settings["energy_balance_relative"] < 1e-4
    assert errs[1] < 1e-3 * v.distance and errs[0] > 5 * errs[1], errs
    out = tmp_path / "v"
    assert (
        main(
            [
                "plan",
                str(EXAMPLE),
                "--set",
                "membrane.elements=[4, 4]",
                "--set",
                "time.elements=40",
                "--verify",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert "verification (independent Q4 membrane, 8 x 8 elements" in capsys.readouterr().out
    s = json.loads((out / "summary.json").read_text())
    assert s["verification"]["max_tracking_error_during_motion_m"] == pytest.approx(errs[1])


def test_small_amplitude_limit_is_linear_plane_stress():
    """Moved by 1e-3 m and 2e-3 m along s_1, the nonlinear membrane's traction approaches that of linear plane-
    stress elasticity (Ex. 4.7, the law of the wave speed (4.44)): the relative difference is O(amplitude),
    halving with it (measured 1.7e-6, 8.5e-7; ratio 2.0)."""
    from flexible.models.membrane import LinearMembrane
    from flexible.spacetime.march import DirectSolver
    from flexible.spacetime.newton import newton

    diffs = []
    for amp in (2e-3, 1e-3):
        prep = prepare_membrane(membrane_problem(3, 30, displacement=(amp, 0.0)))
        mesh, t, traj = prep["mesh"], prep["t"], prep["trajectory"]
        basis = traction_basis(mesh.nodes[mesh.boundaries["left"], 1], prep["knots"])
        F = {}
        for name, model in (("svk", prep["model"]), ("linear", LinearMembrane(100.0, 0.3, 1.0))):
            S = ProductSystem(
                model,
                mesh,
                t,
                mesh.nodes,
                0 * mesh.nodes,
                np.zeros((2, 2)),
                "left",
                "right",
                lambda s, tt: s[None] + traj.position(tt)[:, None, :],
                basis=basis,
            )
            z, _ = newton(S.jacobian, S.residual, S.initial_guess(), DirectSolver(), tol=1e-10)
            F[name] = S.unpack(z)[2]
        diffs.append(np.abs(F["svk"] - F["linear"]).max() / np.abs(F["linear"]).max())
    assert diffs[1] < 3e-6 and 1.8 < diffs[0] / diffs[1] < 2.2, diffs


def test_violent_compression_is_refused_with_place_and_time(capsys, tmp_path):
    """A soft membrane pushed back fast is compressed beyond the St. Venant-Kirchhoff law's ellipticity:
    refused with the element and the time where the acoustic tensor stops being positive."""
    out = tmp_path / "c"
    code = main(
        [
            "plan",
            str(EXAMPLE),
            "--set",
            "membrane.elements=[4, 4]",
            "--set",
            "time.elements=40",
            "--set",
            "trajectory.displacement=[-0.3, 0.0]",
            "--set",
            "membrane.E=0.5",
            "--set",
            "trajectory.tf=2.5",
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert code == 3 and "stops being hyperbolic" in err and "element at s = (" in err and "between t =" in err, err
    assert len(err.strip().splitlines()) == 1 and not out.exists()
