"""Diagnostics of the sequential (semi-discrete) inverse problem: the thesis's statements of Ch. 3."""

import numpy as np
import pytest

from flexible.sequential.diagnostics import bar_matrices, diagnose, diagnose_bar, state_space


@pytest.mark.parametrize("p", [1, 2, 3, 4, 5])
def test_lumped_bar_has_index_2p_plus_3_and_is_flat(p):
    """Ex. 3.16 (i): tangential realisation, differentiation index 2p + 3, no internal dynamics, the end
    displacement u_{p+1} is the flat output."""
    d = diagnose_bar(p, "lumped")
    assert d.realisation == "tangential" and d.rank == 0
    assert d.index == 2 * p + 3
    assert d.internal_dynamics == "none" and len(d.zeros) == 0
    if d.flat_output is not None:
        expected = np.zeros(2 * (p + 1))
        expected[p] = 1.0
        np.testing.assert_allclose(d.flat_output, expected, atol=1e-9)


def test_consistent_mass_makes_the_realisation_orthogonal_and_its_coupling_vanish():
    """Ex. 3.16 (ii), Fig. 3.12: |H M^-1 B_f^T| -> 0 with p, index 3, and unstable internal dynamics."""
    norms = []
    for p in range(1, 11):
        d = diagnose_bar(p, "consistent")
        assert d.realisation == "orthogonal" and d.index == 3
        assert d.internal_dynamics == "unstable"
        norms.append(np.linalg.norm(d.P))
    assert np.all(np.diff(norms) < 0) and norms[-1] < 1e-3 * norms[0]
    # the interior of M is (h/6) tridiag(1, 4, 1), whose inverse decays like (2 - sqrt(3))^distance:
    # |P_p| ~ p (2 - sqrt(3))^p, so |P_p| / |P_{p+1}| (p + 1) / p -> 2 + sqrt(3)
    p = np.arange(1, 10)
    ratios = np.array(norms[:-1]) / np.array(norms[1:]) * (p + 1) / p
    np.testing.assert_allclose(ratios[-4:], 2 + np.sqrt(3), rtol=2e-3)


def test_trigonometric_basis_reproduces_ex_3_28_and_3_29():
    M, K, B, H = bar_matrices(2, "trigonometric")
    np.testing.assert_allclose(M, [[1, 1 / 3], [1 / 3, 1 / 5]], atol=1e-13)
    np.testing.assert_allclose(K, [[0, 0], [0, 4 / 3]], atol=1e-13)
    np.testing.assert_array_equal(B, [[1, 1]])
    np.testing.assert_array_equal(H, [[1, 0]])
    M3, K3, B3, _ = bar_matrices(3, "trigonometric")
    pi = np.pi
    np.testing.assert_allclose(
        [M3[0, 2], M3[1, 2], M3[2, 2], K3[1, 2], K3[2, 2]],
        [
            2 / pi - pi / 6,
            -4 / pi**3 + 1 / pi - pi / 20,
            0.5 - 8 / pi**2 + pi**2 / 30,
            pi / 3 - 4 / pi,
            5 * pi**2 / 6 - 8,
        ],
        atol=1e-12,
    )
    np.testing.assert_array_equal(B3, [[1, 1, 0]])
    d = diagnose(M, K, B, H)
    assert d.rank == 1 and d.realisation == "orthogonal" and d.index == 3
    # (3.89): (M22 - M12) d2'' + K22 d2 = (M11 - M21) gamma'', i.e. d2'' - 10 d2 = -5 gamma'': unstable
    # (the printed (3.95), 1/5 d2'' - d2 = -gamma'', has the same character with other coefficients)
    np.testing.assert_allclose(np.sort(d.zeros.real), [-np.sqrt(10), np.sqrt(10)], rtol=1e-9)
    assert d.internal_dynamics == "unstable"


@pytest.mark.parametrize("p, disc", [(2, "trigonometric"), (3, "trigonometric"), (3, "consistent"), (3, "lumped")])
def test_the_kalman_flat_output_has_no_internal_dynamics(p, disc):
    """(3.90)-(3.92): the last row of the inverse controllability matrix is an output of relative degree
    2n, so the input-output system it defines has no zeros."""
    import control as ct

    M, K, B, H = bar_matrices(p, disc)
    d = diagnose(M, K, B, H)
    assert d.controllable and d.flat_output is not None
    A, b, _ = state_space(M, K, B, H)
    flat = diagnose(M, K, B, d.flat_output[None, : len(M)]) if not np.any(d.flat_output[len(M) :]) else None
    assert len(ct.ss(A, b, d.flat_output[None, :], 0).zeros()) == 0
    if flat is not None:
        assert flat.index == 2 * len(M) + 1 and flat.internal_dynamics == "none"


def test_bad_input():
    with pytest.raises(ValueError, match="discretisation must be one of"):
        bar_matrices(3, "spectral")
    with pytest.raises(ValueError, match="p must be an integer >= 2"):
        bar_matrices(1, "trigonometric")


def test_cli_diagnose_writes_its_table(tmp_path, capsys):
    import json
    from ffcontrol.cli import main

    out = tmp_path / "d.json"
    assert main(["diagnose", "--elements", "3", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())
    lumped = {r["p"]: r for r in rows if r["discretisation"] == "lumped"}
    assert [lumped[p]["index"] for p in (1, 2, 3)] == [5, 7, 9]
    assert all(r["internal_dynamics"] == "unstable" for r in rows if r["discretisation"] != "lumped")
    assert "tangential" in capsys.readouterr().out


def test_carriage_oscillator_of_ex_3_15():
    """Ex. 3.15 by Tab. 3.1's own measure n = rank(H M^-1 B_f^T), which here is (1 - cos^2 phi)/(2 - cos^2 phi):
    with a horizontal spring (phi = 0) the force reaches x_2 only through the spring (tangential,
    relative degree 4, flat); with a vertical one (phi = pi/2) x_2 = x_1 and the force acts on it
    directly (orthogonal, index 3) while the vertical oscillation s'' + s = 0 stays behind as marginally
    stable internal dynamics.  (The thesis's list names phi = 0 orthogonal and phi = pi/2 tangential,
    the other way round.)"""
    from multibody.carriage import carriage_matrices

    flat = diagnose(*carriage_matrices(0.0))
    assert flat.realisation == "tangential" and flat.index == 5 and flat.internal_dynamics == "none"
    for phi in (np.pi / 4, np.pi / 2):
        d = diagnose(*carriage_matrices(phi))
        c2 = np.cos(phi) ** 2
        assert d.P[0, 0] == pytest.approx((1 - c2) / (2 - c2))
        assert d.realisation == "orthogonal" and d.index == 3 and d.internal_dynamics == "marginal"
    np.testing.assert_allclose(np.sort(np.abs(diagnose(*carriage_matrices(np.pi / 2)).zeros.imag)), [1, 1])


@pytest.mark.slow
def test_overhead_crane_of_ex_3_17():
    """Ex. 3.17: tangential in redundant coordinates (index 5), mixed in generalised ones; its flat inverse
    (the load path's fourth derivatives by AD) drives a forward simulation in generalised coordinates
    along the path, with the error of the linearly interpolated actuation falling at order 2 (measured
    4.7e-3 and 1.2e-3 m at 125 and 250 steps)."""
    from ffcontrol import trajectories as tr
    from multibody.crane import inverse, realisation, simulate

    assert realisation("redundant") == (0, "tangential")
    assert realisation("generalised") == (1, "mixed")
    traj = tr.line([0.0, 1.0], [1.0, -0.2], profile="polynomial", t0=1.0, tf=4.0, smoothness=5)
    errors = []
    for n in (126, 251):
        t = np.linspace(0.0, 5.0, n)
        r = inverse(traj, t)
        assert r["derivatives"] == 4 and np.all(r["lam"] > 0)
        q0 = np.array([r["s"][0], r["l"][0], r["phi"][0]])
        load, _ = simulate(t, r["F"], r["M"], q0, np.zeros(3))
        errors.append(np.abs(load - traj.position(t)).max())
    assert errors[1] < 2e-3 and np.log2(errors[0] / errors[1]) > 1.8, errors
    # at rest the pulley holds the load's weight (g = 1, r = 1) and the trolley needs no force
    assert r["M"][0] == pytest.approx(-1.0) and r["F"][0] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match="rope goes slack at t ="):
        inverse(
            tr.line([0.0, 1.0], [0.0, -0.8], profile="polynomial", t0=1.0, tf=1.5, smoothness=5), np.linspace(0, 2, 101)
        )
