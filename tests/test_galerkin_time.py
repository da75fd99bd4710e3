"""The continuous Galerkin method in time of Rem. 4.21 on the discrete examples: order 2 against the
exact inverses, the carriage's normal form (Ex. 3.15) and the crane's flat inverse (Ex. 3.17) on its
index-5 equations as they stand, where BDF2's round-off stalls."""

import casadi as ca
import numpy as np
import pytest

from ffcontrol.discrete import _z_down
from ffcontrol.discrete_problem import CarriageProblem, CraneProblem
from ffcontrol.scene import examples_dir, load_scene
from flexible.sequential.bdf import bdf_dae
from flexible.sequential.continuous_galerkin import continuous_galerkin

STEPS = (100, 200, 400)


def _rates(errors):
    return [float(np.log2(a / b)) for a, b in zip(errors[:-1], errors[1:])]


def _carriage(steps):
    from flexible.sequential.normal_form import linear_inverse

    problem = CarriageProblem.from_scene(
        load_scene(examples_dir() / "ex3_15_carriage.toml", [f"time.elements={steps}"])
    )
    t, world = problem.grid(), problem.trajectory
    relative = world.shifted([-float(world.position(t[:1])[0, 0])])
    M, K, B, H = problem.parameters.matrices()
    f, _, _ = linear_inverse(M, K, B, H, relative, t)
    tt, q, qd, qa, w = (ca.SX.sym(n, k) for n, k in (("t", 1), ("q", 2), ("qd", 2), ("qa", 2), ("w", 1)))
    g = ca.substitute(relative.expr[0], relative.t, tt)
    R = ca.Function(
        "carriage", [tt, q, qd, qa, w], [ca.vertcat(ca.DM(M) @ qa + ca.DM(K) @ q - ca.DM(B.T) @ w, ca.DM(H) @ q - g)]
    )
    return R, t, f[:, None]


def _crane(steps, extended=False):
    """The crane's DAE, (3.64) as it stands (index 5) or its minimal extension (Ex. 3.22, index 3), with
    the flat inverse's algebraic unknowns (the extension's dummies are the load's accelerations)."""
    from multibody import crane

    problem = CraneProblem.from_scene(load_scene(examples_dir() / "ex3_17_crane.toml", [f"time.elements={steps}"]))
    p, t = problem.parameters, problem.grid()
    path = _z_down(problem.trajectory)
    r = crane.inverse(path, t, p)
    gamma = problem.trajectory.position(t)
    q0 = np.array([r["s"][0], r["l"][0], gamma[0, 0], -gamma[0, 1]])
    R, na = crane.extended_residual(path, p, extended=extended)
    w = np.zeros((len(t), na))
    w[:, :3] = np.column_stack([r["lam"], r["F"], r["M"]])
    if extended:
        w[:, 3:] = path.acceleration(t)
    return R, na, t, q0, w


class TestCarriage:
    rate = 1.9  # linear elements in time: order 2 (measured 1.96, 1.99)

    def test_order_two_and_more_accurate_than_bdf2(self):
        errors = []
        for steps in STEPS:
            R, t, f = _carriage(steps)
            _, w, info = continuous_galerkin(R, 2, 1, t, np.zeros(2), w0=f[0])
            errors.append(np.abs(w - f).max() / np.abs(f).max())
        assert min(_rates(errors)) >= self.rate
        _, w_bdf, _ = bdf_dae(R, 2, 1, t, np.zeros(2), w0=f[0])
        # measured: 2.7e-4 against BDF2's 2.0e-3 at 400 steps
        assert errors[-1] < 0.25 * np.abs(w_bdf - f).max() / np.abs(f).max()


class TestCraneIndexFive:
    rate = 1.8  # linear elements in time: order 2 (measured 1.98, 1.99 for F; 1.88, 1.98 for M)
    finest_rate = 1.95

    def test_order_two_on_the_index_five_equations(self):
        errors = []
        for steps in STEPS:
            R, na, t, q0, w_exact = _crane(steps)
            _, w, info = continuous_galerkin(R, 4, na, t, q0, w0=w_exact[0])
            assert info["iterations"] <= 10
            errors.append([np.abs(w[:, c] - w_exact[:, c]).max() / np.abs(w_exact[:, c]).max() for c in (1, 2)])
        errors = np.array(errors)
        for c in range(2):  # the trolley's force F and the winch torque M
            assert min(_rates(errors[:, c])) >= self.rate and _rates(errors[:, c])[-1] >= self.finest_rate
        # BDF2 on the same index-5 equations at the finest grid (measured 7.2e-3 and 1.2e-2 against 4.5e-4, 1.2e-3)
        _, w_bdf, _ = bdf_dae(R, 4, na, t, q0, w0=w_exact[0])
        bdf = [np.abs(w_bdf[:, c] - w_exact[:, c]).max() / np.abs(w_exact[:, c]).max() for c in (1, 2)]
        assert np.all(errors[-1] < 0.2 * np.array(bdf))


@pytest.mark.parametrize("stem, route", [("ex3_15_carriage", "cg"), ("ex3_17_crane", "cg_index5")])
def test_the_plans_record_the_galerkin_route(stem, route):
    import ffcontrol

    plan = ffcontrol.plan(load_scene(examples_dir() / f"{stem}.toml"))
    rec = plan.stats.sequential[route]
    assert rec.failed is None and max(rec.max_relative_difference) < 2e-3
    assert route in plan.u_sequential


@pytest.mark.parametrize("elements, steps", [(10, 50), (20, 100)])
def test_on_the_semi_discrete_bar_it_is_the_space_time_method(elements, steps):
    """Rem. 4.21: with continuous weights M_A = L_A, the Galerkin method in time of the semi-discrete
    bar (consistent masses, linear elements) gives the space-time finite elements' equations on the
    tensor-product mesh.  With the quadrature of the space-time servo term (3 Gauss points in time) the
    actuations agree to the Newton tolerance (measured 5e-12 and 7e-11); with 2 points they differ by
    that quadrature's error (7.5e-3 at 10 x 50)."""
    import ffcontrol
    from flexible.sequential.diagnostics import bar_matrices

    sets = [f"rope.elements={elements}", f"time.elements={steps}", "solver.method='stfem'"]
    plan = ffcontrol.plan(load_scene(examples_dir() / "ex4_23_bar.toml", sets))
    M, K, B, H = bar_matrices(elements, "consistent")
    n = M.shape[0]
    tt, q, qd, qa, w = (ca.SX.sym(s, k) for s, k in (("t", 1), ("q", n), ("qd", n), ("qa", n), ("w", 1)))
    traj = plan.trajectory
    gamma = ca.substitute(traj.expr[0], traj.t, tt) - float(traj.position(plan.t[:1])[0, 0])  # displacement
    R = ca.Function(
        "bar", [tt, q, qd, qa, w], [ca.vertcat(ca.DM(M) @ qa + ca.DM(K) @ q - ca.DM(B.T) @ w, ca.DM(H) @ q - gamma)]
    )
    _, u, _ = continuous_galerkin(R, n, 1, plan.t, np.zeros(n), w0=np.zeros(1), points=3)
    assert np.abs(u[:, 0] - plan.u[:, 0]).max() < 1e-9 * np.abs(plan.u).max()
    _, u2, _ = continuous_galerkin(R, n, 1, plan.t, np.zeros(n), w0=np.zeros(1), points=2)
    if elements == 10:
        assert np.abs(u2[:, 0] - plan.u[:, 0]).max() > 1e-4 * np.abs(plan.u).max()  # the test can tell them apart
