"""String model: AD stresses and tangents against closed forms, wave speeds (4.23)-(4.27)."""

import numpy as np
import pytest

from flexible.models.base import Continuum1D
from flexible.models.string import String


@pytest.mark.parametrize("law", ["hyperelastic", "linear"])
@pytest.mark.parametrize("d", [1, 2, 3])
def test_stress_and_tangent_match_closed_form(law, d):
    rng = np.random.default_rng(1)
    model = String(EA=3.0, rhoA=2.0, L=1.0, gravity=np.zeros(d), law=law)
    p = rng.normal(size=(50, d))
    p *= (1.2 + rng.random((50, 1))) / np.linalg.norm(p, axis=1, keepdims=True)
    v = np.linalg.norm(p, axis=1)
    N = model.tension(v)
    n, mx, n_p, n_x, m_p, m_x = model.tangent(np.zeros_like(p), p)
    np.testing.assert_allclose(n, (N / v)[:, None] * p, rtol=1e-13)
    # H = B I + (dB/dv / v) p p^T with B = N / v, thesis (4.5)/(4.22), written differently from the code
    dN = 3.0 / 2 * (1 + 1 / v**2) if law == "hyperelastic" else 3.0 * np.ones_like(v)
    B = N / v
    dB = (dN - B) / v
    H = B[:, None, None] * np.eye(d) + (dB / v)[:, None, None] * p[:, :, None] * p[:, None, :]
    np.testing.assert_allclose(n_p, H, rtol=1e-12, atol=1e-12)
    for block in (mx, n_x, m_p, m_x):
        assert np.all(block == 0)
    assert not model.uses_fields()
    # the closed forms used in Newton steps equal automatic differentiation of the energy
    ad = Continuum1D.tangent(model, np.zeros_like(p), p)
    for fast, exact in zip((n, mx, n_p, n_x, m_p, m_x), ad):
        np.testing.assert_allclose(fast, exact, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(model.stress(0 * p, p)[0], Continuum1D.stress(model, 0 * p, p)[0], rtol=1e-13)
    assert Continuum1D.uses_fields(model) is False


def test_hyperelastic_law_inverse_and_linearisation():
    model = String(EA=7.0, rhoA=1.0, L=1.0, gravity=[0.0, -9.81])
    N = np.linspace(-3, 30, 25)
    np.testing.assert_allclose(model.tension(model.stretch_for_tension(N)), N, atol=1e-12)
    # (2.8) is the linearisation of (2.7) about v = 1
    eps = 1e-6
    slope = (model.tension(1 + eps) - model.tension(1 - eps)) / (2 * eps)
    assert slope == pytest.approx(7.0, rel=1e-9)


@pytest.mark.parametrize("d", [1, 2, 3])
def test_generic_wave_speeds_equal_thesis_formulas(d):
    """Eigenvalues of A^-1/2 H A^-1/2 reproduce (4.23)-(4.25): one longitudinal
    speed c sqrt((1 + v^-2)/2) and d - 1 transversal speeds c sqrt((1 - v^-2)/2)."""
    model = String(EA=10.0, rhoA=2.5, L=1.0, gravity=np.zeros(d))
    v = np.linspace(1.05, 6.0, 40)
    direction = np.ones(d) / np.sqrt(d)
    p = v[:, None] * direction[None, :]
    speeds = model.wave_speeds(np.zeros_like(p), p)
    c_long, c_trans = model.analytic_wave_speeds(v)
    np.testing.assert_allclose(speeds[:, -1], c_long, rtol=1e-12)
    for k in range(d - 1):
        np.testing.assert_allclose(speeds[:, k], c_trans, rtol=1e-12)
    # frame indifference: a rotated configuration has the same speeds
    if d >= 2:
        a = 0.7
        R = np.eye(d)
        R[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
        np.testing.assert_allclose(model.wave_speeds(0 * p, p @ R.T), speeds, rtol=1e-12)


def test_slack_string_is_not_hyperbolic():
    model = String(EA=1.0, rhoA=1.0, L=1.0, gravity=[0.0, -9.81])
    p = np.array([[0.0, -0.9], [0.0, -1.1]])
    c2 = model.squared_wave_speeds(0 * p, p)
    assert c2[0, 0] < 0 < c2[1, 0]
    assert np.isnan(model.analytic_wave_speeds(np.array([0.9]))[1][0])


@pytest.mark.parametrize("kw, key", [(dict(EA=0.0), "EA"), (dict(rhoA=-1.0), "rhoA"), (dict(L=np.inf), "L")])
def test_invalid_parameters(kw, key):
    args = dict(EA=1.0, rhoA=1.0, L=1.0, gravity=[0.0, -9.81]) | kw
    with pytest.raises(ValueError, match=key):
        String(**args)
