"""Method of characteristics (thesis Sec. 4.1, Rem. 4.8, Rem. 4.10, Ex. 4.23): exactness for the
bar at Courant number 1, Riemann invariants (4.47), convergence with interpolation, agreement with
the ST-FEM for the strings of Ex. 4.24/4.25 (and the 3-D helix), slack detection, the exact tangent."""

import numpy as np
import pytest

from ffcontrol import trajectories as tr
from ffcontrol.planner import plan_problem, prepare_problem
from ffcontrol.problem import ContinuumProblem, GivenPath
from flexible.analytic import bar_actuation
from flexible.characteristics import CharacteristicsError, solve_characteristics
from flexible.models.base import EndCondition
from flexible.models.string import String
from flexible.moc_lines import _Line
from flexible.moc_newton import _LineSolver

# the data of Ex. 4.23-4.26: model, mesh, window and motion of the free end
EXAMPLE_DATA = {
    "ex4_23_bar": dict(
        EA=1.0,
        g=[0.0],
        law="linear",
        mass=0.0,
        ns=10,
        t_end=4.0,
        nt=50,
        path=dict(kind="line", displacement=[1.0], profile="smooth_step", t0=1.0, tf=3.0),
    ),
    "ex4_24_string_line": dict(
        EA=1.0,
        g=[0.0, -9.81],
        law="hyperelastic",
        mass=0.0,
        ns=50,
        t_end=6.0,
        nt=150,
        path=dict(kind="line", displacement=[1.0, 1.0], profile="smooth_step", t0=2.0, tf=4.0),
    ),
    "ex4_25_string_mass": dict(
        EA=10.0,
        g=[0.0, -9.81],
        law="hyperelastic",
        mass=1.0,
        ns=50,
        t_end=4.0,
        nt=200,
        path=dict(kind="line", displacement=[1.0, 1.0], profile="smooth_step", t0=1.0, tf=3.0),
    ),
    "ex4_26_string_helix": dict(
        EA=10.0,
        g=[0.0, 0.0, -9.81],
        law="hyperelastic",
        mass=1.0,
        ns=15,
        t_end=10.0,
        nt=149,
        path=dict(
            kind="helix",
            radius=1.0,
            turns=1.0,
            height=5.0,
            axis=[0.0, 0.0, 9.81],
            profile="composite_step",
            t0=2.0,
            tf=8.0,
        ),
    ),
}


def _string(stem, ns=None, nt=None, trajectory=None, **motion):
    """The rope of example ``stem`` in Python, on its mesh or ``ns x nt``; ``motion`` changes its path's data,
    ``trajectory`` replaces the path (a displacement from the equilibrium)."""
    ex = EXAMPLE_DATA[stem]
    data = ex["path"] | {"smoothness": 3} | motion
    kind = data.pop("kind")

    def path(start):
        return (tr.line if kind == "line" else tr.helix)(start, **data)

    end = EndCondition("mass", mass=ex["mass"]) if ex["mass"] else EndCondition()
    d = len(ex["g"])
    return ContinuumProblem(
        kind="rope",
        name="bar" if stem == "ex4_23_bar" else "rope",
        scene_name=stem,
        model=String(ex["EA"], 1.0, 1.0, ex["g"], law=ex["law"], end=end),
        elements=ns or ex["ns"],
        t_start=0.0,
        t_end=ex["t_end"],
        time_elements=nt or ex["nt"],
        path=path if trajectory is None else GivenPath(trajectory, relative=True),
        servo_components=tuple(range(d)),
        actuated_components=tuple(range(d)),
        equilibrium={"anchor": None, "direction": None},
    )


def _moc(prob, **kw):
    prep = prepare_problem(prob)
    mesh = prep["mesh"]
    return solve_characteristics(prep["model"], mesh.s, mesh.t, prep["servo"], **kw), prep


def _bar_moc(ns, nt, profile="smooth_step", **kw):
    """MOC of Ex. 4.23 on [0, 4] s (c = 1) and the analytic actuation (2.22) at its nodes."""
    prep = prepare_problem(_string("ex4_23_bar", profile=profile))
    model, servo = prep["model"], prep["servo"]
    s, t = np.linspace(0.0, model.length, ns + 1), np.linspace(0.0, 4.0, nt + 1)
    r = solve_characteristics(model, s, t, servo, **kw)
    f = bar_actuation(model.EA, model.rhoA, model.length, lambda tt: servo.velocity(tt)[:, 0], t)
    return r, f, prep


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _on(t, t_ref, u_ref):
    return np.stack([np.interp(t, t_ref, u_ref[:, c]) for c in range(u_ref.shape[1])], axis=1)


def _orders(errors, sizes):
    e, h = np.asarray(errors), 1.0 / np.asarray(sizes, float)
    return np.log(e[:-1] / e[1:]) / np.log(h[:-1] / h[1:])


# -- 1. linear bar, Courant number 1 (and 1/integer): exact --------------------------------------


@pytest.mark.parametrize("ns, nt", [(10, 40), (20, 80), (10, 200)])
def test_bar_is_exact_when_the_feet_fall_on_time_nodes(ns, nt):
    """Ex. 4.23: c h_t / h_s = 1 (and 1/5) puts every foot on a node: (2.22) to round-off."""
    r, f, _ = _bar_moc(ns, nt)
    assert _rel(r.f[:, 0], f) < 1e-12
    np.testing.assert_array_equal(r.u, -r.f)
    assert np.all(r.iterations == 1)  # the bar is linear: one Newton step per line
    assert r.residual < 1e-12
    # the net is fixed for constant c: tau = sigma h_s / c
    h_s = 1.0 / ns
    np.testing.assert_allclose(r.net, np.broadcast_to([h_s, -h_s], r.net.shape), rtol=1e-14)


def test_riemann_invariants_are_transported():
    """(4.47) with q = v: h_1 = n - rhoA c v along ds/dt = +c, h_2 = n + rhoA c v along ds/dt = -c."""
    r, _, prep = _bar_moc(10, 40)
    m = prep["model"]
    c = np.sqrt(m.EA / m.rhoA)
    h1, h2 = r.riemann[..., 0], r.riemann[..., 1]
    np.testing.assert_allclose(h1, r.n[..., 0] - m.rhoA * c * r.v[..., 0], atol=1e-15)
    np.testing.assert_allclose(h2, r.n[..., 0] + m.rhoA * c * r.v[..., 0], atol=1e-15)
    scale = m.rhoA * c * np.max(np.abs(r.v))
    # one space step h_s = c h_t: h_1 at (s_k, t_j) reappears at (s_k+1, t_j+1), h_2 at (s_k+1, t_j-1)
    assert np.max(np.abs(h1[:-1, :-1] - h1[1:, 1:])) < 1e-13 * scale
    assert np.max(np.abs(h2[1:, :-1] - h2[:-1, 1:])) < 1e-13 * scale
    # both carry the servo velocity at the free end s = L, where n = 0
    gamma_dot = prep["servo"].velocity(r.t)[:, 0]
    np.testing.assert_allclose(h1[:, -1], -m.rhoA * c * gamma_dot, atol=1e-15)
    # and both are non-trivial (a wave crosses the bar)
    assert np.ptp(h1) > 0.5 and np.ptp(h2) > 0.5


# -- 2. linear bar with interpolation (Courant number != 1) --------------------------------------


@pytest.mark.parametrize(
    "profile, smoothness, order",
    [
        ("composite_step", 3, 2.2),  # C3 (4.105): measured 2.31, 2.33
        ("polynomial", 6, 2.9),  # C6: measured 3.05, 2.98 = the O(h_t^4 / h_s) of the spline
        ("smooth_step", 3, 0.7),  # C1 (4.101), kinks in f: measured 0.77, 0.81
    ],
)
def test_bar_converges_with_interpolation(profile, smoothness, order):
    """Courant number 0.8: the feet need the cubic spline; order measured against (2.22)."""
    errors = []
    for ns in (10, 20, 40):
        prep = prepare_problem(_string("ex4_23_bar", profile=profile, smoothness=smoothness))
        model, servo = prep["model"], prep["servo"]
        s, t = np.linspace(0, 1, ns + 1), np.linspace(0, 4, 5 * ns + 1)
        r = solve_characteristics(model, s, t, servo)
        f = bar_actuation(model.EA, model.rhoA, model.length, lambda tt: servo.velocity(tt)[:, 0], t)
        errors.append(_rel(r.f[:, 0], f))
    assert np.all(_orders(errors, (10, 20, 40)) > order)
    if profile == "smooth_step":
        # the thesis's 10 x 50 mesh: 2.2e-2, against 7.4e-2 of the ST-FEM (docs/theory.md Sec. 6)
        assert errors[0] < 2.5e-2


@pytest.mark.parametrize("ns", [6, 15, 100, 172])
def test_bar_has_no_courant_limit(ns):
    """160 time elements and c h_t / h_s = 0.15, 0.375, 2.5, 4.3: the feet lie several time steps
    away or inside one, and nothing grows (measured 5.7e-6, 1.0e-5, 4.4e-5, 4.7e-5).

    The ST-FEM's space march amplifies for c h_t / h_s < 1/2 (theory.md Sec. 5.3); interpolating
    with a cubic spline is a semi-Lagrangian step, whose amplification is at most 1 for every shift.
    """
    r, f, _ = _bar_moc(ns, 160, profile="composite_step")
    assert _rel(r.f[:, 0], f) < 1e-4


# -- 3. strings: agreement with the ST-FEM and a common limit -----------------------------------

STRINGS = {
    # stem: levels (n_s, n_t) at the scene's Courant numbers, finest level last
    "ex4_24_string_line": [(12, 36), (25, 75), (50, 150), (100, 300)],
    "ex4_25_string_mass": [(12, 48), (25, 100), (50, 200), (100, 400)],
}


@pytest.mark.parametrize("stem", list(STRINGS))
@pytest.mark.slow
def test_strings_agree_with_stfem_under_refinement(stem):
    """C3 data (composite step): the MOC - ST-FEM difference shrinks with order 2 and both approach
    one limit.  Measured (max of |u| relative), 4.24: differences 1.9e-3, 4.1e-4, 1.0e-4, 3.0e-5;
    4.25: 8.9e-4, 2.2e-4, 5.9e-5, 1.7e-5; the finest ST-FEM and MOC plans differ by less than the
    coarse ones from either."""
    levels = STRINGS[stem]
    M, F = [], []
    for ns, nt in levels:
        prob = _string(stem, ns, nt, profile="composite_step")
        M.append(_moc(prob)[0])
        F.append(plan_problem(prob))
    scale = np.max(np.abs(F[-1].u))
    diff = np.array([np.max(np.abs(m.u - f.u)) / scale for m, f in zip(M, F)])
    assert diff[2] < 1.5e-4
    assert np.all(diff[:-1] / diff[1:] > 3.0)
    assert np.min(_orders(diff[[0, -1]], [levels[0][0], levels[-1][0]])) > 1.8
    # both converge to a common limit: each method's error against the *other* method's finest plan falls
    fem_vs_moc = [np.max(np.abs(f.u - _on(f.t, M[-1].t, M[-1].u))) / scale for f in F[:-1]]
    moc_vs_fem = [np.max(np.abs(m.u - _on(m.t, F[-1].t, F[-1].u))) / scale for m in M[:-1]]
    assert np.all(np.diff(fem_vs_moc) < 0) and np.all(np.diff(moc_vs_fem) < 0)
    assert diff[-1] < 0.25 * min(fem_vs_moc[0], moc_vs_fem[0])
    # the MOC is the more accurate of the two at every level
    assert np.all(np.array(moc_vs_fem) < np.array(fem_vs_moc))
    # positions, x(L) = gamma integrated along s (trapezoidal): second order as well
    xdiff = [np.max(np.abs(m.x - f.x)) for m, f in zip(M, F)]
    assert xdiff[2] < 2e-3 and np.all(np.diff(xdiff) < 0)
    np.testing.assert_allclose(M[-1].x[:, -1], F[-1].gamma, atol=1e-12)


@pytest.mark.parametrize(
    "stem, tol_max, tol_rms",
    [
        ("ex4_24_string_line", 1e-3, 3e-4),  # measured 6.1e-4, 2.1e-4
        ("ex4_25_string_mass", 1e-2, 4e-3),  # measured 6.7e-3, 2.5e-3: jumps of u (gamma'' jumps)
        ("ex4_26_string_helix", 1e-3, 5e-4),  # 3-D, double transverse speed; measured 6.7e-4, 3.4e-4
    ],
)
def test_thesis_examples_agree_with_stfem(stem, tol_max, tol_rms):
    """The scenes as given (smooth step (4.101), C1): MOC and ST-FEM on the scene's mesh."""
    prob = _string(stem)
    r, _ = _moc(prob)
    p = plan_problem(prob)
    err = r.u - p.u
    scale = np.max(np.abs(p.u))
    assert np.max(np.abs(err)) / scale < tol_max
    assert np.sqrt(np.mean(np.sum(err**2, axis=1)) / np.mean(np.sum(p.u**2, axis=1))) < tol_rms
    # at rest at both ends of the window: the suspension force g (rhoA L + M), applied upwards
    # (to 1e-7: the interpolation spreads a tiny precursor beyond the cone of Rem. 4.9; measured
    # 1.1e-7, 3.5e-11, 9e-16 relative for the three scenes)
    m = prepare_problem(prob)["model"]
    u_rest = -m.total_mass() * m.gravity
    assert np.max(np.abs(r.u[[0, -1]] - u_rest)) < 3e-7 * np.max(np.abs(u_rest))
    assert np.max(r.iterations) <= 4


def test_ex4_24_coarse_moc_at_the_accuracy_of_the_50x150_stfem():
    """25 x 75 MOC against the 50 x 150 ST-FEM, equally accurate (measured max errors against 400 x 1200
    MOC / ST-FEM references: 6.3e-4 / 7.6e-4 and 6.8e-4 / 7.3e-4): they agree to 1e-3.  How long
    either takes is measured by ``ffcontrol bench``, not asserted here."""
    r, _ = _moc(_string("ex4_24_string_line", 25, 75))
    p = plan_problem(_string("ex4_24_string_line"))
    assert np.max(np.abs(r.u - _on(r.t, p.t, p.u))) / np.max(np.abs(p.u)) < 1e-3


# -- 4. slack and bad input -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "stem, motion, where",
    [
        # the end mass is pulled down at 19.7 m/s^2 > g from t0 = 1 s: the end force reverses
        ("ex4_25_string_mass", dict(displacement=[0.0, -1.0], tf=1.5), "s = 1 m, t = 1.02 s"),
        # free end pulled down at up to 14.8 m/s^2 > g: the tension next to the end reverses
        ("ex4_24_string_line", dict(displacement=[0.0, -3.0], tf=3.0), "s = 0.98 m, t = 2.04 s"),
    ],
)
def test_slack_string_is_refused(stem, motion, where):
    with pytest.raises(ValueError, match="goes slack at " + where.replace(".", r"\.")) as info:
        _moc(_string(stem, **motion))
    assert isinstance(info.value, CharacteristicsError)
    assert "\n" not in str(info.value) and "stretch" in str(info.value)


def test_bad_grids_are_refused():
    prep = prepare_problem(_string("ex4_23_bar"))
    m, servo = prep["model"], prep["servo"]
    t = np.linspace(0, 4, 41)
    with pytest.raises(ValueError, match="uniform"):
        solve_characteristics(m, np.linspace(0, 1, 11), t**1.01, servo)
    with pytest.raises(ValueError, match="from 0 to L"):
        solve_characteristics(m, np.linspace(0, 0.9, 11), t, servo)


# -- rest states, equilibrium input, exact tangent ------------------------------------------------


def test_rest_is_an_exact_steady_state_and_equilibrium_input_is_accepted():
    """A resting servo end gives the statics n = n(L) + rhoA g (L - s) exactly; the rest state may
    also come from the semi-discrete equilibrium X0 (its element forces) with the same result."""
    prep = prepare_problem(_string("ex4_25_string_mass", 20, 40, trajectory=tr.constant([0.0, 0.0])))
    mesh = prep["mesh"]
    r = solve_characteristics(prep["model"], mesh.s, mesh.t, prep["servo"])
    m = prep["model"]
    statics = m.total_mass() * m.gravity - m.body_force * r.s[:, None]
    np.testing.assert_allclose(r.n, np.broadcast_to(statics, r.n.shape), atol=1e-12)
    assert np.max(np.abs(r.v)) < 1e-14
    np.testing.assert_allclose(r.u[0], -prep["f0"], rtol=1e-12)
    # positions: the trapezoidal rule of x_s against the equilibrium's midpoint rule, O(h^2) apart
    assert np.max(np.abs(r.x[0] - prep["X0"])) < 1e-4
    r0 = solve_characteristics(m, mesh.s, mesh.t, prep["servo"], x0=prep["X0"])
    np.testing.assert_allclose(r0.n, r.n, atol=1e-10)


@pytest.mark.parametrize(
    "d, law", [(1, "linear"), (1, "hyperelastic"), (2, "hyperelastic"), (3, "hyperelastic"), (3, "linear")]
)
def test_newton_matrix_equals_finite_differences(d, law):
    """The hand-written Jacobian of one line's equations (feet, projectors, speeds at the mean)."""
    g = np.zeros(d)
    g[-1] = -9.81 if d > 1 else 0.0
    model = String(10.0, 1.0, 1.0, g, law=law)
    rng = np.random.default_rng(d)
    t = np.linspace(0.0, 4.0, 41)
    n_base = np.zeros(d)
    n_base[-1] = -15.0
    if d == 1:
        n_base[0] = 3.0
    Zk = np.concatenate([0.3 * rng.normal(size=(41, d)), n_base + rng.normal(size=(41, d))], axis=1)
    line = _Line(t, Zk, Zk[0], Zk[-1])
    families = [(1, "long"), (-1, "long")] if d == 1 else [(1, "long"), (1, "trans"), (-1, "long"), (-1, "trans")]
    solver = _LineSolver(model, 0.05, t, families, 1e-12, 30)
    tau = rng.uniform(0.01, 0.05, size=(41, len(families))) * np.array([f[0] for f in families])
    y = np.concatenate([Zk + 0.1 * rng.normal(size=Zk.shape), tau], axis=1)
    scale = np.ones((1, solver.nu))
    _, jac = solver.residual(y, line, scale)
    eps = 1e-6
    fd = np.empty_like(jac)
    for i in range(solver.nu):
        dy = np.zeros(solver.nu)
        dy[i] = eps
        fd[:, :, i] = (solver.residual(y + dy, line, scale)[0] - solver.residual(y - dy, line, scale)[0]) / (2 * eps)
    assert np.max(np.abs(jac - fd)) < 1e-6 * np.max(np.abs(jac))
