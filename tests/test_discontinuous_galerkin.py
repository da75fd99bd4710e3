"""The discontinuous Galerkin method in time of Rem. 4.22 against exact inverses: a point mass (analytic),
the carriage's normal form (Ex. 3.15) and the crane's flat inverse (Ex. 3.17).  The actuation of an
index-nu system converges at order k + 2 - nu; the rates are class attributes."""

import casadi as ca
import numpy as np
import pytest

from ffcontrol.errors import PlanError, SceneError
from ffcontrol.scene import examples_dir, load_scene
from flexible.sequential.discontinuous_galerkin import discontinuous_galerkin, lowest_degree

from test_galerkin_time import _carriage, _crane, _rates


def _point_mass():
    """``q'' = f`` with ``q = 1 - cos(pi t)`` prescribed (index 3): ``f = pi^2 cos(pi t)``."""
    t, q, v, a, w = (ca.SX.sym(n) for n in ("t", "q", "v", "a", "w"))
    return ca.Function("point_mass", [t, q, v, a, w], [ca.vertcat(a - w, q - (1 - ca.cos(ca.pi * t)))])


def _point_mass_errors(degree, steps, **options):
    R = _point_mass()
    errors = []
    for n in steps:
        t = np.linspace(0.0, 2.0, n + 1)
        _, w, _ = discontinuous_galerkin(R, 1, 1, t, np.zeros(1), w0=[np.pi**2], degree=degree, **options)
        errors.append(np.abs(w[1:, 0] - np.pi**2 * np.cos(np.pi * t[1:])).max() / np.pi**2)
    return errors


class TestPointMass:
    rates = {2: 0.95, 3: 1.9}  # order k + 2 - 3 (measured 1.0, 1.0 and 1.98, 1.99)

    def test_degree_one_does_not_converge(self):
        """With k = 1 the positions are nearly continuous and linear; the velocity's jump v_A is then
        tested on one element by linear f, f = (4, -2) v_A / h at its ends: the error tends to three
        times the actuation's amplitude, whatever the step."""
        errors = _point_mass_errors(1, (40, 80))
        assert errors[1] == pytest.approx(3.0, rel=0.01) and errors[0] == pytest.approx(3.0, rel=0.02)

    @pytest.mark.parametrize("degree", [2, 3])
    def test_order_k_minus_one(self, degree):
        assert min(_rates(_point_mass_errors(degree, (20, 40, 80)))) >= self.rates[degree]

    def test_lowest_degree(self):
        assert [lowest_degree(i) for i in (2, 3, 5)] == [1, 2, 4]
        with pytest.raises(ValueError, match="degree"):
            discontinuous_galerkin(_point_mass(), 1, 1, np.linspace(0, 1, 5), np.zeros(1), degree=0)


class TestCarriage:
    rates = {3: 1.9, 4: 2.85}  # index 3: order k - 1 (measured 1.99, 2.0 and 3.0, 3.0)

    @pytest.mark.parametrize("degree", [3, 4])
    def test_order_k_minus_one(self, degree):
        errors = []
        for steps in (100, 200, 400):
            R, t, f = _carriage(steps)
            _, w, info = discontinuous_galerkin(R, 2, 1, t, np.zeros(2), w0=f[0], degree=degree)
            errors.append(np.abs(w - f).max() / np.abs(f).max())
        assert min(_rates(errors)) >= self.rates[degree]


def _errors(w, w_exact):
    return np.array([np.abs(w[1:, c] - w_exact[1:, c]).max() / np.abs(w_exact[:, c]).max() for c in (1, 2)])


class TestCrane:
    rate = 1.8  # the minimal extension, index 3, degree 3: order 2 (measured F 1.96, 1.99; M 1.89, 1.97)
    finest_rate = 1.9

    def test_converges_to_the_flat_inverse_on_the_minimal_extension(self):
        errors = []
        for steps in (100, 200, 400):
            R, na, t, q0, w_exact = _crane(steps, extended=True)
            _, w, info = discontinuous_galerkin(R, 4, na, t, q0, w0=w_exact[0], degree=3)
            errors.append(_errors(w, w_exact))
        for c in range(2):  # F and M
            rates = _rates(np.array(errors)[:, c])
            assert min(rates) >= self.rate and rates[-1] >= self.finest_rate

    def test_index_five_needs_degree_four_and_the_backward_flux_helps(self):
        """On (3.64) as it stands the actuation converges only from k = 4 (order 1 without the flux);
        the backward flux (4.100) makes the error three times smaller (measured at 200 steps: 0.13 and
        0.067 against 0.41 and 0.29; at degree 3: 90 and 70, no convergence)."""
        R, na, t, q0, w_exact = _crane(200)
        e3 = _errors(discontinuous_galerkin(R, 4, na, t, q0, w0=w_exact[0], degree=3)[1], w_exact)
        with_flux = _errors(discontinuous_galerkin(R, 4, na, t, q0, w0=w_exact[0], degree=4)[1], w_exact)
        without = _errors(
            discontinuous_galerkin(R, 4, na, t, q0, w0=w_exact[0], degree=4, backward_flux=False)[1], w_exact
        )
        assert np.all(e3 > 1.0) and np.all(with_flux < 0.5 * without)


@pytest.mark.parametrize("stem, route", [("ex3_15_carriage", "dg"), ("ex3_17_crane", "dg_minimal_extension")])
def test_a_plan_by_the_discontinuous_method_is_verified(stem, route):
    import ffcontrol

    scene = load_scene(examples_dir() / f"{stem}.toml", ["solver.method='dg'", "time.elements=200"])
    plan = ffcontrol.plan(scene)
    assert plan.stats.method == "dg" and plan.stats.sequential[route].degree == 3
    assert np.array_equal(plan.u, plan.u_sequential[route])
    exact = plan.u_sequential["exact"]
    assert 0 < np.abs(plan.u - exact).max() < 0.05 * np.abs(exact).max()
    ver = plan.verify(scene)  # the forward simulation driven by the discontinuous method's actuation
    assert ver.passed and ver.max_error > 0


@pytest.mark.parametrize("method, route", [("cg", "cg"), ("bdf2", "bdf2")])
def test_the_carriage_is_planned_by_the_method_chosen(method, route):
    import ffcontrol

    plan = ffcontrol.plan(load_scene(examples_dir() / "ex3_15_carriage.toml", [f"solver.method='{method}'"]))
    exact = ffcontrol.plan(load_scene(examples_dir() / "ex3_15_carriage.toml"))
    assert np.array_equal(plan.u, exact.u_sequential[route])
    assert np.array_equal(plan.u_sequential["exact"], exact.u) and "exact" not in exact.u_sequential


def test_a_degree_too_low_is_refused():
    import ffcontrol

    scene = load_scene(examples_dir() / "ex3_15_carriage.toml", ["solver.method='dg'", "solver.degree=1"])
    with pytest.raises(PlanError, match=r"solver.degree: .* needs degree >= 2 \(got 1\)"):
        ffcontrol.plan(scene)


@pytest.mark.parametrize(
    "stem, sets, text",
    [
        ("ex3_15_carriage", ["solver.degree=3"], "solver.degree: only solver.method = 'dg' has a degree"),
        ("ex3_17_crane", ["solver.method='moc'"], "solver.method: must be one of exact, bdf2, cg, dg"),
        ("ex4_24_string_line", ["solver.method='dg'"], "solver.method: must be one of stfem-recursive"),
    ],
)
def test_methods_of_another_kind_are_refused(stem, sets, text):
    with pytest.raises(SceneError, match=text):
        load_scene(examples_dir() / f"{stem}.toml", sets)
