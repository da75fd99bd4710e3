"""Static equilibrium (Sec. 3.1): published lengths, suspension force, exact discrete identity."""

import numpy as np
import pytest

from flexible.models.base import EndCondition
from flexible.models.string import String
from flexible.semidiscrete import static_equilibrium


def _length(X):
    return np.sum(np.linalg.norm(np.diff(X, axis=0), axis=1))


def test_ex4_24_length():
    """Thesis Ex. 4.24: l(0) = 9.985 with 50 elements (continuum 9.987)."""
    model = String(1.0, 1.0, 1.0, [0.0, -9.81])
    X, f0, _ = static_equilibrium(model, 50)
    assert _length(X) == pytest.approx(9.985, abs=0.005)
    np.testing.assert_allclose(f0, [0.0, -9.81], atol=1e-10)  # thesis f0 = -g e_y


@pytest.mark.parametrize("d, n", [(2, 50), (3, 15)])
def test_ex4_25_and_4_26_length(d, n):
    """Ex. 4.25/4.26: l(0) = 3.258 and suspension force of magnitude 2 g."""
    g = np.zeros(d)
    g[-1] = -9.81
    model = String(10.0, 1.0, 1.0, g, end=EndCondition("mass", 1.0))
    X, f0, _ = static_equilibrium(model, n)
    assert _length(X) == pytest.approx(3.258, abs=5e-4)
    np.testing.assert_allclose(f0, 2 * g, atol=1e-10)


@pytest.mark.parametrize("law", ["hyperelastic", "linear"])
def test_discrete_length_is_midpoint_rule(law):
    """With consistent loads the tension of element e is the continuum tension at
    its midpoint, so l_h = sum h v(N(s_mid)) exactly -- also for stretches of
    several hundred reached from the unstretched start."""
    EA, M, n = 0.02, 0.5, 40
    model = String(EA, 1.0, 1.0, [0.0, -9.81], law=law, end=EndCondition("mass", M))
    X, f0, info = static_equilibrium(model, n)
    s_mid = (np.arange(n) + 0.5) / n
    N = 9.81 * (1.0 - s_mid + M)
    expected = np.sum(model.stretch_for_tension(N)) / n
    assert _length(X) == pytest.approx(expected, rel=1e-10)
    assert np.max(np.linalg.norm(np.diff(X, axis=0), axis=1) * n) > 100
    assert info["load_steps"][-1] == 1.0


def test_prescribed_end_force_tilts_the_rope():
    """A horizontal end force (Rem. 2.3): the static force balance of the whole rope holds."""
    eta = np.array([3.0, 0.0])
    model = String(5.0, 1.0, 1.0, [0.0, -9.81], end=EndCondition("force", force=lambda t: np.tile(eta, (len(t), 1))))
    X, f0, info = static_equilibrium(model, 30)
    assert info["load_steps"][-1] == 2.0  # the sideways load was blended in after stretching
    # f0 = n(0) balances weight and end force: n(0) = rhoA L g + eta
    np.testing.assert_allclose(f0, np.array([0.0, -9.81]) + eta, atol=1e-9)
    assert X[-1, 0] > 0.1  # the lower end is pulled sideways
