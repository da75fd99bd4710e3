"""The Exudyn forward model of the spatial beam (ffcontrol.verify.beam3d) against closed-form solutions.

Exudyn's ObjectBeamGeometricallyExact (marked under construction upstream) is checked here for what
the forward model uses it for, its elastic forces: they are the gradient of the SE(3) strain energy of
``element_strains`` (with the hyperelastic correction, of the plan's axial law), a tip moment bends the
circular arc and a tip torque the twist T L / GJ on any mesh, and a small tip force converges to
Timoshenko's deflection at order two.  The dynamic check, torsional waves against the analytic
actuation, is tests/test_beam3d.py's, through the plans it verifies.
"""

import dataclasses

import numpy as np
import pytest

import exudyn as exu
from exudyn.rigidBodyUtilities import EulerParameters2G

from ffcontrol.verify.beam3d import (
    SpatialBeamData,
    add_spatial_beam,
    hold_node,
    rotation_matrix,
    rotation_vector,
    simulate_spatial_beam,
    static_equilibrium,
)
from ffcontrol.verify.beam3d_model import euler_parameters, stored_energy

STOUT = SpatialBeamData(
    EA=50.0, GA2=20.0, GA3=15.0, EI2=1.5, EI3=1.0, GJ=0.3, rhoA=1.0, rhoI2=1e-3, rhoI3=5e-4, rhoJ=1.5e-3, L=1.0
)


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
        solver.InitializeSolver(mbs, exu.SimulationSettings())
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


def test_beam_data_from_model_like_objects_and_refusals():
    """Pairs (GA, EI, rhoI), ``length`` and an ``end_inertia`` method are read like the spatial model
    has them; non-positive stiffnesses and an indefinite end inertia are refused."""

    class Model:
        EA, GJ, rhoA, rhoJ, length = 10.0, 1.0, 2.0, 1e-3, 1.5
        GA, EI, rhoI = (5.0, 6.0), 0.5, (1e-4, 2e-4)
        gravity = np.array([0.0, 0.0, -9.81])
        end_mass = 0.1
        end_inertia_matrix = np.diag([1.0, 2.0, 3.0]) * 1e-3

        def end_inertia(self):
            return np.array([0.1, 0.1, 0.1, 1e-3, 2e-3, 3e-3])

    data = SpatialBeamData.of(Model())
    assert (data.GA2, data.GA3, data.EI2, data.EI3, data.rhoI2, data.rhoI3, data.L) == (5, 6, 0.5, 0.5, 1e-4, 2e-4, 1.5)
    assert data.end_inertia[2][2] == 3e-3 and data.gravity == (0.0, 0.0, -9.81)
    assert SpatialBeamData.of(data) is data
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
