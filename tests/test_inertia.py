"""Space-time solvers for a configuration-dependent inertia (``constant_inertia = False``).

The momentum equation then holds the nodal momenta ``Pi = dT/dv`` and forces ``dT/dx`` in place of
``A V`` (:meth:`flexible.spacetime.assembly.SpaceTimeSystem.inertia_terms`).  Three checks: a model
that only declares its constant inertia non-constant gives the very plan of the constant path; a
string written in polar coordinates, whose inertia ``diag(rhoA, rhoA r^2)`` is genuinely
configuration dependent, converges to the Cartesian plan at second order; the exact tangent equals
finite differences of the residual.
"""

import dataclasses

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import solve_banded

from ffcontrol import trajectories as tr
from ffcontrol.errors import PlanError
from ffcontrol.planner import plan_problem
from ffcontrol.problem import ContinuumProblem, GivenPath, SolverOptions
from flexible.models.base import Continuum1D, EndCondition
from flexible.models.laws import make_law
from flexible.models.string import String
from flexible.spacetime import SpaceTimeMesh, SpaceTimeSystem
from flexible.spacetime.elements import lapack_bands, mass_bands
from flexible.spacetime.recursive import SpaceStepping
from problems import beam_problem, string_problem


def _loose(model):
    """The same model, same kinetic energy ``1/2 v . A v``, declared configuration dependent."""
    cls = type(f"Loose{type(model).__name__}", (type(model),), {"constant_inertia": False})
    out = cls.__new__(cls)
    out.__dict__.update({k: v for k, v in model.__dict__.items() if not k.startswith("_kinetic")})
    return out


SOLVERS = ({"method": "stfem-recursive"}, {"method": "stfem"}, {"method": "stfem", "linear_solver": "direct"})


def _partial_beam(**options):
    """Ex. 4.29's beam with only its end's position prescribed and fx, fy actuated."""
    prob = beam_problem("circle", 6, 30, **options)
    return dataclasses.replace(
        prob, servo_components=(0, 1), actuated_components=(0, 1), equilibrium={"anchor": [0.0] * 3, "held": [0, 1]}
    )


@pytest.mark.parametrize(
    "make, solvers",
    [
        (lambda **o: string_problem("mass", 8, 32, **o), SOLVERS),
        (lambda **o: beam_problem("circle", 6, 30, **o), SOLVERS),
        (_partial_beam, SOLVERS[1:2]),
    ],
)
def test_a_constant_inertia_through_the_general_path_gives_the_same_plan(make, solvers):
    """The rope of Ex. 4.25 (with its end mass) and the beam of Ex. 4.29, also with partial servo
    constraints (the direct solve): the same discrete problem, so the same plan to 1e-10 with every
    solver (measured 1e-14)."""
    for options in solvers:
        prob = make(**options)
        ref = plan_problem(prob)
        loose = plan_problem(dataclasses.replace(prob, model=_loose(prob.model)))
        assert not loose.problem.model.constant_inertia
        assert loose.stats.method == ref.stats.method and loose.stats.linear_solver == ref.stats.linear_solver
        scale = np.abs(ref.u).max()
        assert np.abs(loose.u - ref.u).max() < 1e-10 * scale, options
        assert np.abs(loose.x - ref.x).max() < 1e-10 * (1 + np.abs(ref.x).max())
        if ref.contact is not None:
            assert np.abs(loose.contact - ref.contact).max() < 1e-10 * scale
        assert loose.stats.newton.residual < 1e-10


def test_moc_refuses_a_configuration_dependent_inertia():
    prob = string_problem("line", 6, 24, method="moc")
    with pytest.raises(PlanError, match="constant inertia"):
        plan_problem(dataclasses.replace(prob, model=_loose(prob.model)))


# -- a string in polar coordinates --------------------------------------------------------------------
EA, RHOA, FORCE = 10.0, 1.0, 5.0  # linear law: stretch 1 + F / EA = 1.5 under the end force
ANCHOR = np.array([1.0, 0.0])  # s = 0 at rest, away from the polar origin
T_END = 3.5


def _cartesian_path():
    start = ANCHOR + [1.0 + FORCE / EA, 0.0]
    return tr.line(start, start + [-0.5, 1.0], profile="composite_step", t0=1.0, tf=2.5)


def _polar(point):
    """``(r, phi)`` of a Cartesian point (numpy or CasADi)."""
    lib = ca if isinstance(point, ca.SX) else np
    return lib.sqrt(point[0] ** 2 + point[1] ** 2), lib.arctan2(point[1], point[0])


class PolarString(Continuum1D):
    """A planar string with the fields ``(r, phi)``: ``x = r (cos phi, sin phi)``.

    Its stretch is ``|x_s| = sqrt(r_s^2 + r^2 phi_s^2)`` and its kinetic energy
    ``1/2 rhoA (r_t^2 + r^2 phi_t^2)``; at ``s = L`` it carries the prescribed Cartesian force
    ``eta``, whose generalised force ``J^T eta`` (``J = dx/d(r, phi)``) follows the prescribed end, and
    optionally a point mass, ``T_end = 1/2 M (r_t^2 + r^2 phi_t^2)``.
    """

    n_fields, field_names, constant_inertia, space_quadrature = 2, ("r", "phi"), False, 1
    measure_name, measure_limit = "stretch", 1.0

    def __init__(self, end_path, eta, end_mass=0.0):
        self.end_mass = end_mass
        self.EA, self.rhoA, self.length, self.law = EA, RHOA, 1.0, "linear"
        self.constitutive_law = make_law("linear", EA)
        self.body_force = np.zeros(2)
        r, phi = _polar(end_path.expr)
        e_r, e_phi = ca.vertcat(ca.cos(phi), ca.sin(phi)), ca.vertcat(-ca.sin(phi), ca.cos(phi))
        force = ca.vertcat(ca.dot(ca.DM(eta), e_r), r * ca.dot(ca.DM(eta), e_phi))
        self.end = EndCondition("force", force=tr.Trajectory(force, end_path.t, t0=end_path.t0, tf=end_path.tf))

    def energy(self, x, p):
        return self.constitutive_law.energy(ca.sqrt(p[0] ** 2 + (x[0] * p[1]) ** 2))

    def kinetic_energy(self, x, v):
        return 0.5 * self.rhoA * (v[0] ** 2 + (x[0] * v[1]) ** 2)

    def end_kinetic_energy(self, x, v):
        return 0.5 * self.end_mass * (v[0] ** 2 + (x[0] * v[1]) ** 2)

    def end_inertia(self):
        return np.zeros(2)  # unused: the end's inertia is end_kinetic_energy's

    def end_load(self, times):
        return self.end.force(times, 2)

    def needs_tension(self):
        return True

    def strain_measure(self, x, p):
        x, p = np.asarray(x, float), np.asarray(p, float)
        return np.sqrt(p[..., 0] ** 2 + (x[..., 0] * p[..., 1]) ** 2)


def _string_problem(model, path, start, anchor, n_s, n_t):
    return ContinuumProblem(
        kind="rope",
        name="rope",
        scene_name="python",
        model=model,
        elements=n_s,
        t_start=0.0,
        t_end=T_END,
        time_elements=n_t,
        path=GivenPath(path),
        start=tuple(start),
        servo_components=(0, 1),
        actuated_components=(0, 1),
        equilibrium={"anchor": list(anchor), "direction": None},
        solver=SolverOptions(),
    )


def _both_plans(n_s, n_t):
    path = _cartesian_path()
    cartesian = String(
        EA, RHOA, 1.0, [0.0, 0.0], law="linear", end=EndCondition("force", force=tr.constant([FORCE, 0.0]))
    )
    start = path.position(np.array([0.0]))[0]
    cart = plan_problem(_string_problem(cartesian, path, start, ANCHOR, n_s, n_t))
    polar_path = tr.Trajectory(ca.vertcat(*_polar(path.expr)), path.t, t0=path.t0, tf=path.tf)
    polar = plan_problem(
        _string_problem(PolarString(path, [FORCE, 0.0]), polar_path, _polar(start), _polar(ANCHOR), n_s, n_t)
    )
    return cart, polar


def _cartesian_actuation(polar):
    """The polar generalised actuation as a Cartesian force: ``u = J^{-T} u_polar`` at ``s = 0``."""
    r, phi = polar.x[:, 0, 0], polar.x[:, 0, 1]
    J = np.array([[np.cos(phi), -r * np.sin(phi)], [np.sin(phi), r * np.cos(phi)]]).transpose(2, 0, 1)
    return np.linalg.solve(J.transpose(0, 2, 1), polar.u[:, :, None])[:, :, 0]


def test_a_string_in_polar_coordinates_converges_to_the_cartesian_plan():
    """The same string and motion in ``(r, phi)``: the two discretisations differ, and the difference
    of their actuations falls at second order (composite step, C^3; measured RMS orders 2.09, 2.07 on
    4 x 12, 8 x 24, 16 x 48; the maximum is 2e-2, 7e-3, 2.7e-3 of the largest force, still
    pre-asymptotic), and so does that of the actuated end's path (RMS orders 1.69, 2.17)."""
    du, dx, du_max = [], [], []
    for k in range(3):
        cart, polar = _both_plans(4 * 2**k, 12 * 2**k)
        assert polar.stats.method == "stfem-recursive" and polar.stats.newton.residual < 1e-10
        assert polar.travel_time == pytest.approx(cart.travel_time, rel=1e-9)  # the planner's wave speeds
        d = _cartesian_actuation(polar) - cart.u
        du.append(np.sqrt(np.mean(d**2)) / np.abs(cart.u).max())
        du_max.append(np.abs(d).max() / np.abs(cart.u).max())
        r, phi = polar.x[:, 0, 0], polar.x[:, 0, 1]
        dx.append(np.sqrt(np.mean((np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1) - cart.x[:, 0]) ** 2)))
    orders_u, orders_x = np.log2(np.divide(du[:-1], du[1:])), np.log2(np.divide(dx[:-1], dx[1:]))
    assert np.all(orders_u > 1.9) and np.all(orders_u < 2.2), orders_u
    assert np.all(orders_x > 1.6), orders_x
    assert du_max[2] < du_max[1] < du_max[0] < 0.03, du_max


def test_wave_speeds_relative_to_the_configuration_dependent_mass_matrix():
    """Squared wave speeds do not depend on the coordinates: in polar ones ``dn/dp = J^T H J`` and the
    mass matrix is ``rhoA J^T J``, whose generalised eigenvalues are the Cartesian string's."""
    polar = PolarString(_cartesian_path(), [FORCE, 0.0])
    cartesian = String(EA, RHOA, 1.0, [0.0, 0.0], law="linear")
    rng = np.random.default_rng(4)
    x = np.stack([rng.uniform(0.5, 2.0, 20), rng.uniform(-3.0, 3.0, 20)], axis=1)
    p = rng.normal(size=(20, 2))
    r, phi = x[:, 0], x[:, 1]
    J = np.array([[np.cos(phi), -r * np.sin(phi)], [np.sin(phi), r * np.cos(phi)]]).transpose(2, 0, 1)
    expected = cartesian.squared_wave_speeds(x, np.einsum("nij,nj->ni", J, p))
    np.testing.assert_allclose(polar.squared_wave_speeds(x, p), expected, rtol=1e-12, atol=1e-12 * EA)


def test_the_solvers_agree_on_a_configuration_dependent_inertia():
    """Space stepping, the simultaneous Newton with block forward substitution and with a sparse LU
    solve the same discrete polar problem; Newton's quadratic convergence shows the exact tangent."""
    path = _cartesian_path()
    start = path.position(np.array([0.0]))[0]
    polar_path = tr.Trajectory(ca.vertcat(*_polar(path.expr)), path.t, t0=path.t0, tf=path.tf)
    prob = _string_problem(PolarString(path, [FORCE, 0.0]), polar_path, _polar(start), _polar(ANCHOR), 8, 24)
    plans = [plan_problem(dataclasses.replace(prob, solver=SolverOptions(**o))) for o in SOLVERS]
    for p in plans[1:]:
        assert np.abs(p.u - plans[0].u).max() < 1e-8 * np.abs(plans[0].u).max()
        assert np.abs(p.x - plans[0].x).max() < 1e-8
        assert p.stats.newton.iterations <= 7 and p.stats.newton.history[-1] < 1e-10
    assert max(plans[0].stats.newton.per_slab) <= 5
    # the contact forces from the slabs' balances with the nodal momenta: the actuation at s = 0 (an
    # unknown of the simultaneous Newton), and at s = L the end force J^T eta as the momentum equation
    # holds it, projected onto the linear elements in time
    sim = plans[1]
    scale = np.abs(sim.u).max()
    assert np.abs(sim.contact[:, 0] + sim.u).max() < 1e-8 * scale
    mesh = SpaceTimeMesh(1.0, 8, 24, 0.0, T_END)
    eta = prob.model.end_load(mesh.t)
    M_t = mass_bands(mesh.h_t, mesh.n_t)[1:]
    load = mesh.time_load(prob.model.end_load)
    load[0] -= M_t[0, 0] * eta[0]
    projected = np.concatenate([eta[:1], solve_banded((1, 1), lapack_bands(M_t), load)])
    assert np.abs(sim.contact[:, -1] - projected).max() < 1e-8 * scale
    assert np.abs(sim.contact[:, -1] - eta).max() < 1e-2 * scale  # the projection's error


def test_the_tangent_of_a_configuration_dependent_inertia_equals_finite_differences():
    path = _cartesian_path()
    model = PolarString(path, [FORCE, 0.0], end_mass=0.7)
    ns, nt = 3, 4
    mesh = SpaceTimeMesh(1.0, ns, nt, 0.0, 1.0)
    X0 = np.stack([1.0 + 1.5 * mesh.s, 0.2 * mesh.s], axis=1)
    rng = np.random.default_rng(5)
    V0 = 0.3 * rng.normal(size=X0.shape)
    system = SpaceTimeSystem(model, mesh, X0, V0, np.zeros(2), lambda t: X0[-1] + 0.1 * np.outer(t**2, [1.0, 1.0]))
    z = system.initial_guess() + 0.1 * rng.normal(size=system.size)
    J, R = system.jacobian(z)
    np.testing.assert_allclose(R, system.residual(z), rtol=0, atol=1e-14)
    eps = 1e-6
    fd = np.empty((system.size, system.size))
    for k in range(system.size):
        dz = np.zeros(system.size)
        dz[k] = eps
        fd[:, k] = (system.residual(z + dz) - system.residual(z - dz)) / (2 * eps)
    np.testing.assert_allclose(J.toarray(), fd, atol=1e-7 * np.abs(fd).max())
    # every slab's matrix of the space stepping is the diagonal block of that tangent
    stepping = SpaceStepping(system)
    X, V, _ = system.unpack(z)
    m, n = 2, stepping.slab_size
    for i in range(ns):
        _, blocks = stepping._line_residual(i, X, V, 0.0, True)
        ab = stepping._band(blocks)
        kl = ku = stepping.kl
        row, col = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        inside = np.abs(row - col) <= kl
        slab = np.zeros((n, n))
        slab[inside] = ab[kl + ku + (row - col)[inside], col[inside]]  # LAPACK band storage
        # the slab's order is node by node (positions, then rates); the system's line by line
        j, h, c = np.unravel_index(np.arange(n), (nt, 2, m))
        perm = h * nt * m + j * m + c
        b0 = (ns - i) * system.block
        np.testing.assert_allclose(slab, J.toarray()[b0 + perm][:, b0 + perm], atol=1e-13 * np.abs(fd).max())
