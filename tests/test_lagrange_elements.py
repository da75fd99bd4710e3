"""Space-time elements of higher degree with the thesis's Galerkin weights (test functions = trial
functions in time): what they do and why ffcontrol plans with bilinear elements.

Degree 1 is the planner's system; degree 2 in time reaches only order 2 (the continuous Bubnov-
Galerkin derivative of even degree k is of order k, of odd degree k + 1), and leaves an O(1) error
in the triangle near the end of the window that the data do not determine."""

import numpy as np
import pytest

from ffcontrol import problem as P
from ffcontrol.planner import prepare_problem
from ffcontrol.scene import examples_dir, load_scene
from flexible.models.string import String
from flexible.spacetime.lagrange import LagrangeSystem, line_matrices, march_amplification_of_degree
from flexible.spacetime.march import BlockForwardSubstitution
from flexible.spacetime.newton import newton
from flexible.waves import march_amplification


def _rates(errors):
    return [float(np.log2(a / b)) for a, b in zip(errors[:-1], errors[1:])]


@pytest.mark.parametrize(
    "stem, sets",
    [
        ("ex4_23_bar", ["rope.elements=10", "time.elements=50"]),
        ("ex4_24_string_line", ["rope.elements=6", "time.elements=18"]),
    ],
)
def test_degree_one_is_the_planners_system(stem, sets):
    import ffcontrol

    scene = load_scene(examples_dir() / f"{stem}.toml", sets + ["solver.method='stfem'"])
    plan = ffcontrol.plan(scene)
    prep = prepare_problem(P.from_scene(scene))
    model, mesh = prep["model"], prep["mesh"]
    system = LagrangeSystem(
        model,
        mesh.n_s,
        mesh.n_t,
        mesh.t_start,
        mesh.t_end,
        1,
        prep["X0"],
        prep["f0"],
        prep["servo"].position,
        space_quadrature=model.space_quadrature,
    )
    pose, rate, _ = prep["servo"].evaluate(system.t)
    z, _ = newton(
        system.jacobian,
        system.residual,
        system.initial_guess(pose, rate),
        BlockForwardSubstitution(system.block_ranges()),
    )
    X, V, F = system.unpack(z)
    u = model.physical_stress(X[0], -F)
    assert np.abs(u - plan.u).max() < 1e-9 * np.abs(plan.u).max()


@pytest.mark.parametrize("degree", [(2, 2), (2, 3), (3, 1)])
def test_exact_tangent(degree):
    model = String(1.0, 1.0, 1.0, [0.0, -1.0], law="hyperelastic")
    n = degree[0] * 3 + 1
    x0 = np.zeros((n, 2))
    x0[:, 1] = -np.linspace(0, 1, n)
    system = LagrangeSystem(
        model, 3, 4, 0.0, 1.0, degree, x0, np.zeros(2), lambda t: x0[-1] + 0.1 * np.atleast_1d(t)[:, None] ** 2
    )
    rng = np.random.default_rng(1)
    z = system.initial_guess(np.tile(x0[-1], (system.nt, 1)), np.zeros((system.nt, 2))) + 1e-2 * rng.standard_normal(
        system.size
    )
    J, _ = system.jacobian(z)
    dz = rng.standard_normal(system.size)
    fd = (system.residual(z + 1e-6 * dz) - system.residual(z - 1e-6 * dz)) / 2e-6
    assert np.abs(J @ dz - fd).max() < 1e-7 * np.abs(fd).max()


class TestTimeDerivativeParity:
    """``y' = cos t`` by the Galerkin weights of the thesis in time: order 2, 2, 4 for degrees 1, 2, 3
    (measured 2.0, 2.0, 3.9-4.0)."""

    rates = {1: (1.9, 2.1), 2: (1.9, 2.1), 3: (3.8, 4.2)}

    @pytest.mark.parametrize("degree", [1, 2, 3])
    def test_order(self, degree):
        errors = []
        for n in (10, 20, 40):
            M, C, _ = line_matrices(degree, n, 4.0 / n)
            t = np.linspace(0.0, 4.0, degree * n + 1)
            y = np.linalg.solve(C.toarray()[1:, 1:], M.toarray()[1:] @ np.cos(t))
            errors.append(np.abs(y - np.sin(t[1:])).max())
        low, high = self.rates[degree]
        assert all(low <= r <= high for r in _rates(errors))


def _bar(degree, elements, steps):
    """The actuation's errors on the determined window and on the whole one (the bench's study)."""
    from ffcontrol.bench.method_studies import degree_bar_errors

    r = degree_bar_errors(degree, elements, steps)
    assert r["failed"] is None
    return r["determined_error"], r["whole_error"]


def test_degree_two_in_time_stays_at_order_two_and_leaves_the_end_undetermined():
    """Measured at 10 x 30 .. 40 x 120: interior 1.2e-2, 5.5e-3, 1.6e-3 (order 1.1, 1.8); whole window
    0.11, 0.16, 0.19; bilinear elements on the same meshes 4.4e-2, 9.1e-3, 2.2e-3 everywhere."""
    interior, whole = zip(*(_bar((2, 2), n, 3 * n) for n in (10, 20, 40)))
    assert max(_rates(interior)) < 2.3  # not order 3
    assert whole[-1] > 0.1 and whole[-1] > whole[0]  # the end of the window does not converge
    linear = [_bar((1, 1), n, 3 * n)[1] for n in (20, 40)]
    assert 1.9 <= _rates(linear)[0] <= 2.2  # the bilinear elements converge on the whole window


def test_periodic_march_amplification():
    for courant in (0.3, 0.45):  # below the bilinear elements' reverse Courant limit 1/2
        assert march_amplification_of_degree(1, 1, courant) == pytest.approx(
            march_amplification(np.array([courant]), 1.0, 1.0)[0], rel=2e-3
        )
    assert march_amplification_of_degree(1, 1, 0.5) == 1.0
    # degree 2: the Galerkin derivative's spectrum reaches w h_t = 4.24 (bilinear: sqrt 3) and the
    # quadratic space element has a stop band: the limit moves to c h_t / h_s = 2
    assert march_amplification_of_degree(2, 2, 1.0) > 1.1 and march_amplification_of_degree(2, 2, 2.0) == 1.0
