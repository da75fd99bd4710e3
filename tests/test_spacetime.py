"""Space-time FEM (4.80)-(4.85): unknown counts, analytic bar, convergence rates,
discrete conservation, final equilibrium, exact tangent, march against direct LU."""

import casadi as ca
import numpy as np
import pytest

from ffcontrol.planner import plan_problem, prepare_problem
from flexible.models.base import Continuum1D
from flexible.models.string import String
from flexible.semidiscrete import static_equilibrium
from flexible.spacetime import SpaceTimeMesh, SpaceTimeSystem
from problems import string_problem as _problem


def _bar(ns, nt, profile="smooth_step"):
    return plan_problem(_problem("bar", ns, nt, profile))


@pytest.mark.parametrize("ns, nt, count", [(5, 15, 195), (10, 50, 1150)])
def test_unknown_counts_of_the_thesis(ns, nt, count):
    """Ex. 4.23 with velocities kept as unknowns: 195 (5 x 15) and 1150 (10 x 50)."""
    assert _bar(ns, nt).stats.unknowns == count


def test_bar_matches_analytic_solution():
    """Ex. 4.23 at the thesis's 10 x 50 mesh against (2.22); the linear problem needs one step."""
    r = _bar(10, 50)
    assert r.stats.newton.iterations == 1
    err = np.max(np.abs(r.u - r.u_analytic)) / np.max(np.abs(r.u_analytic))
    assert err < 0.1
    # the reported actuation is the applied one: it first pushes the bar towards +x
    j = np.argmax(np.abs(r.u_analytic[:, 0]))
    assert np.sign(r.u[j, 0]) == np.sign(r.u_analytic[j, 0])
    assert r.u_analytic[np.searchsorted(r.t, 0.5), 0] > 0


def _orders(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


def test_second_order_for_c3_trajectory():
    """Composite step (4.105), C^3: the max-norm actuation error falls with order 2."""
    errs = [_bar(ns, 4 * ns, "composite_step").stats.analytic_relative_error_max for ns in (5, 10, 20, 40)]
    orders = _orders(errs)
    assert np.all(orders[1:] > 1.9) and np.all(orders < 2.1), orders


def test_first_order_for_c1_smooth_step():
    """Smooth step (4.101) is only C^1: the actuation has kinks and the RMS error
    falls with order 1 (measured 0.98-1.10), not 2."""
    rms = []
    for ns in (5, 10, 20, 40):
        r = _bar(ns, 4 * ns, "smooth_step")
        rms.append(np.sqrt(np.mean((r.u - r.u_analytic) ** 2)) / np.max(np.abs(r.u_analytic)))
    orders = _orders(rms)
    assert np.all(orders > 0.9) and np.all(orders < 1.2), orders


@pytest.mark.parametrize("case", ["line", "mass", "helix"])
def test_discrete_momentum_balance(case):
    """Summing all momentum equations (the test functions add up to one) gives the
    discrete balance of linear momentum exactly; for a rest-to-rest maneuver the
    time integral of applied force plus weight then vanishes up to the final
    momentum, which is small and falls with refinement."""
    res = []
    for ns, nt in ((6, 40), (12, 80)):
        r = plan_problem(_problem(case, ns, nt))
        prep = prepare_problem(_problem(case, ns, nt))
        model, mesh = prep["model"], prep["mesh"]
        ht, g = mesh.h_t, model.gravity
        m_tot = model.total_mass()
        V = r.v  # (nt+1, ns+1, d)
        Mv = np.array([mesh.space_mass(Vj) for Vj in V])
        P = model.rhoA * Mv.sum(axis=1) + model.end.mass * V[:, -1]
        F = -r.u
        impulse = np.trapezoid(r.u + m_tot * g, r.t, axis=0)
        # identity: sum_j C_t P = P_N - (P_0 + P_1)/2 ; sum_j M_t F = trapz F - h (F_0/3 + F_1/6)
        identity = P[-1] - 0.5 * (P[0] + P[1]) - impulse - ht * (F[0] / 3 + F[1] / 6) + m_tot * g * ht / 2
        assert np.max(np.abs(identity)) < 1e-9 * m_tot * 9.81 * mesh.t_end
        res.append(np.max(np.abs(impulse)) / (m_tot * 9.81 * (mesh.t_end - mesh.t_start)))
    assert res[1] < res[0] and res[1] < 2e-3, res


def test_end_state_is_final_equilibrium():
    """After tf + travel time the rope rests in the initial equilibrium shifted by
    the displacement of its end (uniform gravity); the deviation is
    discretisation error and falls under refinement."""
    errs = []
    for ns, nt in ((10, 30), (20, 60), (40, 120)):
        r = plan_problem(_problem("line", ns, nt))
        x0, xT = r.x[0], r.x[-1]
        errs.append(np.max(np.abs(xT - (x0 + np.array([1.0, 1.0])))) / 10.0)  # rope length ~ 10 m
        assert np.max(np.abs(r.v[-1])) < 0.05
    assert errs[2] < errs[1] < errs[0] and errs[2] < 2e-3, errs


def test_resting_trajectory_is_a_discrete_steady_state():
    """Equilibrium and space-time problem share elements and loads: a trajectory at
    rest must give the equilibrium on every time line and the constant suspension force."""
    model = String(10.0, 1.0, 1.0, [0.0, -9.81])
    X0, f0, _ = static_equilibrium(model, 8)
    mesh = SpaceTimeMesh(1.0, 8, 12, 0.0, 3.0)
    system = SpaceTimeSystem(model, mesh, X0, 0 * X0, f0, lambda t: np.tile(X0[-1], (len(t), 1)))
    R = system.residual(system.initial_guess())
    assert np.max(np.abs(R)) < 1e-11 * 9.81  # the equilibrium is solved to 1e-12 of the load


class _ToyField(Continuum1D):
    """A model whose energy depends on the fields too: exercises all Hessian blocks."""

    n_fields, field_names, space_quadrature = 2, ("a", "b"), 2

    def __init__(self):
        self.inertia = np.array([1.0, 2.0])
        self.body_force = np.array([0.3, -1.0])
        self.length = 1.0
        self.end = None

    def energy(self, x, p):
        return 0.5 * ca.dot(p, p) + 0.25 * ca.dot(x, x) ** 2 + (x[0] * p[1] - 0.5 * x[1] * p[0]) ** 2

    def end_inertia(self):
        return np.array([0.5, 0.5])

    def end_load(self, t):
        return np.tile([0.0, -0.5], (len(np.atleast_1d(t)), 1))


@pytest.mark.parametrize(
    "make",
    [
        lambda: String(3.0, 1.0, 1.0, [0.0, -9.81]),
        lambda: String(3.0, 1.0, 1.0, [0.0, 0.0, -9.81], end=__import__("flexible").EndCondition("mass", 0.7)),
        _ToyField,
    ],
)
def test_ad_tangent_equals_finite_differences(make):
    model = make()
    m = model.n_fields
    rng = np.random.default_rng(3)
    ns, nt = 3, 4
    X0 = np.stack([np.linspace(0, 1, ns + 1) * (0.3 + k) for k in range(m)], axis=1)
    X0[:, -1] -= 1.5 * np.linspace(0, 1, ns + 1)
    mesh = SpaceTimeMesh(1.0, ns, nt, 0.0, 1.0)
    system = SpaceTimeSystem(model, mesh, X0, 0 * X0, np.zeros(m), lambda t: X0[-1] + 0.1 * np.outer(t**2, np.ones(m)))
    z = system.initial_guess() + 0.05 * rng.normal(size=system.size)
    J, _ = system.jacobian(z)
    eps = 1e-6
    fd = np.empty((system.size, system.size))
    for k in range(system.size):
        dz = np.zeros(system.size)
        dz[k] = eps
        fd[:, k] = (system.residual(z + dz) - system.residual(z - dz)) / (2 * eps)
    np.testing.assert_allclose(J.toarray(), fd, atol=1e-7 * max(1, np.abs(fd).max()))


def test_jacobian_is_block_lower_triangular():
    model = String(3.0, 1.0, 1.0, [0.0, -9.81])
    X0, f0, _ = static_equilibrium(model, 5)
    system = SpaceTimeSystem(
        model, SpaceTimeMesh(1.0, 5, 7, 0.0, 2.0), X0, 0 * X0, f0, lambda t: np.tile(X0[-1], (len(t), 1))
    )
    J = system.jacobian(system.initial_guess())[0].tocoo()
    block_of = np.zeros(system.size, int)
    for b, (r0, r1) in enumerate(system.block_ranges()):
        block_of[r0:r1] = b
    assert np.all(block_of[J.col] <= block_of[J.row])


@pytest.mark.parametrize("case, ns, nt", [("line", 12, 60), ("helix", 8, 60)])
def test_march_equals_direct_sparse_lu(case, ns, nt):
    """Two independent linear solvers inside Newton give the same plan."""
    prob = _problem(case, ns, nt)
    a, b = plan_problem(prob, linear_solver="march"), plan_problem(prob, linear_solver="direct")
    assert a.stats.newton.iterations == b.stats.newton.iterations
    np.testing.assert_allclose(a.u, b.u, atol=1e-9 * np.abs(a.u).max())
    np.testing.assert_allclose(a.x, b.x, atol=1e-9)


def test_march_amplification_predicts_the_reverse_courant_limit():
    """The recursion along s is neutral for c h_t / h_s >= 1/2 and amplifies the
    fastest temporal modes below: the estimate must separate good from useless meshes."""
    from flexible.waves import march_amplification

    c = np.ones(4)
    np.testing.assert_allclose(march_amplification(c, 0.1, np.array([0.05, 0.06, 0.1, 1.0])), 1.0)
    assert march_amplification(np.array([1.0]), 0.1, 0.049)[0] > 1.0
    ok = _bar(40, 320, "composite_step")  # c h_t / h_s = 1/2 exactly
    assert ok.stats.march_amplification.initial == pytest.approx(1.0)
    assert ok.stats.analytic_relative_error_max < 2e-3
    # the simultaneous Newton on the discrete problem (the recursive one may instead stall in the round-off)
    bad = plan_problem(
        _problem("bar", 20, 200, "composite_step", method="stfem", check_mesh=False)
    )  # c h_t / h_s = 0.4
    assert bad.stats.march_amplification.initial > 1e5
    assert bad.stats.analytic_relative_error_max > 0.5  # the solve "converges" to garbage
    from ffcontrol.planner import PlanError

    with pytest.raises(PlanError, match="too fine in time"):
        plan_problem(_problem("bar", 20, 200))
