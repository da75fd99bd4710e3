"""The Exudyn forward model of the spatial beam (ffcontrol.verify.beam3d) against closed-form solutions.

Exudyn's ObjectBeamGeometricallyExact (marked under construction upstream) is checked here for what
the forward model uses it for, its elastic forces: they are the gradient of the SE(3) strain energy of
``element_strains`` (with the hyperelastic correction, of the plan's axial law), a tip moment bends the
circular arc and a tip torque the twist T L / GJ on any mesh, and a small tip force converges to
Timoshenko's deflection at order two.  The lumped inertia of the nodal rigid bodies gives torsional
waves that follow d'Alembert's solution, eigenfrequencies that converge to the shaft's and the
cantilever's at order two, and a driven 3-D motion whose energy balance closes at order two in the
time step.  A planar motion agrees with the planar Exudyn beam (ObjectBeamGeometricallyExact2D) at
order two in the mesh.
"""

import dataclasses

import numpy as np
import pytest

import exudyn as exu
from exudyn.itemInterface import LoadForceVector, LoadTorqueVector, MarkerNodeRigid, SensorNode
from exudyn.rigidBodyUtilities import EulerParameters2G

from ffcontrol.verify.beam import add_beam, add_pose_sensors, stored_pose, torque_load
from ffcontrol.verify.beam3d import (
    SpatialBeamData,
    add_spatial_beam,
    hold_node,
    holding_wrench,
    rotation_matrix,
    rotation_vector,
    simulate_spatial_beam,
    static_equilibrium,
)
from ffcontrol.verify.beam3d_model import _skew, euler_parameters, stored_energy
from ffcontrol.verify.integrate import integrate
from flexible.models.beam import PlanarBeam
from flexible.semidiscrete import static_equilibrium as planar_equilibrium

STOUT = SpatialBeamData(
    EA=50.0, GA2=20.0, GA3=15.0, EI2=1.5, EI3=1.0, GJ=0.3, rhoA=1.0, rhoI2=1e-3, rhoI3=5e-4, rhoJ=1.5e-3, L=1.0
)


def _inertia6(J):
    """ObjectRigidBody's inertia list [Jxx, Jyy, Jzz, Jyz, Jxz, Jxy] of a 3 x 3 tensor."""
    J = np.asarray(J, float)
    return [J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]]


def _quiet():
    """Settings that write no solution file (Exudyn's default writes one into the working directory)."""
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    return ss


def _rates(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


def _straight(n, L=1.0, psi=(0.0, 0.0, 0.0)):
    """Nodal fields of the straight beam from the origin along ``d1`` of the rotation ``psi``."""
    X = np.zeros((n + 1, 6))
    X[:, :3] = np.outer(np.linspace(0.0, L, n + 1), rotation_matrix(np.asarray(psi, float))[:, 0])
    X[:, 3:] = psi
    return X


def _system(beam, X, axial_law="hyperelastic", held=False):
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    nodes = add_spatial_beam(mbs, beam, X, axial_law)
    if held:
        hold_node(mbs, nodes[0], X[0])
    return sc, mbs, nodes


def _energy_gradient(beam, positions, rotations, law):
    """Central differences of the stored energy: forces on positions, world moments on rotations."""
    grad, d = np.zeros((len(positions), 6)), 1e-6
    V = lambda x, R: stored_energy(beam, x, R, law)
    for k in range(len(positions)):
        for j in range(3):
            step = np.zeros(3)
            step[j] = d
            xp, xm = positions.copy(), positions.copy()
            xp[k] += step
            xm[k] -= step
            Rp, Rm = rotations.copy(), rotations.copy()
            Rp[k] = rotation_matrix(step) @ rotations[k]
            Rm[k] = rotation_matrix(-step) @ rotations[k]
            grad[k, j] = (V(xp, rotations) - V(xm, rotations)) / (2 * d)
            grad[k, 3 + j] = (V(positions, Rp) - V(positions, Rm)) / (2 * d)
    return grad


@pytest.mark.parametrize("law", ["linear", "hyperelastic"])
def test_elastic_forces_are_the_gradient_of_the_se3_strain_energy(law):
    """At random 3-D states (rotations ~1.5 rad from the reference, stretches up to ~40 %), Exudyn's
    nodal forces and moments (the element plus, for the hyperelastic law, the correction) equal the
    gradient of ``h sum W(log(H_i^-1 H_i+1) / h)`` to 1e-10 of their size (measured 1e-11)."""
    rng = np.random.default_rng(7)
    beam = dataclasses.replace(STOUT, EA=5.0)
    n = 3
    for _ in range(2):
        X = _straight(n, 1.3, (0.5, -1.0, 2.0))
        X[:, :3] += 0.05 * rng.standard_normal((n + 1, 3))
        X[:, 3:] += 0.15 * rng.standard_normal((n + 1, 3))
        _, mbs, nodes = _system(beam, X, law)
        mbs.Assemble()
        solver = exu.MainSolverStatic()
        solver.InitializeSolver(mbs, _quiet())
        solver.ComputeODE2RHS(mbs)
        rhs = np.asarray(solver.GetSystemResidual())[: 7 * (n + 1)].reshape(n + 1, 7)
        positions = X[:, :3]
        rotations = rotation_matrix(X[:, 3:])
        ep = euler_parameters(rotations)
        # Euler-parameter forces are G^T (world moment): solve for the moment
        moments = np.array(
            [np.linalg.lstsq(np.array(EulerParameters2G(e)).T, -q[3:], rcond=None)[0] for e, q in zip(ep, rhs)]
        )
        exudyn_forces = np.concatenate([-rhs[:, :3], moments], axis=1)
        expected = _energy_gradient(beam, positions, rotations, law)
        assert np.max(np.abs(exudyn_forces - expected)) < 1e-10 * np.max(np.abs(expected)) + 1e-8


@pytest.mark.parametrize("psi0", [(0.0, 0.0, 0.0), (0.3, -0.5, 0.7)])
def test_tip_moment_bends_a_circular_arc_on_any_mesh(psi0):
    """A tip moment M about d3 (or d2) bends the cantilever into the arc of radius EI/M: the element is
    exact for constant strains, so one element is as exact as eight (measured 1e-15 .. 1e-11), up to a
    tip angle of 3 rad; the clamp holds a rotated base too."""
    R0 = rotation_matrix(np.asarray(psi0))
    for n in (1, 2, 8):
        for axis, EI in ((2, STOUT.EI3), (1, STOUT.EI2)):
            for M in (0.5, 3.0):
                X = static_equilibrium(STOUT, _straight(n, psi=psi0), tip_moment=M * R0[:, axis])
                rho, angle = EI / M, M * STOUT.L / EI
                # the arc bends towards the material axis that d1 x (moment axis) points away from
                towards = np.cross(R0[:, axis], R0[:, 0])
                exact = rho * np.sin(angle) * R0[:, 0] + rho * (1 - np.cos(angle)) * towards
                assert np.linalg.norm(X[-1, :3] - exact) < 1e-9
                tip = rotation_matrix(X[-1, 3:])
                assert np.allclose(tip, rotation_matrix(angle * R0[:, axis]) @ R0, atol=1e-9)


def test_tip_force_deflection_converges_to_timoshenko_at_order_two():
    """A small tip force F deflects the cantilever by F L^3 / (3 EI) + F L / GA in the limit; the
    element's one-point strain gives exactly ``- F L^3 / (12 EI n^2)`` less (rate 2.00):
    relative errors 23.6, 5.9, 1.5, 0.37 % for n = 1, 2, 4, 8 in the d2 direction (EI3, GA2)."""
    F = 1e-5
    for direction, EI, GA in ((1, STOUT.EI3, STOUT.GA2), (2, STOUT.EI2, STOUT.GA3)):
        errors = []
        for n in (1, 2, 4, 8):
            force = np.zeros(3)
            force[direction] = F
            X = static_equilibrium(STOUT, _straight(n), tip_force=force, axial_law="linear")
            exact = F / (3 * EI) + F / GA
            errors.append(exact - X[-1, direction])
            assert errors[-1] == pytest.approx(F / (12 * EI * n**2), rel=2e-3)
        assert np.all(np.abs(_rates(errors) - 2) < 0.01)


def test_tip_torque_twists_by_TL_over_GJ():
    """A tip torque twists the straight beam uniformly, exactly T L / GJ, also beyond half a turn."""
    for n in (1, 5):
        for T in (1e-3, 0.75):
            X = static_equilibrium(STOUT, _straight(n), tip_moment=(T, 0.0, 0.0))
            s = np.linspace(0.0, STOUT.L, n + 1)
            assert np.allclose(X[:, 3], T * s / STOUT.GJ, atol=1e-9)
            assert np.allclose(X[:, 4:], 0.0, atol=1e-12) and np.allclose(X[:, 1:3], 0.0, atol=1e-12)


def test_axial_law_is_the_plans_hyperelastic_one():
    """Under an axial tip force F the stretch is uniform with N = EA/2 (G - 1/G) = F, i.e.
    G = F/EA + sqrt((F/EA)^2 + 1): 1.4770 at F = 0.4 EA, 0.6770 at F = -0.4 EA (to 1e-12); Exudyn's
    element alone would stretch to 1.4 / 0.6, 5 % and 11 % off."""
    beam = dataclasses.replace(STOUT, EA=5.0)
    for F in (2.0, -2.0):
        f = F / beam.EA
        for law, stretch in (("hyperelastic", f + np.sqrt(f**2 + 1)), ("linear", 1 + f)):
            X = static_equilibrium(beam, _straight(4), tip_force=(F, 0, 0), axial_law=law)
            assert np.allclose(X[:, 0], stretch * np.linspace(0, beam.L, 5), atol=1e-12)


def test_torsional_wave_follows_dalembert():
    """A free-free shaft driven at s = 0 by a torque pulse T(t) = T0 sin^2(pi t / tau), tau = L / c,
    c = sqrt(GJ / rhoJ): the twist is the sum of the images of ``(c / GJ) int T`` reflected at both
    free ends (exact, also at large angles: geometrically exact torsion of a straight beam is linear).
    Simulated over 4 L / c (two round trips) with a peak twist of 2 rad, the largest error of the tip's
    and the base's twist falls at order two: 0.103, 0.029, 0.0067 rad for n = 8, 16, 32 (steps 10 n);
    the axis does not move.  Twisting a straight beam does not stretch it (Gamma1 = 1 exactly), so the
    axial correction is zero here and left out for speed."""
    beam = SpatialBeamData(
        EA=100.0, GA2=50.0, GA3=50.0, EI2=1.0, EI3=1.0, GJ=0.5, rhoA=1.0, rhoI2=1e-3, rhoI3=1e-3, rhoJ=2e-3, L=1.0
    )
    c = np.sqrt(beam.GJ / beam.rhoJ)
    tau, T0 = beam.L / c, 0.5

    def wave(t):  # (c / GJ) int_0^t T
        t = np.clip(t, 0.0, tau)
        return c / beam.GJ * T0 * (t / 2 - tau / (4 * np.pi) * np.sin(2 * np.pi * t / tau))

    def twist_tip(t):
        return 2 * sum(wave(t - (2 * k + 1) * tau) for k in range(4))

    def twist_base(t):
        return wave(t) + 2 * sum(wave(t - 2 * k * tau) for k in range(1, 4))

    t_plan = np.linspace(0.0, 4 * tau, 801)
    u = np.zeros((len(t_plan), 6))
    u[:, 3] = T0 * np.sin(np.pi * np.clip(t_plan, 0, tau) / tau) ** 2
    errors = []
    for n in (8, 16, 32):
        run = simulate_spatial_beam(beam, _straight(n), t_plan, u, 10 * n, axial_law="linear")
        tip = np.unwrap(np.arctan2(run.tip_rotation[:, 2, 1], run.tip_rotation[:, 1, 1]))
        base = np.unwrap(np.arctan2(run.base_rotation[:, 2, 1], run.base_rotation[:, 1, 1]))
        assert np.max(np.abs(run.tip_position - [beam.L, 0, 0])) < 1e-12
        errors.append(max(np.max(np.abs(tip - twist_tip(run.t))), np.max(np.abs(base - twist_base(run.t)))))
    assert np.max(twist_tip(run.t)) == pytest.approx(2.0)
    assert errors[-1] < 0.008 and np.all(_rates(errors) > 1.8), (errors, _rates(errors))


def test_eigenfrequencies_converge_to_the_shaft_and_the_cantilever():
    """Clamped-free, slender (GA = 1e5 EI / L^2, rhoI = 1e-5 rhoA L^2): the first torsional frequency
    is that of the lumped chain, (2 c / h) sin(pi h / 4 L), exactly (to 1e-9), which tends to
    (pi / 2) c / L at order two (-0.64, -0.16, -0.040, -0.010 % for n = 4 .. 32); the first bending
    frequencies about d3 and d2 tend to Euler-Bernoulli's 1.8751^2 sqrt(EI / (rhoA L^4)) from below:
    -1.66, -0.42, -0.108, -0.031 % (n = 4 .. 32; rate 2 until the shear and rotary-inertia terms of
    Timoshenko, -2e-5, show)."""
    beam = SpatialBeamData(
        EA=1e4, GA2=1e5, GA3=1e5, EI2=2.0, EI3=1.0, GJ=0.5, rhoA=1.0, rhoI2=1e-5, rhoI3=1e-5, rhoJ=2e-3, L=1.0
    )
    c = np.sqrt(beam.GJ / beam.rhoJ)
    bending = [1.8751040687**2 * np.sqrt(EI / (beam.rhoA * beam.L**4)) for EI in (beam.EI3, beam.EI2)]
    torsion = np.pi / 2 * c / beam.L
    errors = []
    for n in (4, 8, 16, 32):
        _, mbs, _ = _system(beam, _straight(n), held=True)
        mbs.Assemble()
        omega = np.sqrt(np.abs(mbs.ComputeODE2Eigenvalues(simulationSettings=_quiet())[0]))
        nearest = [omega[np.argmin(np.abs(omega - w))] for w in (*bending, torsion)]
        h = beam.L / n
        assert nearest[2] == pytest.approx(2 * c / h * np.sin(np.pi * h / (4 * beam.L)), rel=1e-9)
        errors.append([(w - exact) / exact for w, exact in zip(nearest, (*bending, torsion))])
    errors = np.array(errors)
    assert np.all(errors < 0) and np.all(np.abs(errors[-1]) < 4e-4)
    assert np.all(_rates(np.abs(errors[:-1])) > 1.9) and np.all(_rates(np.abs(errors[-2:, 2])) > 1.99)


def test_free_vibration_frequency_is_the_eigenfrequency():
    """Released from the static deflection under a small tip force (mostly the first mode), the clamped
    beam's tip swings at the first bending eigenfrequency of the same mesh, less the trapezoidal rule's
    -(omega dt)^2 / 12 (-8.2e-5 at 200 steps a period): the least-squares harmonic fit of eight periods
    gives -9.9e-5 (16 periods at 400 steps: -2.09e-5 against -2.06e-5)."""
    from scipy.optimize import minimize_scalar

    n = 8
    _, mbs, _ = _system(STOUT, _straight(n), held=True)
    mbs.Assemble()
    omega = np.sqrt(np.abs(mbs.ComputeODE2Eigenvalues(simulationSettings=_quiet())[0]))
    omega1 = np.min(omega[omega > 1e-3])
    X0 = static_equilibrium(STOUT, _straight(n), tip_force=(0, 1e-4, 0))
    _, mbs, nodes = _system(STOUT, X0, held=True)
    sensor = mbs.AddSensor(
        SensorNode(nodeNumber=nodes[-1], storeInternal=True, outputVariableType=exu.OutputVariableType.Position)
    )
    mbs.Assemble()
    periods, per_period = 8, 200
    integrate(mbs, periods * 2 * np.pi / omega1, per_period * periods, 1.0)
    t, y = mbs.GetSensorStoredData(sensor)[:, 0], mbs.GetSensorStoredData(sensor)[:, 2]

    def misfit(w):
        basis = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
        return np.linalg.norm(y - basis @ np.linalg.lstsq(basis, y, rcond=None)[0])

    fitted = minimize_scalar(misfit, bounds=(0.9 * omega1, 1.1 * omega1), method="bounded", options={"xatol": 1e-10}).x
    trapezoidal = -((2 * np.pi / per_period) ** 2) / 12
    assert abs(fitted / omega1 - 1 - trapezoidal) < 3e-5


def _energy_error(steps, gravity=(0.0, 0.0, 0.0)):
    """Largest gap between the work of the base's wrench and the change of kinetic, stored and
    gravitational energy of a free 3-D beam with a tilted end body, driven by a pulse for 1 s."""
    beam = dataclasses.replace(
        STOUT,
        EA=10.0,
        gravity=gravity,
        end_mass=0.2,
        end_inertia=((1e-3, 2e-4, 0), (2e-4, 2e-3, 0), (0, 0, 3e-3)),
    )
    n = 4
    X = static_equilibrium(beam, _straight(n))
    # the holding wrench holds the start only: with gravity, its constant moment spins the swung beam up
    u0 = holding_wrench(beam, X)
    shape = np.array([2.0, 3.0, -2.0, 0.2, -0.3, 0.1])

    def wrench(t):
        return u0 + 0.3 * np.sin(np.pi * np.clip(t, 0, 1)) ** 2 * shape

    sc, mbs, nodes = _system(beam, X)
    base = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0]))
    mbs.AddLoad(
        LoadForceVector(
            markerNumber=base, loadVector=[0, 0, 0], loadVectorUserFunction=lambda m, t, l: list(wrench(t)[:3])
        )
    )
    mbs.AddLoad(
        LoadTorqueVector(
            markerNumber=base, loadVector=[0, 0, 0], loadVectorUserFunction=lambda m, t, l: list(wrench(t)[3:])
        )
    )
    outputs = ("Position", "Velocity", "RotationMatrix", "AngularVelocityLocal", "AngularVelocity")
    sensors = {
        (k, o): mbs.AddSensor(
            SensorNode(nodeNumber=k, storeInternal=True, outputVariableType=getattr(exu.OutputVariableType, o))
        )
        for k in nodes
        for o in outputs
    }
    mbs.Assemble()
    integrate(mbs, 1.0, steps, 1.0)
    data = {o: np.stack([mbs.GetSensorStoredData(sensors[(k, o)])[:, 1:] for k in nodes], axis=1) for o in outputs}
    t = mbs.GetSensorStoredData(sensors[(nodes[0], "Position")])[:, 0]
    mass, inertia = beam.nodal_inertia(n)
    rotations = data["RotationMatrix"].reshape(len(t), n + 1, 3, 3)
    kinetic = 0.5 * np.einsum("i,tia,tia->t", mass, data["Velocity"], data["Velocity"])
    kinetic += 0.5 * np.einsum("tia,iab,tib->t", data["AngularVelocityLocal"], inertia, data["AngularVelocityLocal"])
    stored = np.array([stored_energy(beam, x, R) for x, R in zip(data["Position"], rotations)])
    gravitational = -np.einsum("i,tia,a->t", mass, data["Position"], beam.gravity)
    energy = kinetic + stored + gravitational
    w = np.array([wrench(ti) for ti in t])
    power = np.einsum("ta,ta->t", w[:, :3], data["Velocity"][:, 0]) + np.einsum(
        "ta,ta->t", w[:, 3:], data["AngularVelocity"][:, 0]
    )
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    assert np.ptp(kinetic) > 0.05  # it does move
    return np.max(np.abs(energy - energy[0] - work))


def test_driven_3d_motion_balances_energy_at_order_two():
    """Work of the base's force and moment = change of kinetic + stored (hyperelastic) energy, for a
    free beam with a tilted end body driven by a pulse (the tip turns by up to pi, elements stretch up
    to 21 %, 0.84 J of kinetic energy): the gap (time discretisation and the trapezoidal rule of the
    work) falls at order two in the step (measured 1.13e-3, 2.8e-4, 7.1e-5 J)."""
    errors = [_energy_error(steps) for steps in (100, 200, 400)]
    assert np.all(_rates(errors) > 1.9), (errors, _rates(errors))
    assert errors[-1] < 1e-4


def test_planar_motion_agrees_with_the_planar_beam_at_order_two():
    """A beam hanging in the x-y plane under gravity with an end body, driven at s = 0 by a planar force
    and moment, simulated by the planar Exudyn element (consistent mass, midpoint strains) and by the
    spatial model (lumped inertia, SE(3) strains): the tip's x, y and angle agree to 1.6e-3 m, 5.9e-4 m,
    2.8e-3 rad at n = 8 and 4.0e-4, 1.5e-4, 7.5e-4 at n = 16 (rate 2); nothing leaves the plane."""
    model = PlanarBeam(
        EA=20, GA=10, EI=0.5, rhoA=1.0, rhoI=2e-3, L=1.0, gravity=(0, -9.81), end_mass=0.2, end_inertia=1e-3
    )
    beam = SpatialBeamData(
        EA=20, GA2=10, GA3=8, EI2=0.7, EI3=0.5, GJ=0.4, rhoA=1.0, rhoI2=3e-3, rhoI3=2e-3, rhoJ=5e-3, L=1.0,
        gravity=(0, -9.81, 0), end_mass=0.2, end_inertia=np.diag([4e-3, 5e-3, 1e-3]),
    )  # fmt: skip
    t_plan = np.linspace(0.0, 1.0, 401)
    differences = []
    for n in (4, 8, 16):
        X_planar, f0, _ = planar_equilibrium(model, n, anchor=(0, 0, -np.pi / 2 + 0.3))
        u = -f0 + np.outer(np.sin(np.pi * t_plan) ** 2, [0.8, 0.5, 0.1])
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        nodes = add_beam(mbs, model, X_planar)
        top = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0]))
        fx, fy = np.ascontiguousarray(u[:, 0]), np.ascontiguousarray(u[:, 1])
        push = lambda m, t, l: [float(np.interp(t, t_plan, fx)), float(np.interp(t, t_plan, fy)), 0.0]
        mbs.AddLoad(LoadForceVector(markerNumber=top, loadVector=[0, 0, 0], loadVectorUserFunction=push))
        mbs.AddLoad(
            LoadTorqueVector(
                markerNumber=top, loadVector=[0, 0, 0], loadVectorUserFunction=torque_load(t_plan, u[:, 2])
            )
        )
        sensors = add_pose_sensors(mbs, nodes[-1])
        mbs.Assemble()
        integrate(mbs, 1.0, 25 * n, 1.0)
        planar = stored_pose(mbs, sensors)[1]

        X = np.zeros((n + 1, 6))
        X[:, :2], X[:, 5] = X_planar[:, :2], X_planar[:, 2]
        u3 = np.zeros((len(t_plan), 6))
        u3[:, :2], u3[:, 5] = u[:, :2], u[:, 2]
        run = simulate_spatial_beam(beam, X, t_plan, u3, 25 * n)
        assert np.max(np.abs(run.tip_position[:, 2])) == 0 and np.max(np.abs(run.tip_rotation[:, 2, 2] - 1)) == 0
        angle = np.unwrap(np.arctan2(run.tip_rotation[:, 1, 0], run.tip_rotation[:, 0, 0]))
        spatial = np.column_stack([run.tip_position[:, :2], angle])
        differences.append(np.max(np.abs(spatial - planar), axis=0))
    differences = np.array(differences)
    assert np.all(_rates(differences) > 1.8) and np.all(differences[-1] < [5e-4, 2e-4, 1e-3]), differences


def test_held_by_its_holding_wrench_the_beam_stays_at_rest():
    """Started from a coarser mesh's fields (resampled, then equilibrated under gravity with a rotated
    base and a tilted end body) and driven by exactly the wrench that holds it, the beam does not move
    (1e-11 m); the start's offset from the resampled fields and the plan's mismatch are reported."""
    beam = dataclasses.replace(
        STOUT, gravity=(0.0, -3.0, -9.81), end_mass=0.3, end_inertia=((2e-3, 0, 3e-4), (0, 1e-3, 0), (3e-4, 0, 2e-3))
    )
    coarse = static_equilibrium(beam, _straight(3, psi=(0.2, 0.4, -0.3)))
    start = simulate_spatial_beam(beam, coarse, [0.0, 0.1], np.zeros((2, 6)), 1, elements=6).X_start
    t_plan = np.array([-0.2, 0.3])
    u = np.tile(holding_wrench(beam, start), (2, 1))
    run = simulate_spatial_beam(beam, coarse, t_plan, u, 50, elements=6)
    assert run.t[0] == -0.2 and run.t[-1] == pytest.approx(0.3) and len(run.t) == 51
    assert np.max(np.abs(run.tip_position - start[-1, :3])) < 1e-10
    assert np.allclose(run.base_rotation, rotation_matrix(coarse[0, 3:]), atol=1e-12)
    assert run.settings["initial_wrench_mismatch"] < 1e-12
    assert 1e-4 < run.settings["initial_offset_m"] < 0.05 and run.settings["elements"] == 6


def test_rigid_body_inertia_is_the_material_frame_tensor():
    """The nodal rigid bodies take the inertia tensor in their material frame: a free body with products
    of inertia, tumbling from a general angular velocity, follows Euler's equations
    ``J Omega_dot + Omega x J Omega = 0``, ``R_dot = R Omega x`` (integrated by scipy to 1e-12): after
    3 s its rotation matrix differs by 3.2e-5, 8.1e-6, 2.0e-6 for 1000, 2000, 4000 steps (order 2)."""
    from exudyn.itemInterface import NodeRigidBodyEP, ObjectRigidBody
    from scipy.integrate import solve_ivp

    J = np.array([[2.0, 0.3, -0.2], [0.3, 1.0, 0.1], [-0.2, 0.1, 0.5]])
    R0, Omega0, T = rotation_matrix(np.array([0.4, -0.7, 1.2])), np.array([1.5, -0.5, 2.0]), 3.0
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ep0 = euler_parameters(R0)[0]
    # Euler-parameter rates of the world angular velocity R0 Omega0: e_dot = G^T omega / 4
    ep_t = np.array(EulerParameters2G(ep0)).T @ (R0 @ Omega0) / 4
    node = mbs.AddNode(NodeRigidBodyEP(referenceCoordinates=[0, 0, 0, *ep0], initialVelocities=[0, 0, 0, *ep_t]))
    mbs.AddObject(ObjectRigidBody(mass=1.0, inertia=_inertia6(J), nodeNumber=node))
    sensor = mbs.AddSensor(
        SensorNode(nodeNumber=node, storeInternal=True, outputVariableType=exu.OutputVariableType.RotationMatrix)
    )
    mbs.Assemble()
    integrate(mbs, T, 2000, 1.0)
    simulated = mbs.GetSensorStoredData(sensor)[:, 1:].reshape(-1, 3, 3)

    def euler(t, y):
        R, W = y[:9].reshape(3, 3), y[9:]
        return np.concatenate([(R @ _skew(W)).ravel(), np.linalg.solve(J, -np.cross(W, J @ W))])

    exact = solve_ivp(euler, (0, T), np.concatenate([R0.ravel(), Omega0]), rtol=1e-12, atol=1e-12, t_eval=[T])
    assert np.max(np.abs(simulated[-1] - exact.y[:9, -1].reshape(3, 3))) < 1e-5
    assert np.max(np.abs(simulated[0] - R0)) < 1e-12


def test_beam_data_from_model_like_objects_and_refusals():
    """Pairs (GA, EI, rhoI), ``length``, the end body's tensor ``end_rot_inertia`` beside an
    ``end_inertia()`` method (the spatial model's names) are read; a method without a tensor, non-positive
    stiffnesses and an indefinite end inertia are refused.  (Reading zeros for the end body's rotary
    inertia there left the spatial example's tip 0.05 rad off its plan at every mesh.)"""

    class Model:
        EA, GJ, rhoA, rhoJ, length = 10.0, 1.0, 2.0, 1e-3, 1.5
        GA, EI, rhoI = (5.0, 6.0), 0.5, (1e-4, 2e-4)
        gravity = np.array([0.0, 0.0, -9.81])
        end_mass = 0.1
        end_rot_inertia = np.diag([1.0, 2.0, 3.0]) * 1e-3

        def end_inertia(self):
            return np.array([0.1, 0.1, 0.1, 1e-3, 2e-3, 3e-3])

    data = SpatialBeamData.of(Model())
    assert (data.GA2, data.GA3, data.EI2, data.EI3, data.rhoI2, data.rhoI3, data.L) == (5, 6, 0.5, 0.5, 1e-4, 2e-4, 1.5)
    assert np.allclose(data.end_inertia, np.diag([1.0, 2.0, 3.0]) * 1e-3) and data.gravity == (0.0, 0.0, -9.81)
    assert SpatialBeamData.of(data) is data

    class Unknown(Model):
        end_rot_inertia = None

    with pytest.raises(ValueError, match="end_inertia"):
        SpatialBeamData.of(Unknown())
    with pytest.raises(ValueError, match="GJ"):
        dataclasses.replace(STOUT, GJ=0.0)
    with pytest.raises(ValueError, match="end_inertia"):
        dataclasses.replace(STOUT, end_inertia=np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="axial_law"):
        simulate_spatial_beam(STOUT, _straight(2), [0, 1], np.zeros((2, 6)), 2, axial_law="neo-hooke")


def test_rotation_vector_keeps_the_branch_of_the_plan():
    """Beyond half a turn the nearest of the equivalent rotation vectors psi + 2 pi k psi/|psi| is kept."""
    psi = np.array([[0.0, 0.0, 4.0], [0.0, 0.0, 0.0], [1.0, -2.0, 2.0], [0.0, 0.0, 2 * np.pi]])
    R = rotation_matrix(psi)
    assert np.allclose(rotation_vector(R, near=psi), psi, atol=1e-12)
    assert np.allclose(np.linalg.norm(rotation_vector(R), axis=1), [2 * np.pi - 4.0, 0.0, 3.0, 0.0], atol=1e-12)
