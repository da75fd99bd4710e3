"""The kinetic energy of a 1-D continuum: the constant-inertia default is ``1/2 v . A v``, and a model with
an inertia that depends on its configuration gets momenta and their derivatives by AD that match finite
differences of its energy."""

import casadi as ca
import numpy as np

from flexible.models.base import Continuum1D
from flexible.models.beam import PlanarBeam
from flexible.models.string import String


class _Pendulums(Continuum1D):
    """Two fields with the inertia of a point on a circle of radius x_0 turning by x_1: T = 1/2 (v_0^2 + x_0^2 v_1^2)."""

    n_fields, field_names, constant_inertia = 2, ("r", "phi"), False
    inertia, body_force, length = np.ones(2), np.zeros(2), 1.0

    def energy(self, x, p):
        return 0.5 * ca.dot(p, p)

    def kinetic_energy(self, x, v):
        return 0.5 * (v[0] ** 2 + x[0] ** 2 * v[1] ** 2)


def test_the_default_is_the_constant_diagonal_inertia():
    rng = np.random.default_rng(1)
    for model in (String(3.0, 1.5, 1.0, [0.0, -9.81]), PlanarBeam(1.0, 2.0, 3.0, 4.0, 5.0, 1.0)):
        x, v = rng.standard_normal((2, 7, model.n_fields))
        pi, tx, pi_v, pi_x, tx_v, tx_x = model.momentum_tangent(x, v)
        np.testing.assert_allclose(pi, model.inertia * v, rtol=1e-15)
        np.testing.assert_allclose(pi_v, np.broadcast_to(np.diag(model.inertia), pi_v.shape), rtol=1e-15)
        assert model.constant_inertia and not (np.any(tx) or np.any(pi_x) or np.any(tx_v) or np.any(tx_x))


def test_a_configuration_dependent_inertia_has_the_momenta_of_its_energy():
    model = _Pendulums()
    rng = np.random.default_rng(2)
    x, v = rng.standard_normal((2, 5, 2))
    pi, tx = model.momentum(x, v)
    np.testing.assert_allclose(pi, np.stack([v[:, 0], x[:, 0] ** 2 * v[:, 1]], axis=1), rtol=1e-14)
    np.testing.assert_allclose(tx, np.stack([x[:, 0] * v[:, 1] ** 2, 0 * x[:, 0]], axis=1), rtol=1e-14, atol=1e-15)
    _, _, pi_v, pi_x, tx_v, tx_x = model.momentum_tangent(x, v)
    eps = 1e-6
    for j in range(2):
        e = np.zeros(2)
        e[j] = eps
        dpi_v = (model.momentum(x, v + e)[0] - model.momentum(x, v - e)[0]) / (2 * eps)
        dpi_x, dtx_x = ((a - b) / (2 * eps) for a, b in zip(model.momentum(x + e, v), model.momentum(x - e, v)))
        np.testing.assert_allclose(pi_v[:, :, j], dpi_v, atol=1e-8)
        np.testing.assert_allclose(pi_x[:, :, j], dpi_x, atol=1e-8)
        np.testing.assert_allclose(tx_x[:, :, j], dtx_x, atol=1e-8)
    np.testing.assert_allclose(tx_v, pi_x.transpose(0, 2, 1), atol=1e-14)  # both are d2T / dx dv
