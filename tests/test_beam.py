"""Planar geometrically exact beam: wave speeds, stiff limit, momentum, convergence, tangent, inputs."""

from pathlib import Path

import numpy as np
import pytest

from ffcontrol import load_scene, plan, scene_from_dict
from ffcontrol import trajectories as tr
from ffcontrol.planner import plan_problem
from ffcontrol.problem import ContinuumProblem
from flexible.models.beam import PlanarBeam
from flexible.spacetime import SpaceTimeMesh, SpaceTimeSystem

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _beam(**kw):
    args = dict(EA=3.0, GA=2.0, EI=0.7, rhoA=1.3, rhoI=0.4, L=1.0) | kw
    return PlanarBeam(**args)


def _sheared_states(n=30, seed=0):
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-3, 3, n)
    v = rng.uniform(0.6, 2.0, n)  # |x_s|
    beta = rng.uniform(-0.6, 0.6, n)  # shear angle between x_s and d3
    p = np.stack([v * np.cos(theta + beta), v * np.sin(theta + beta), rng.normal(size=n)], axis=1)
    x = np.stack([rng.normal(size=n), rng.normal(size=n), theta], axis=1)
    return x, p, v, beta


def test_vectorial_speeds_equal_componential_formulas():
    """Ex. 4.5/4.6: the speeds from the global (vectorial) tangent of the energy equal the
    componential closed forms (4.33) c1 = sqrt(EI/rhoI), c2 = sqrt(GA/rhoA),
    c3 = sqrt(EA/(2 rhoA) (1 + gamma3^-2)), for sheared and bent states."""
    beam = _beam()
    x, p, v, beta = _sheared_states()
    speeds = np.sort(beam.wave_speeds(x, p), axis=1)
    closed = np.sort(np.stack(beam.analytic_wave_speeds(beam.strain_measure(x, p)), axis=1), axis=1)
    np.testing.assert_allclose(speeds, closed, rtol=1e-12)


def test_closed_form_tangent_equals_automatic_differentiation():
    from flexible.models.base import Continuum1D

    beam = _beam()
    x, p, _, _ = _sheared_states(seed=5)
    for fast, exact in zip(beam.tangent(x, p), Continuum1D.tangent(beam, x, p)):
        np.testing.assert_allclose(fast, exact, rtol=1e-11, atol=1e-11)
    for fast, exact in zip(beam.stress(x, p), Continuum1D.stress(beam, x, p)):
        np.testing.assert_allclose(fast, exact, rtol=1e-12, atol=1e-12)
    assert Continuum1D.uses_fields(beam)


def test_speeds_are_objective():
    """Rotating the frame (positions, slopes and the section angle) leaves the speeds unchanged."""
    beam = _beam()
    x, p, _, _ = _sheared_states(seed=1)
    a = 0.9
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    xr, pr = x.copy(), p.copy()
    xr[:, :2], pr[:, :2] = x[:, :2] @ R.T, p[:, :2] @ R.T
    xr[:, 2] += a
    np.testing.assert_allclose(beam.wave_speeds(xr, pr), beam.wave_speeds(x, p), rtol=1e-12)


def test_thesis_vectorial_formula_holds_without_shear_only():
    """(4.36) writes c3 with v = |x_s| where the componential (4.33) has gamma3 = v cos(beta):
    both agree for a shear-free state (beta = 0) and differ otherwise."""
    beam = _beam()
    x, p, v, beta = _sheared_states(seed=2)
    c3 = np.sqrt(0.5 * beam.EA / beam.rhoA * (1 + 1 / v**2))
    generic = beam.wave_speeds(x, p)
    axial = generic[np.arange(len(v)), np.argmin(np.abs(generic - c3[:, None]), axis=1)]
    free = np.abs(beta) < 1e-12
    p0 = np.stack([v * np.cos(x[:, 2]), v * np.sin(x[:, 2]), p[:, 2]], axis=1)  # beta = 0
    np.testing.assert_allclose(
        np.sort(beam.wave_speeds(x, p0), axis=1),
        np.sort(np.stack([np.full_like(v, np.sqrt(0.7 / 0.4)), np.full_like(v, np.sqrt(2 / 1.3)), c3], axis=1), axis=1),
        rtol=1e-12,
    )
    assert not free.any() and np.max(np.abs(axial - c3)) > 1e-3


def test_ad_tangent_of_the_beam_equals_finite_differences():
    beam = _beam(end_mass=0.3, end_inertia=0.05, gravity=(0.0, -2.0))
    ns, nt = 3, 4
    s = np.linspace(0, 1, ns + 1)
    X0 = np.stack([s, 0.1 * s, 0.2 * s], axis=1)
    mesh = SpaceTimeMesh(1.0, ns, nt, 0.0, 1.0)
    system = SpaceTimeSystem(beam, mesh, X0, 0 * X0, np.zeros(3), lambda t: X0[-1] + 0.1 * np.outer(t**2, np.ones(3)))
    z = system.initial_guess() + 0.05 * np.random.default_rng(4).normal(size=system.size)
    J, _ = system.jacobian(z)
    fd = np.empty((system.size, system.size))
    for k in range(system.size):
        dz = np.zeros(system.size)
        dz[k] = 1e-6
        fd[:, k] = (system.residual(z + dz) - system.residual(z - dz)) / 2e-6
    np.testing.assert_allclose(J.toarray(), fd, atol=1e-7 * np.abs(fd).max())


def _example(stem, elements=10, time_elements=50, t_end=6.0, stiffness=1.0):
    """The beam of Ex. 4.29 (its end on a quarter circle about the anchor) or Ex. 4.30 (on a line), all
    parameters 1 (EA, GA, EI = ``stiffness``), clamped at the origin, C3 motion from 2 s to 4 s."""

    def path(start):
        if stem == "ex4_29_beam_circle":
            return tr.arc(start, [0.0, 0.0], np.pi / 2, profile="composite_step", t0=2.0, tf=4.0, smoothness=3)
        return tr.line(start, [1.0, 1.0, 0.0], profile="composite_step", t0=2.0, tf=4.0, smoothness=3)

    k = stiffness
    return ContinuumProblem(
        kind="beam",
        name="beam",
        scene_name=stem,
        model=PlanarBeam(k, k, k, 1.0, 1.0, 1.0, gravity=(0.0, 0.0)),
        elements=elements,
        t_start=0.0,
        t_end=t_end,
        time_elements=time_elements,
        path=path,
        servo_components=(0, 1, 2),
        actuated_components=(0, 1, 2),
        equilibrium={"anchor": [0.0, 0.0, 0.0], "held": [0, 1, 2]},
    )


def _stiff(nt):
    return _example("ex4_29_beam_circle", time_elements=nt, t_end=5.0, stiffness=1e4)


def _rigid_rod(result):
    """Newton-Euler inverse dynamics of a rigid rod whose end s = L follows (x, y, theta)."""
    g, gv, ga = result.trajectory.evaluate(result.t)
    th, w, dw = g[:, 2], gv[:, 2], ga[:, 2]
    L, rhoA, rhoI = 1.0, 1.0, 1.0
    mass, J = rhoA * L, rhoA * L**3 / 12 + rhoI * L
    e = np.stack([np.cos(th), np.sin(th)], axis=1)
    n = np.stack([-np.sin(th), np.cos(th)], axis=1)
    centre_acc = ga[:, :2] - 0.5 * L * (dw[:, None] * n - w[:, None] ** 2 * e)
    F = mass * centre_acc
    arm = -0.5 * L * e  # from the centre to s = 0
    M = J * dw - (arm[:, 0] * F[:, 1] - arm[:, 1] * F[:, 0])
    return np.column_stack([F, M])


def test_stiff_beam_moves_like_a_rigid_rod():
    """EA = GA = EI = 1e4: the actuation agrees with the rigid rod within 1 %, and the
    remaining difference is the second-order time discretisation (ratio ~4 per halving)."""
    errs = []
    for nt in (50, 100):
        r = plan_problem(_stiff(nt))
        ref = _rigid_rod(r)
        errs.append(np.max(np.abs(r.u - ref), axis=0) / np.max(np.abs(ref), axis=0))
    assert np.all(errs[1] < 0.01), errs[1]
    assert np.all(errs[0] / errs[1] > 3.5), errs


@pytest.mark.parametrize("stem", ["ex4_29_beam_circle", "ex4_30_beam_line"])
def test_momentum_balance_of_the_beam(stem):
    """Rest to rest: the linear impulse of the applied force vanishes up to the final momentum
    (exactly, discretely), and the angular impulse about the origin nearly vanishes."""
    r = plan_problem(_example(stem))
    t, u, x, v = r.t, r.u, r.x, r.v
    ht, hs = t[1] - t[0], r.s[1] - r.s[0]
    w = np.full(len(r.s), hs)
    w[[0, -1]] = hs / 2
    impulse = np.trapezoid(u[:, :2], t, axis=0)
    # discrete identity of the summed momentum equations (no gravity, no end mass here)
    from flexible.spacetime import SpaceTimeMesh

    mesh = SpaceTimeMesh(1.0, len(r.s) - 1, len(t) - 1, t[0], t[-1])
    P = np.array([mesh.space_mass(vj[:, :2]).sum(axis=0) for vj in v])
    F = -u[:, :2]
    identity = P[-1] - 0.5 * (P[0] + P[1]) - impulse - ht * (F[0] / 3 + F[1] / 6)
    assert np.max(np.abs(identity)) < 1e-9
    scale = np.trapezoid(np.abs(u), t, axis=0)
    assert np.all(np.abs(impulse) < 0.02 * scale[:2])
    # angular impulse about the origin: applied torque plus moment of the applied force
    torque = u[:, 2] + x[:, 0, 0] * u[:, 1] - x[:, 0, 1] * u[:, 0]
    assert abs(np.trapezoid(torque, t)) < 0.02 * np.trapezoid(np.abs(torque), t)


@pytest.mark.slow
def test_self_convergence_order_two():
    """Ex. 4.29 (composite step, C^3): differences between successive meshes (10 x 50 up to
    80 x 400) fall with an order approaching 2 (measured 1.72, 1.88)."""
    us = []
    for ns in (10, 20, 40, 80):
        r = plan_problem(_example("ex4_29_beam_circle", ns, 5 * ns))
        us.append(r.u[:: ns // 10])  # on the coarsest time nodes
    diffs = [np.max(np.abs(us[k + 1] - us[k])) for k in range(3)]
    orders = np.log2(np.array(diffs[:-1]) / np.array(diffs[1:]))
    assert orders[0] > 1.6 and orders[1] > 1.8 and orders[1] > orders[0], (diffs, orders)


def test_unknowns_match_the_thesis_count():
    """Ex. 4.29 at 10 x 50: the thesis's 3450 unknowns are 11*50*3 positions + as many velocities
    + 50*3 actuation values, i.e. velocities kept (not eliminated)."""
    r = plan_problem(_example("ex4_29_beam_circle"))
    assert r.stats.unknowns == 3450 == 11 * 50 * 3 * 2 + 50 * 3


def _pinned(**traj):
    return scene_from_dict(
        {
            "gravity": [0.0, -9.81],
            "time": {"end": 5.0, "elements": 50},
            "beam": {
                "EA": 50.0,
                "GA": 50.0,
                "EI": 5.0,
                "rhoA": 1.0,
                "rhoI": 0.1,
                "L": 1.0,
                "elements": 10,
                "anchor": [0.0, 0.0, -np.pi / 2],
                "servo": ["x", "y"],
                "actuation": ["fx", "fy"],
                "end": {"mass": 0.5},
            },
            "trajectory": traj
            or {"kind": "line", "displacement": [0.3, 0.0, 0.0], "profile": "composite_step", "t0": 1.5, "tf": 3.5},
        }
    )


def test_partial_servo_pinned_beam():
    """A beam on a pin (no torque at s = 0) whose end is steered in (x, y) only: solved with the
    direct solver, the end follows (x, y), the torque stays zero and the weight is carried."""
    r = plan(_pinned())
    assert r.stats.linear_solver == "direct" and r.stats.servo == ["x", "y"]
    np.testing.assert_allclose(r.u[:, 2], 0.0)
    np.testing.assert_allclose(r.u[0, :2], [0.0, 1.5 * 9.81], atol=1e-8)
    assert r.stats.servo_error_max < 1e-3
    assert np.max(np.abs(r.x[:, -1, 2] - r.x[0, -1, 2])) > 1e-3  # the end's angle is free and moves


@pytest.mark.parametrize(
    "override, text",
    [
        ("beam.EI=0", "beam.EI: must be > 0"),
        ("beam.rhoI=-1.0", "beam.rhoI: must be > 0"),
        ("beam.elements=0", "beam.elements: must be >= 1"),
        ('beam.servo=["x", "q"]', "beam.servo: must be distinct names"),
        ('beam.servo=["x", "y"]', "beam.actuation: 2 servo fields need as many"),
        # three components make it a spatial beam, whose anchor pose has six
        ("gravity=[0.0, 0.0, -9.81]", "beam.anchor: must have 6 components"),
        ("rope.EA=1.0", "rope.EA: does not apply"),
        ("trajectory.sweep=inf", "trajectory.sweep: must be finite"),
    ],
)
def test_bad_beam_input(override, text):
    from ffcontrol.scene import SceneError

    with pytest.raises(SceneError, match=text.replace("[", r"\[")):
        load_scene(EXAMPLES / "ex4_29_beam_circle.toml", [override])


def test_a_planar_beam_named_so_refuses_a_spatial_gravity_and_spatial_data():
    from ffcontrol.scene import SceneError

    planar = ['scene.kind="beam"']
    with pytest.raises(SceneError, match="^gravity: a planar beam needs 2 components .* scene.kind = 'beam3d'"):
        load_scene(EXAMPLES / "ex4_29_beam_circle.toml", planar + ["gravity=[0.0, 0.0, -9.81]"])
    with pytest.raises(SceneError, match=r"^beam.EI: a planar beam has one bending stiffness"):
        load_scene(EXAMPLES / "ex4_29_beam_circle.toml", planar + ["beam.EI=[1.0, 2.0]"])
