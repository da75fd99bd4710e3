"""The sequential route (space first, then a DAE in time) fails where the space-time FEM converges."""

from pathlib import Path

import numpy as np
import pytest

from problems import string_problem

from ffcontrol.planner import plan_problem, prepare_problem
from flexible.sequential.dae import SequentialError, sequential_bar

BAR = Path(__file__).resolve().parents[1] / "examples" / "ex4_23_bar.toml"
STRING = BAR.parent / "ex4_24_string_line.toml"
SMOOTH = ["trajectory.profile='composite_step'"]


def smooth(case, n_s, n_t):
    """The bar of Ex. 4.23 or the string of Ex. 4.24 with the C3 composite step instead of their profile."""
    return string_problem(case, n_s, n_t, profile="composite_step")


@pytest.mark.slow
def test_sequential_inverse_blows_up_while_space_time_converges():
    """Consistent-mass bar, index 3 but unstable internal dynamics: the forward integration of the reduced
    DAE runs away, sooner on finer meshes (measured at 3.8 s for p = 2 and 2.1 s for p = 4 on a 4 s
    window, errors 9e6 and 1e7 times the actuation), while the ST-FEM's error falls with order 2."""
    from ffcontrol.baselines import bar_problem

    model, t, displacement, exact = bar_problem(smooth("bar", 10, 50))
    blew = []
    for p in (2, 4):
        u, info = sequential_bar(p, "consistent", displacement, t, model.EA, model.rhoA, model.length)
        assert info["blew_up_at"] is not None
        blew.append(info["blew_up_at"])
        assert np.nanmax(np.abs(u - exact)) > 100 * np.abs(exact).max()
    assert blew[1] < blew[0]
    errors = [plan_problem(smooth("bar", n, 4 * n)).stats.analytic_relative_error_max for n in (5, 10, 20)]
    assert np.all(np.log2(np.array(errors[:-1]) / np.array(errors[1:])) > 1.8), errors


def test_lumped_bar_has_no_ode_left_and_is_refused():
    with pytest.raises(SequentialError, match=r"index 2p \+ 3 = 11\): its inverse needs 10 derivatives"):
        sequential_bar(4, "lumped", lambda t: (0 * t, 0 * t, 0 * t), np.linspace(0, 1, 5))


def test_optimal_control_baseline_tracks_but_its_actuation_converges_slowly():
    """The tracking-cost formulation in CasADi/IPOPT: the tip follows to 1e-4 m, the actuation approaches
    (2.22) only slowly (measured 14x, 2.2x, 0.18x, 0.0086x the actuation at 5x20 .. 40x160, the last in
    400 s against the ST-FEM's 0.03 s for 2.5e-2)."""
    errors = []
    for n in (5, 10):
        from ffcontrol.baselines import run

        u, exact, info = run(smooth("bar", n, 4 * n), "ocp")
        assert info["status"] == "Solve_Succeeded" and info["tracking_error"] < 1e-3
        errors.append(np.abs(u - exact).max() / np.abs(exact).max())
    assert errors[1] < errors[0] / 4 and errors[1] > 0.5  # converging, but still off by its own size


@pytest.mark.slow
def test_cli_baseline(capsys):
    from ffcontrol.cli import main

    assert (
        main(
            [
                "baseline",
                str(BAR),
                "--set",
                "rope.elements=5",
                "--set",
                "time.elements=20",
                "--set",
                "trajectory.profile='composite_step'",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "space-time FEM (stfem-recursive): 5.83" in out and "runs away at t =" in out
    assert "lumped mass: refused" in out and "index 2p + 3 = 13" in out
    assert main(["baseline", str(BAR.parent / "ex4_30_beam_line.toml")]) == 2
    assert "the baselines solve a rope scene" in capsys.readouterr().err
    assert main(["diagnose", "--carriage", "0.0"]) == 0 and "tangential, index 5" in capsys.readouterr().out


@pytest.mark.slow
def test_sequential_string_runs_away():
    """The planar string of Ex. 4.24 (C3 motion), 5 elements with consistent masses: the reduced DAE's
    internal dynamics run away (measured at t = 3.05 s, error 5e4 times the actuation), while the
    space-time plan on the same mesh is within a few per cent of a 25 x 75 one."""
    from flexible.sequential.dae import sequential_string

    problem = smooth("line", 5, 15)
    prep = prepare_problem(problem)
    coarse = plan_problem(problem)
    u, info = sequential_string(prep["model"], 5, prep["servo"], prep["mesh"].t, prep["X0"])
    assert info["failed"] and info["blew_up_at"] is not None and info["blew_up_at"] < prep["mesh"].t[-1]
    assert np.nanmax(np.abs(u - coarse.u)) > 100 * np.abs(coarse.u).max()
    np.testing.assert_allclose(u[0], coarse.u[0], rtol=1e-9)  # both start from the same rest
    fine = plan_problem(smooth("line", 25, 75))
    ref = np.stack([np.interp(coarse.t, fine.t, fine.u[:, k]) for k in range(2)], axis=1)
    assert np.abs(coarse.u - ref).max() < 0.05 * np.abs(ref).max()


def test_string_ocp_tracks_and_its_actuation_approaches_the_space_time_plan():
    """The tracking-cost OCP of the geometrically exact string (Ex. 4.24, C3 motion), on meshes at the
    ST-FEM's Courant limit c h_t / h_s ~ 1/2: the end follows to 2e-5 m, and the actuation's distance to the
    space-time plan on the same mesh falls as both are refined (measured 9.0e-2 at 5 x 30, 2.2e-2 at
    10 x 60, 1.9e-3 at 20 x 120)."""
    from ffcontrol.baselines import run

    errors = []
    for n in (5, 10):
        u, ref, info = run(smooth("line", n, 6 * n), "ocp")
        assert info["status"] == "Solve_Succeeded" and info["tracking_error"] < 1e-4
        np.testing.assert_allclose(u[[0, -1]], [[0.0, 9.81]] * 2, atol=1e-9)  # rest to rest: holds the weight
        errors.append(np.abs(u - ref).max() / np.abs(ref).max())
    assert errors[1] < errors[0] / 2, errors
    prep = prepare_problem(smooth("line", 10, 60))
    from flexible.models.string import String
    from flexible.sequential.optimal_control import string_internal_force
    from flexible.semidiscrete import internal_force

    X = prep["X0"] + 0.05 * np.random.default_rng(0).standard_normal(prep["X0"].shape)
    for law in ("hyperelastic", "linear"):  # the CasADi force is the planner's
        model = String(3.0, 1.5, 1.0, [0.0, -9.81], law=law)
        F = np.asarray(string_internal_force(model, 10)(X.ravel())).reshape(X.shape)
        np.testing.assert_allclose(F, internal_force(model, np.linspace(0, 1, 11), X), rtol=1e-12, atol=1e-12)


def _verified(out):
    """Tracking errors [m] of the `baseline --verify` section, by label (a string where not verifiable)."""
    rows = {}
    for line in out.split("verification (Exudyn")[1].splitlines()[1:]:
        label, _, value = line.strip().partition(": ")
        rows[label] = float(value.split()[0]) if value.endswith(" m") else value
    return rows


@pytest.mark.slow
def test_cli_baseline_verify(capsys):
    """`baseline --verify` drives the Exudyn chain with every actuation.  String (Ex. 4.24, 5 x 30): the
    OCP's actuation tracks like the space-time plan's (measured 0.18 m and 0.15 m with the verifier's 10
    segments, its own discretisation error; 2e-5 m in the OCP's model).  Bar (5 x 20): the OCP's force,
    14 times off (2.22) although the tip follows to 4e-4 m in the OCP's own model, misses by 2.3 m in the
    verifier against the plan's 0.05 m.  A run-away is reported, not simulated."""
    from ffcontrol.cli import main

    assert (
        main(
            ["baseline", str(STRING), "--ocp", "--verify", "--set", "rope.elements=5", "--set", "time.elements=30"]
            + [a for s in SMOOTH for a in ("--set", s)]
        )
        == 0
    )
    out = capsys.readouterr().out
    own = float(out.split("optimal control (IPOPT, consistent mass): ")[1].split("tracking error ")[1].split()[0])
    ver = _verified(out)
    st, ocp = ver["space-time FEM"], ver["optimal control (IPOPT, consistent mass)"]
    assert own < 1e-4 and 0.2 * st < ocp < 2 * st + own
    assert ver["sequential DAE, consistent mass"].startswith("not verifiable: ran away at t = 3.0")
    assert (
        main(
            ["baseline", str(BAR), "--ocp", "--verify", "--set", "rope.elements=5", "--set", "time.elements=20"]
            + [a for s in SMOOTH for a in ("--set", s)]
        )
        == 0
    )
    ver = _verified(capsys.readouterr().out)
    st, ocp = ver["space-time FEM"], ver["optimal control (IPOPT, consistent mass)"]
    assert st < 0.1 and ocp > 10 * st
    assert ver["sequential DAE, consistent mass"].startswith("not verifiable: ran away at t = 1.8")
    assert ver["sequential DAE, lumped mass"] == "not verifiable: refused"
