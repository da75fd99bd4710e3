"""A slab's equations from the time-element kernel against the rows of the whole space-time system."""

import numpy as np
import pytest

from flexible.models.beam import PlanarBeam
from flexible.models.beam3d import SpatialBeam
from flexible.models.string import EndCondition, String
from flexible.semidiscrete import static_equilibrium
from flexible.spacetime.assembly import SpaceTimeSystem
from flexible.spacetime.mesh import SpaceTimeMesh
from flexible.spacetime.recursive import SpaceStepping, contact_forces


def _models():
    yield "string with end mass", String(3.0, 1.0, 1.0, [0.0, -9.81], end=EndCondition("mass", 0.5)), None
    yield "planar beam", PlanarBeam(50.0, 20.0, 2.0, 1.0, 0.1, 1.0, gravity=(0.0, -9.81)), [0.0, 0.0, 0.0]
    beam = SpatialBeam(60.0, (30.0, 25.0), (3.0, 2.5), 2.0, 1.0, (0.05, 0.04), 0.09, 1.0, (0, 0, -9.81), 0.2)
    yield "spatial beam (configuration-dependent inertia)", beam, [0.0] * 6


@pytest.mark.parametrize("name, model, anchor", list(_models()), ids=lambda v: v if isinstance(v, str) else "")
def test_slab_rows_and_matrix_are_the_systems_block(name, model, anchor):
    ns, nt, m = 4, 10, model.n_fields
    mesh = SpaceTimeMesh(model.length, ns, nt, 0.0, 2.0)
    kwargs = {} if anchor is None else {"anchor": anchor, "held": list(range(m))}
    X0, f0, _ = static_equilibrium(model, ns, **kwargs)
    system = SpaceTimeSystem(model, mesh, X0, np.zeros_like(X0), f0, lambda t: np.tile(X0[-1], (len(t), 1)))
    rng = np.random.default_rng(3)
    X = X0[:, None, :] + 0.05 * rng.standard_normal((ns + 1, nt + 1, m))
    V = 0.3 * rng.standard_normal((ns + 1, nt + 1, m))
    X[:, 0], V[:, 0] = X0, 0.0  # the known initial line
    F = np.tile(f0, (nt + 1, 1))
    z = system.pack(X, V, F)
    J, R_full = system.jacobian(z)
    stepping = SpaceStepping(system)
    ranges = system.block_ranges()
    for i in range(ns - 1, -1, -1):
        above = None if i == ns - 1 else system.row_forces(X, [i + 1])[0][0, 1:]
        R, blocks = stepping._line_residual(i, X, V, stepping._fixed_terms(i, X, V, above), True)
        r0, r1 = ranges[ns - i]

        # slab order: node by node, (momentum | kinematics); the system's: all momentum rows, then kinematics
        def to_system(a):
            return a.reshape(nt, 2, m).transpose(1, 0, 2).reshape(-1)

        scale = np.abs(R_full[r0:r1]).max()
        np.testing.assert_allclose(to_system(R), R_full[r0:r1], rtol=0, atol=1e-12 * scale)
        dense = np.zeros((2 * nt * m, 2 * nt * m))
        for j in range(nt):
            for k in range(3):
                col = j - 1 + k
                if 0 <= col < nt:
                    dense[j * 2 * m : (j + 1) * 2 * m, col * 2 * m : (col + 1) * 2 * m] = blocks[j, k]
        perm = np.arange(2 * nt * m).reshape(nt, 2, m).transpose(1, 0, 2).reshape(-1)
        expected = J[r0:r1, r0:r1].toarray()
        np.testing.assert_allclose(dense[np.ix_(perm, perm)], expected, rtol=0, atol=1e-11 * np.abs(expected).max())
        # the force the slab keeps for the next one is the element row's force on its lower line
        np.testing.assert_allclose(stepping.lower, system.row_forces(X, [i])[0][0, 1:], rtol=0, atol=1e-12 * scale)


def test_contact_forces_of_every_line_at_once_are_those_of_each_line():
    model = String(3.0, 1.0, 1.0, [0.0, -9.81], end=EndCondition("mass", 0.5))
    ns, nt = 5, 12
    mesh = SpaceTimeMesh(model.length, ns, nt, 0.0, 2.0)
    X0, f0, _ = static_equilibrium(model, ns)
    system = SpaceTimeSystem(model, mesh, X0, np.zeros_like(X0), f0, lambda t: np.tile(X0[-1], (len(t), 1)))
    rng = np.random.default_rng(5)
    X = X0[:, None, :] + 0.02 * rng.standard_normal((ns + 1, nt + 1, 2))
    V = 0.1 * rng.standard_normal((ns + 1, nt + 1, 2))
    X[:, 0], V[:, 0] = X0, 0.0
    every = contact_forces(system, X, V)
    for i in range(ns + 1):
        np.testing.assert_allclose(contact_forces(system, X, V, lines=[i])[:, 0], every[:, i], rtol=1e-13, atol=1e-13)
    # at rest in the equilibrium the contact force is the static tension: the weight below the line
    rest = contact_forces(system, np.repeat(X0[:, None], nt + 1, 1), np.zeros((ns + 1, nt + 1, 2)))
    below = model.rhoA * (model.length - mesh.s) + 0.5
    np.testing.assert_allclose(rest[:, :, 1], np.tile(-9.81 * below, (nt + 1, 1)), rtol=1e-10)
    np.testing.assert_allclose(rest[:, :, 0], 0.0, atol=1e-12)
