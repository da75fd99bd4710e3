"""The discrete examples of Ch. 3 as scenes: the overhead crane (Ex. 3.11, 3.17, 3.22) and the carriage (Ex. 3.15).

Each plan has an exact actuation (flat or normal-form inverse by AD), a
sequential BDF2 route on the servo-constrained DAE, and a forward check in
other coordinates; the tests compare them with each other and with rates.
"""

import dataclasses
import json

import numpy as np
import pytest

from discrete_problems import carriage_problem, crane_problem
from ffcontrol import kinds
from ffcontrol import trajectories as tr
from ffcontrol.cli import main
from ffcontrol.discrete import plan_carriage, plan_crane, verify_carriage, verify_crane
from ffcontrol.discrete_problem import CarriageProblem, CraneProblem
from ffcontrol.scene import load_scene
from ffcontrol.verify.options import VerifyOptions
from flexible.sequential.bdf import bdf_dae

CRANE = "ex3_17_crane"
CARRIAGE = "ex3_15_carriage"


def crane_path():
    # thesis frame: z down, the load 1 below the rail, moved 1 along and lifted 0.2 in 3 s
    return tr.line([0.0, 1.0], [1.0, -0.2], profile="polynomial", t0=1.0, tf=4.0, smoothness=5)


def test_crane_index_is_computed_from_the_jet():
    """The actuation of (3.64) depends on the load path's 4th derivatives and no higher: index 5 (Ex. 3.17)."""
    from multibody.crane import CraneParameters, flat_inverse

    assert flat_inverse()[1] == 4
    assert flat_inverse(CraneParameters(2.0, 0.5, 0.3, 0.2, 9.81))[1] == 4


def test_minimal_extension_keeps_order_two_where_the_index_5_dae_loses_it():
    """Ex. 3.22: BDF2 on the minimal extension (index 3) converges with order 2 to the flat inverse; on (3.64)
    as it stands (index 5) the step matrix's condition grows two powers of h faster and at h = 1/160 its
    actuation error stops falling (measured 0.10, 0.11 at 400, 800 steps; the extension 0.052, 0.013)."""
    from multibody.crane import extended_residual, inverse

    path = crane_path()
    err, cond = {True: [], False: []}, {True: [], False: []}
    for n in (200, 400, 800):
        t = np.linspace(0.0, 5.0, n + 1)
        ex = inverse(path, t)
        q0 = np.array([ex["s"][0], ex["l"][0], 0.0, 1.0])
        for extended in (True, False):
            R, na = extended_residual(path, extended=extended)
            _, w, info = bdf_dae(R, 4, na, t, q0)
            err[extended].append(np.abs(w[:, 1] - ex["F"]).max())
            cond[extended].append(info["step_condition"])
    rate = np.log2(np.array(err[True][:-1]) / np.array(err[True][1:]))
    assert np.all(rate > 1.9), err[True]
    assert err[False][2] > 0.5 * err[False][1], err[False]  # stagnates
    cexp = {k: np.log2(cond[k][2] / cond[k][1]) for k in cond}
    assert cexp[False] > cexp[True] + 1.5, cexp


def test_crane_flat_inverse_drives_the_generalised_model():
    """With non-unit parameters the hand-written flat inverse (redundant coordinates) and the Lagrangian of
    (3.32) differentiated by AD (generalised coordinates) are independent models; the forward check's
    error falls with order 2 in the time step (the actuation is linear between the nodes)."""
    from multibody.crane import CraneParameters

    parameters = CraneParameters(2.0, 0.5, 0.3, 0.2, 9.81)
    errors = []
    for n in (100, 200):
        r = plan_crane(crane_problem(n, parameters, displacement=(2.0, 0.3)))
        errors.append(verify_crane(r, VerifyOptions(steps=8 * n)).max_error)
    assert np.log2(errors[0] / errors[1]) > 1.9, errors
    # at rest the pulley holds the load (torque -r m2 g) and the trolley needs no force
    assert r.u[0, 1] == pytest.approx(-0.2 * 0.5 * 9.81) and r.u[0, 0] == pytest.approx(0.0, abs=1e-12)
    assert r.stats.realisation.redundant.class_ == "tangential"
    assert r.stats.realisation.generalised.class_ == "mixed"


@pytest.mark.slow
def test_normal_form_inverse_against_the_dae_and_the_reduced_ode():
    """The normal-form inverse of :mod:`flexible.sequential.normal_form` against two independent sequential routes:
    BDF2 on the carriage's DAE (index 3 at phi = pi/4, order 2), and the Radau integration of the consistent
    bar's reduced ODE (:func:`flexible.sequential.dae.sequential_bar`) before its internal dynamics run away."""
    import casadi as ca

    from flexible.sequential.dae import sequential_bar
    from flexible.sequential.diagnostics import bar_matrices
    from flexible.sequential.normal_form import linear_inverse
    from multibody.carriage import carriage_matrices

    path = tr.line([0.0], [1.0], profile="polynomial", t0=1.0, tf=4.0, smoothness=5)
    M, K, B, H = carriage_matrices(np.pi / 4)
    tt, qs, qd, qa, w = (ca.SX.sym(n, k) for n, k in (("t", 1), ("q", 2), ("qd", 2), ("qa", 2), ("w", 1)))
    R = ca.Function(
        "R",
        [tt, qs, qd, qa, w],
        [
            ca.vertcat(
                ca.DM(M) @ qa + ca.DM(K) @ qs - ca.DM(B.T) @ w, ca.DM(H) @ qs - ca.substitute(path.expr, path.t, tt)
            )
        ],
    )
    errs = []
    for n in (200, 400):
        t = np.linspace(0.0, 6.0, n + 1)
        f, q, info = linear_inverse(M, K, B, H, path, t)
        assert info["index"] == 3 and info["internal_dynamics_size"] == 2
        np.testing.assert_allclose(q @ H.T, path.position(t), atol=1e-12)
        _, wb, _ = bdf_dae(R, 2, 1, t, np.zeros(2))
        errs.append(np.abs(wb[:, 0] - f).max())
    assert np.log2(errs[0] / errs[1]) > 1.9, errs
    # the bar: the same physics by a different route (u is the applied force, f the thesis's f = -u)
    Mb, Kb, Bb, Hb = bar_matrices(2, "consistent")
    t = np.linspace(0.0, 2.0, 401)
    f, _, _ = linear_inverse(Mb, Kb, Bb, Hb, path, t)
    g = path.derivatives(t, 2)[:, :, 0]
    u, _ = sequential_bar(2, "consistent", lambda tt: tuple(path.derivatives(tt, 2)[:, k, 0] for k in range(3)), t)
    assert np.abs(g[:, 0]).max() > 0.1
    np.testing.assert_allclose(f, u, atol=1e-6 * np.abs(u).max())


@pytest.mark.parametrize(
    "stem, build, plan_, verify_, problem",
    [
        (CRANE, crane_problem, plan_crane, verify_crane, CraneProblem),
        (CARRIAGE, carriage_problem, plan_carriage, verify_carriage, CarriageProblem),
    ],
    ids=["crane", "carriage"],
)
def test_a_problem_in_python_is_the_examples_problem(stem, build, plan_, verify_, problem):
    """The example written in Python plans the actuation of its scene, and its forward check (from the
    plan's own problem, without the scene) is the one the kind runs with the scene."""
    scene = load_scene(_example(stem), ["time.elements=80"])
    from_file = kinds.get(scene["scene.kind"]).plan(scene)
    assert isinstance(from_file.problem, problem)
    written = build(time_elements=80)
    # the same parameters and time window (a trajectory compares by identity: its plan is compared below)
    assert dataclasses.replace(written, scene_name=stem, trajectory=from_file.trajectory) == from_file.problem
    in_python = plan_(written)
    assert in_python.scene_name == "python" and from_file.scene_name == stem
    np.testing.assert_allclose(in_python.t, from_file.t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(in_python.u, from_file.u, rtol=0, atol=1e-12 * np.abs(from_file.u).max())
    np.testing.assert_allclose(in_python.q, from_file.q, rtol=0, atol=1e-12)
    assert in_python.u_sequential.keys() == from_file.u_sequential.keys() != set()
    for route, u in from_file.u_sequential.items():
        np.testing.assert_allclose(in_python.u_sequential[route], u, rtol=0, atol=1e-10 * np.abs(u).max())
    ver = verify_(in_python)
    # the default is four RK4 steps per time element, the same the kind's verify takes from the scene
    assert ver.settings["steps"] == 4 * 80
    by_kind = kinds.get(scene["scene.kind"]).verify(from_file, VerifyOptions.from_scene(scene))
    assert ver.settings == by_kind.settings
    np.testing.assert_allclose(ver.error, by_kind.error, rtol=0, atol=1e-12)
    assert 0 < ver.max_error < 0.05 * ver.distance


def _example(stem):
    from ffcontrol.cli import examples_dir

    return examples_dir() / f"{stem}.toml"


def test_crane_and_carriage_plan_from_the_cli(capsys, tmp_path):
    out = tmp_path / "crane"
    # 200 steps: at 100 the forward check's linear interpolation of the actuation alone costs 0.8 % of the
    # path, above the crane's default tolerance, and the CLI would rightly exit 4
    assert (
        main(["plan", str(_example(CRANE)), "--verify", "--plots", "--set", "time.elements=200", "--out", str(out)])
        == 0
    )
    text = capsys.readouterr().out
    assert "tangential in redundant coordinates" in text and "index 5" in text and "minimal extension" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["verification"]["max_tracking_error_relative"] < 0.01
    assert {"actuation.png", "crane_snapshots.png", "result.npz", "verification.npz"} <= {p.name for p in out.iterdir()}
    with np.load(out / "result.npz") as res:
        assert list(res["u_names"]) == ["crane.F", "crane.M"] and np.all(np.isfinite(res["u"]))
    for phi, cls, index in ((0.0, "tangential", 5), (1.0, "orthogonal", 3)):
        out = tmp_path / f"carriage{phi}"
        assert (
            main(
                [
                    "plan",
                    str(_example(CARRIAGE)),
                    "--verify",
                    "--set",
                    f"carriage.angle={phi}",
                    "--set",
                    "time.elements=100",
                    "--out",
                    str(out),
                ]
            )
            == 0
        )
        s = json.loads((out / "summary.json").read_text())
        assert s["realisation"]["class"] == cls and s["index"] == index, s
        assert s["verification"]["max_tracking_error"] < 2e-3
        assert s["internal_dynamics"] == ("none" if phi == 0 else "marginal")
    capsys.readouterr()


@pytest.mark.parametrize(
    "stem, override, message, code",
    [
        (CRANE, "gravity=[1.0, -1.0]", "gravity: a crane scene is planar", 2),
        (CRANE, "trajectory.origin='equilibrium'", "trajectory.start: does not apply", 2),
        (CRANE, "trajectory.tf=1.4", "the rope goes slack at t =", 3),
        (CRANE, "trajectory.start=[0.0, 0.5]", "the load reaches the rail at t =", 3),
        (CRANE, "trajectory.t0=-1.0", "trajectory.t0: the system starts at rest", 3),
        (CRANE, "crane.load_mass=0.0", "crane.load_mass: must be > 0", 2),
        (CARRIAGE, "carriage.angle=2.0", "carriage.angle", 2),
        (CARRIAGE, "gravity=[0.0, -9.81]", "gravity: does not apply", 2),
    ],
)
def test_bad_discrete_input(capsys, tmp_path, stem, override, message, code):
    out = tmp_path / "out"
    assert main(["plan", str(_example(stem)), "--set", override, "--out", str(out)]) == code
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()
