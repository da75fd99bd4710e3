"""Independent forward model of the plane-stress membrane (ffcontrol.verify.membrane_model, membrane_simulation)."""

import numpy as np
import pytest

from ffcontrol.verify.membrane_model import MembraneFE
from ffcontrol.verify.membrane_simulation import simulate_membrane

E, NU, RHO, H = 100.0, 0.3, 1.0, 1.0
ORIGIN, SIZE = (0.5, 0.0), (0.5, 0.5)
C_L = np.sqrt(E / (RHO * (1 - NU**2)))  # plane-stress longitudinal speed, 10.48 m/s


def svk_piola(A, E=E, nu=NU, h=H):
    """First Piola–Kirchhoff stress of a homogeneous deformation gradient, written out independently."""
    mu, lb = E / (2 * (1 + nu)), E * nu / (1 - nu**2)
    G = 0.5 * (A.T @ A - np.eye(2))
    return h * A @ (lb * np.trace(G) * np.eye(2) + 2 * mu * G)


def smooth_traction(t_nodes, knots):
    ramp = np.sin(np.pi * t_nodes / t_nodes[-1]) ** 2
    tr = np.zeros((len(t_nodes), len(knots), 2))
    tr[:, :, 0] = -3.0 * ramp[:, None] * np.linspace(1.0, 0.6, len(knots))
    tr[:, :, 1] = 2.0 * ramp[:, None] * np.cos(3.0 * np.arange(len(knots)))
    return tr


KNOTS = np.array([0.0, 0.13, 0.29, 0.5])  # not at mesh nodes (spacing 0.05)


# -- 1. energy balance -------------------------------------------------------------
def test_energy_balance_second_order():
    tn = np.linspace(0.0, 1.0, 21)
    tr = smooth_traction(tn, KNOTS)
    drifts = []
    for steps in (400, 800):
        t, X, right, energy, work, info = simulate_membrane(E, NU, RHO, H, ORIGIN, SIZE, 10, 10, tn, KNOTS, tr, steps)
        assert info["steps"] == steps and not info["stability_limited"]
        assert energy.max() > 0.5  # the load does real work (about 0.93 J)
        d = energy - work
        drifts.append(np.abs(d - d[0]).max() / energy.max())
    assert drifts[0] < 1e-4
    assert 3.5 < drifts[0] / drifts[1] < 4.5  # O(dt^2)


# -- 2. linear momentum ----------------------------------------------------------------
def _edge_force(knots, values):
    """Exact integral of a piecewise-linear traction over the knots."""
    return np.sum(0.5 * (values[1:] + values[:-1]) * np.diff(knots)[:, None], axis=0)


def test_momentum_rate_equals_applied_force():
    tn = np.linspace(0.0, 0.6, 13)
    tr = smooth_traction(tn, KNOTS)
    tr[:, :, 1] += 0.5  # net force in both directions
    t, X, right, energy, work, info = simulate_membrane(E, NU, RHO, H, ORIGIN, SIZE, 10, 10, tn, KNOTS, tr, 300)
    force = np.array([_edge_force(KNOTS, tr[k]) for k in range(len(tn))])  # (N_t, 2)
    impulse = np.concatenate([[np.zeros(2)], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(tn)[:, None], axis=0)])
    p = info["momentum"]
    assert np.abs(impulse).max() > 0.1
    # traction linear in time and substeps aligned with t_nodes: the trapezoidal impulse is exact
    assert np.allclose(p, impulse, rtol=0, atol=1e-12 * np.abs(impulse).max())


def test_edge_load_is_integrated_exactly():
    fe = MembraneFE(E, NU, RHO, H, ORIGIN, SIZE, 10, 10)
    L = fe.edge_load_matrix(KNOTS)
    vals = np.array([[1.0, -2.0], [3.0, 0.5], [-1.0, 1.0], [2.0, 4.0]])
    nodal = L @ vals
    s2 = fe.ref[0, :, 1]
    a, b = KNOTS[:-1, None], KNOTS[1:, None]
    moment = np.sum((b - a) / 6 * (vals[:-1] * (2 * a + b) + vals[1:] * (a + 2 * b)), axis=0)  # int s2 t ds2
    assert np.allclose(nodal.sum(axis=0), _edge_force(KNOTS, vals), rtol=1e-13)
    assert np.allclose(s2 @ nodal, moment, rtol=1e-13)
    with pytest.raises(ValueError, match="cover"):
        fe.edge_load_matrix([0.1, 0.5])


# -- 3. plane wave ---------------------------------------------------------------------
def test_plane_wave_arrives_after_length_over_c_L():
    n1, n2, sigma = 100, 2, 1e-3  # fine along s1: element transit time 0.48 ms
    tn = np.linspace(0.0, 0.07, 701)
    tr = np.zeros((len(tn), 2, 2))
    tr[:, :, 0] = sigma  # uniform push in +s1 from t = 0 on
    t, X, right, energy, work, info = simulate_membrane(E, NU, RHO, H, ORIGIN, SIZE, n1, n2, tn, [0.0, 0.5], tr, 700)
    v = sigma / (RHO * H * C_L)  # particle velocity behind the front
    vx = info["velocities"][:, -1, n2 // 2, 0]  # right edge, middle node
    assert vx.max() > v
    t_arrival = t[np.argmax(vx > v)]  # free end: velocity jumps 0 -> 2 v, half level v
    transit = SIZE[0] / n1 / C_L
    t_expected = SIZE[0] / C_L  # 47.7 ms; the bar speed sqrt(E/rho) would give 50 ms
    assert abs(t_arrival - t_expected) < 2 * transit
    # quiet before the front, free-end doubling after it
    ux = right[:, n2 // 2, 0] - right[0, n2 // 2, 0]
    assert np.abs(ux[t < t_expected - 10 * transit]).max() < 1e-3 * v * t_expected
    after = (t > t_arrival) & (t < t_arrival + 0.005)
    assert 1.7 < vx[after].mean() / v < 2.2


# -- 4. patch test -----------------------------------------------------------------------
def test_patch_homogeneous_deformation():
    n1, n2, size = 5, 3, (0.5, 0.3)
    fe = MembraneFE(E, NU, RHO, H, ORIGIN, size, n1, n2)
    A = np.array([[1.02, 0.03], [-0.05, 0.97]])
    X = fe.ref @ A.T + np.array([0.2, -0.1])
    f = fe.internal_force(X).reshape(n1 + 1, n2 + 1, 2)
    P = svk_piola(A)
    scale = np.abs(P).max() * size[1] / n2
    assert np.abs(f[1:-1, 1:-1]).max() < 1e-12 * scale
    expected = np.zeros_like(f)

    def share(n, length):  # int N_a ds along an edge of n segments
        w = np.full(n + 1, length / n)
        w[[0, -1]] *= 0.5
        return w

    expected[0] += np.outer(share(n2, size[1]), P @ [-1.0, 0.0])
    expected[-1] += np.outer(share(n2, size[1]), P @ [1.0, 0.0])
    expected[:, 0] += np.outer(share(n1, size[0]), P @ [0.0, -1.0])
    expected[:, -1] += np.outer(share(n1, size[0]), P @ [0.0, 1.0])
    assert np.abs(f - expected).max() < 1e-12 * scale
    assert np.abs(expected).max() > 0.1 * scale  # a real stress state


def test_internal_force_is_energy_gradient_and_tangent_consistent():
    fe = MembraneFE(E, NU, RHO, H, ORIGIN, SIZE, 4, 3)
    rng = np.random.default_rng(3)
    X = fe.ref.reshape(-1, 2) + 0.03 * rng.standard_normal((fe.n_nodes, 2))
    f = fe.internal_force(X)
    assert np.allclose(f, fe.internal_force_einsum(X), rtol=0, atol=1e-12 * np.abs(f).max())
    eps = 1e-6
    fd = np.zeros_like(X)
    for a in range(fe.n_nodes):
        for i in range(2):
            Xp, Xm = X.copy(), X.copy()
            Xp[a, i] += eps
            Xm[a, i] -= eps
            fd[a, i] = (fe.elastic_energy(Xp) - fe.elastic_energy(Xm)) / (2 * eps)
    assert np.abs(fd - f).max() < 1e-6 * np.abs(f).max()
    dX = rng.standard_normal(X.shape)
    Kd = fe.tangent_stiffness(X) @ dX.ravel()
    fdK = (fe.internal_force(X + eps * dX) - fe.internal_force(X - eps * dX)).ravel() / (2 * eps)
    assert np.abs(Kd - fdK).max() < 1e-6 * np.abs(Kd).max()


# -- 5. rigid motion and frame indifference --------------------------------------------------
def _rot(phi):
    return np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])


def test_rigid_motion_is_force_free():
    fe = MembraneFE(E, NU, RHO, H, ORIGIN, SIZE, 6, 5)
    R, b = _rot(0.7), np.array([1.0, 1.0])
    X = fe.ref.reshape(-1, 2) @ R.T + b
    assert np.abs(fe.internal_force(X)).max() < 1e-12 * E * H
    assert abs(fe.elastic_energy(X)) < 1e-13 * E * H
    # frame indifference of a strained state; internal forces carry no net force and no torque
    rng = np.random.default_rng(5)
    Y = fe.ref.reshape(-1, 2) + 0.05 * rng.standard_normal((fe.n_nodes, 2))
    fY = fe.internal_force(Y)
    assert np.abs(fY).max() > 1.0
    assert np.allclose(fe.internal_force(Y @ R.T + b), fY @ R.T, rtol=0, atol=1e-12 * np.abs(fY).max())
    assert np.abs(fY.sum(axis=0)).max() < 1e-12 * np.abs(fY).max()
    torque = np.sum(Y[:, 0] * fY[:, 1] - Y[:, 1] * fY[:, 0])
    assert abs(torque) < 1e-12 * np.abs(fY).max()


def test_rotated_start_at_rest_stays_put():
    fe = MembraneFE(E, NU, RHO, H, ORIGIN, SIZE, 6, 6)
    x0 = fe.ref @ _rot(-1.1).T + np.array([0.3, 2.0])
    tn = np.linspace(0.0, 0.5, 6)
    t, X, right, energy, work, info = simulate_membrane(
        E, NU, RHO, H, ORIGIN, SIZE, 6, 6, tn, [0.0, 0.5], np.zeros((6, 2, 2)), 10, x0=x0
    )
    assert info["stability_limited"] and info["steps"] > 10
    assert np.abs(X - x0).max() < 1e-12
    assert np.allclose(right, x0[-1], atol=1e-12)


# -- stability estimate and failure --------------------------------------------------------
def test_unstable_step_raises_with_time():
    tn = np.linspace(0.0, 1.0, 11)
    tr = smooth_traction(tn, KNOTS)
    stable = simulate_membrane(E, NU, RHO, H, ORIGIN, SIZE, 8, 8, tn, KNOTS, tr, 1, cfl=0.95)
    assert stable.info["stability_limited"] and np.isfinite(stable.X).all()
    assert stable.info["dt"] <= 0.95 * stable.info["dt_stable"]
    with pytest.raises(RuntimeError, match=r"non-finite state at t = [0-9.]+ s"):
        simulate_membrane(E, NU, RHO, H, ORIGIN, SIZE, 8, 8, tn, KNOTS, tr, 1, cfl=1.3)
