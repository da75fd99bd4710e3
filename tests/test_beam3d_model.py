"""Spatial geometrically exact beam: rotation-vector kinematics, planar reduction, AD tangent, frame
invariance, safe coefficients at psi = 0, wave speeds, the log map, the rigid carry, the end body."""

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import expm, expm_frechet

from flexible.models.base import Continuum1D
from flexible.models.beam import PlanarBeam
from flexible.models.beam3d import (
    _SERIES_BELOW,
    SpatialBeam,
    material_rate,
    rotate,
    rotation_coefficients,
    rotation_matrix,
    rotation_vector,
    skew,
    tangent_operator,
)

PLANAR = [0, 1, 5]  # x, y, psi_z
OUT_OF_PLANE = [2, 3, 4]


def _beam(**kw):
    args = dict(EA=3.0, GA=(2.0, 2.5), EI=(0.7, 0.9), GJ=0.5, rhoA=1.3, rhoI=(0.4, 0.45), rhoJ=0.8, L=1.0) | kw
    return SpatialBeam(**args)


def _vee(A):
    return np.stack([A[..., 2, 1], A[..., 0, 2], A[..., 1, 0]], axis=-1)


def _directions(n, rng):
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def _states(n=12, seed=0, angles=None):
    """Random sheared, stretched, bent and twisted states with Gamma_1 in (0.6, 1.5); with random angles row 0 has psi = 0."""
    rng = np.random.default_rng(seed)
    random_angles = angles is None
    angles = rng.uniform(0, 6, n) if random_angles else np.asarray(angles, float)
    n = len(angles)
    psi = angles[:, None] * _directions(n, rng)
    psi[0] = 0.0 if random_angles else psi[0]
    gamma = np.stack([rng.uniform(0.6, 1.5, n), rng.uniform(-0.4, 0.4, n), rng.uniform(-0.4, 0.4, n)], axis=1)
    x = np.concatenate([rng.normal(size=(n, 3)), psi], axis=1)
    p = np.concatenate([np.einsum("nij,nj->ni", rotation_matrix(psi), gamma), rng.normal(size=(n, 3))], axis=1)
    return x, p


def _energy_function(model, which="energy"):
    x, y = ca.SX.sym("x", 6), ca.SX.sym("y", 6)
    return ca.Function("w", [x, y], [getattr(model, which)(x, y)])


def _reference_energy(model, x, p):
    """W from R = expm(psi x) and R^T R' by the exact Frechet derivative of expm: no model kinematics."""
    out = []
    for xi, pi in zip(x, p):
        S, dS = skew(xi[3:]), skew(pi[3:])
        R, dR = expm_frechet(S, dS)
        g, k = R.T @ pi[:3], _vee(R.T @ dR)
        out.append(
            model.EA / 4 * (g[0] ** 2 - 2 * np.log(g[0]) - 1)
            + 0.5 * (model.GA2 * g[1] ** 2 + model.GA3 * g[2] ** 2)
            + 0.5 * (model.GJ * k[0] ** 2 + model.EI2 * k[1] ** 2 + model.EI3 * k[2] ** 2)
        )
    return np.array(out)


def _fd_tangent(model, x, p, h=1e-6):
    """Central differences of the stresses (n, m) in p and in x, assembled like the tangent's blocks."""
    step = h * np.eye(6)[:, None, :]  # (direction, point, field)
    xs = np.concatenate([x + 0 * step, x + 0 * step, x + step, x - step]).reshape(-1, 6)
    ps = np.concatenate([p + step, p - step, p + 0 * step, p - 0 * step]).reshape(-1, 6)
    n, m = (f.reshape(4, 6, len(x), 6) for f in model.stress(xs, ps))  # one call for every difference
    d_p, d_x = ((f[0] - f[1]) / (2 * h) for f in (n, m)), ((f[2] - f[3]) / (2 * h) for f in (n, m))
    (dn_p, dm_p), (dn_x, dm_x) = d_p, d_x
    return [d.transpose(1, 2, 0) for d in (dn_p, dn_x, dm_p, dm_x)]  # [point, stress, direction]


# -- kinematics and the log map ------------------------------------------------------------------
def test_rotation_matrix_is_the_exponential_and_the_log_map_inverts_it():
    rng = np.random.default_rng(3)
    psi = rng.uniform(0, np.pi - 1e-3, 40)[:, None] * _directions(40, rng)
    psi[:3] = [[0, 0, 0], [1e-13, 0, 0], [0, -2e-9, 1e-9]]
    R = rotation_matrix(psi)
    np.testing.assert_allclose(R, [expm(skew(q)) for q in psi], atol=3e-15)
    np.testing.assert_allclose(rotation_vector(R), psi, atol=2e-15, rtol=1e-13)
    v = rng.normal(size=psi.shape)
    np.testing.assert_allclose(rotate(psi, v), np.einsum("nij,nj->ni", R, v), atol=1e-14)
    np.testing.assert_allclose(rotate(psi, v, transpose=True), np.einsum("nji,nj->ni", R, v), atol=1e-14)
    # near a half turn the skew part vanishes: the axis comes from the symmetric part
    u = _directions(6, rng)
    for delta in (1e-3, 1e-7, 1e-11, 0.0):
        near_pi = (np.pi - delta) * u
        back = rotation_vector(rotation_matrix(near_pi))
        np.testing.assert_allclose(rotation_matrix(back), rotation_matrix(near_pi), atol=1e-14)
        if delta > 0:
            np.testing.assert_allclose(back, near_pi, atol=1e-12)
        else:  # a half turn about u is one about -u
            np.testing.assert_allclose(np.abs(np.einsum("ni,ni->n", back, u)), np.pi, rtol=1e-14)
    # beyond a half turn the principal vector is the shorter one the other way round; near= keeps psi
    big = rng.uniform(np.pi + 1e-3, 2 * np.pi - 1e-3, 20)[:, None] * _directions(20, rng)
    principal = rotation_vector(rotation_matrix(big))
    norms = np.linalg.norm(big, axis=1, keepdims=True)
    np.testing.assert_allclose(principal, big / norms * (norms - 2 * np.pi), atol=1e-13)
    np.testing.assert_allclose(rotation_vector(rotation_matrix(big), near=big + 0.3), big, atol=1e-13)


def _curve(s, c0, c1, c2):
    s = np.asarray(s, float)[..., None]
    return c0 + s * c1 + s**2 * c2 + 0.3 * np.sin(2 * s) * c1[::-1]


@pytest.mark.parametrize("size", [0.0, 1.0, 5.0])
def test_curvature_and_angular_velocity_are_the_axial_vectors_of_r_t_r_prime(size):
    """K = T^T psi' is vee(R^T R') and T psi' is vee(R' R^T), by 5-point differences of R(psi(s));
    the same function of a time derivative is Omega, so the kinetic energy is that of the sections."""
    rng = np.random.default_rng(int(size * 10) + 1)
    c0, c1, c2 = size * _directions(1, rng)[0], rng.normal(size=3), rng.normal(size=3)
    s0, h = 0.2 if size else 0.0, 1e-3  # size 0: the curve passes through psi = 0 at s0
    psi = _curve(np.array(s0), c0, c1, c2)
    dpsi = c1 + 2 * s0 * c2 + 0.6 * np.cos(2 * s0) * c1[::-1]
    stencil = [rotation_matrix(_curve(np.array(s0 + k * h), c0, c1, c2)) for k in (-2, -1, 1, 2)]
    dR = (stencil[0] - 8 * stencil[1] + 8 * stencil[2] - stencil[3]) / (12 * h)
    R = rotation_matrix(psi)
    np.testing.assert_allclose(material_rate(psi, dpsi), _vee(R.T @ dR), atol=1e-10)
    np.testing.assert_allclose(tangent_operator(psi) @ dpsi, _vee(dR @ R.T), atol=1e-10)
    np.testing.assert_allclose(R @ tangent_operator(psi).T, tangent_operator(psi), atol=1e-14)
    a, b = ca.SX.sym("a", 3), ca.SX.sym("b", 3)
    symbolic = ca.Function("k", [a, b], [material_rate(a, b, ca)])
    np.testing.assert_allclose(symbolic(psi, dpsi).full().ravel(), material_rate(psi, dpsi), atol=1e-14)
    model = _beam()
    omega = _vee(R.T @ dR)  # the same curve read as psi(t)
    x, v = np.concatenate([rng.normal(size=3), psi]), np.concatenate([rng.normal(size=3), dpsi])
    T = float(_energy_function(model, "kinetic_energy")(x, v))
    rot = model.rhoJ * omega[0] ** 2 + model.rhoI2 * omega[1] ** 2 + model.rhoI3 * omega[2] ** 2
    np.testing.assert_allclose(T, 0.5 * model.rhoA * v[:3] @ v[:3] + 0.5 * rot, rtol=1e-9)


def test_coefficients_and_their_derivatives_are_finite_and_continuous_at_zero():
    psi = ca.SX.sym("psi", 3)
    coefficients = rotation_coefficients(ca.dot(psi, psi), ca)
    outputs = []
    for f in coefficients:
        g = ca.gradient(f, psi)
        outputs += [f, g, ca.jacobian(g, psi)]
    F = ca.Function("abc", [psi], outputs)
    at_zero = [np.array(v) for v in F(np.zeros(3))]
    for k, (value, hessian) in enumerate(zip((1.0, 0.5, 1 / 6), (-1 / 3, -1 / 12, -1 / 60))):
        np.testing.assert_allclose(at_zero[3 * k], value, rtol=1e-15)
        np.testing.assert_array_equal(at_zero[3 * k + 1], np.zeros((3, 1)))
        np.testing.assert_allclose(at_zero[3 * k + 2], hessian * np.eye(3), rtol=1e-14)
    # the series and the closed forms meet where they switch to rounding, derivatives included
    u = np.array([0.6, 0.0, 0.8]) * np.sqrt(_SERIES_BELOW)
    below, above = ([np.array(v) for v in F((1 + d) * u)] for d in (-1e-12, 1e-12))
    for lo, hi in zip(below, above):
        np.testing.assert_allclose(lo, hi, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("angle", [0.0, 1e-8, 1e-4, 0.1, 1.0, 3.0, 6.0])
def test_energy_gradient_and_hessian_are_finite_and_correct_at_every_angle(angle):
    model = _beam()
    x, p = _states(4, seed=11, angles=np.full(4, angle))
    W = _energy_function(model).map(len(x))(x.T, p.T).full().ravel()
    np.testing.assert_allclose(W, _reference_energy(model, x, p), rtol=1e-12, atol=1e-14)
    tangent = model.tangent(x, p)
    assert all(np.all(np.isfinite(block)) for block in tangent)
    for ad, fd in zip(tangent[2:], _fd_tangent(model, x, p)):
        np.testing.assert_allclose(ad, fd, rtol=1e-6, atol=2e-7)


# -- energy: planar reduction, tangent, frame invariance ------------------------------------------
def test_planar_states_reduce_to_the_planar_beam():
    spatial = _beam()
    planar = PlanarBeam(EA=3.0, GA=2.0, EI=0.9, rhoA=1.3, rhoI=0.45, L=1.0)
    rng = np.random.default_rng(4)
    n = 25
    theta, stretch, shear = rng.uniform(-6, 6, n), rng.uniform(0.6, 2.0, n), rng.uniform(-0.6, 0.6, n)
    x3 = np.stack([rng.normal(size=n), rng.normal(size=n), theta], axis=1)
    p3 = np.stack([stretch * np.cos(theta + shear), stretch * np.sin(theta + shear), rng.normal(size=n)], axis=1)
    x6, p6, v6 = np.zeros((3, n, 6))
    x6[:, PLANAR], p6[:, PLANAR] = x3, p3
    v3 = rng.normal(size=(n, 3))
    v6[:, PLANAR] = v3
    restrict = (lambda a: a[:, PLANAR], lambda a: a[:, PLANAR][:, :, PLANAR])
    for mine, theirs in zip(spatial.tangent(x6, p6), planar.tangent(x3, p3)):
        np.testing.assert_allclose(restrict[mine.ndim - 2](mine), theirs, rtol=1e-12, atol=1e-12)
    n6, m6 = spatial.stress(x6, p6)
    np.testing.assert_allclose(n6[:, OUT_OF_PLANE], 0.0, atol=1e-13)
    np.testing.assert_allclose(m6[:, OUT_OF_PLANE], 0.0, atol=1e-13)
    W6 = _energy_function(spatial).map(n)(x6.T, p6.T).full().ravel()
    W3 = ca.Function("w", [s := ca.SX.sym("x", 3), q := ca.SX.sym("p", 3)], [planar.energy(s, q)]).map(n)
    np.testing.assert_allclose(W6, W3(x3.T, p3.T).full().ravel(), rtol=1e-12)
    T6 = _energy_function(spatial, "kinetic_energy").map(n)(x6.T, v6.T).full().ravel()
    np.testing.assert_allclose(T6, 0.5 * np.einsum("ni,i,ni->n", v3, planar.inertia, v3), rtol=1e-12)
    pi, tx, pi_v, *_ = spatial.momentum_tangent(x6, v6)
    np.testing.assert_allclose(pi[:, PLANAR], planar.inertia * v3, rtol=1e-12)
    np.testing.assert_allclose(pi[:, OUT_OF_PLANE], 0.0, atol=1e-13)
    np.testing.assert_allclose(tx, 0.0, atol=1e-12)
    np.testing.assert_allclose(restrict[1](pi_v), np.broadcast_to(np.diag(planar.inertia), (n, 3, 3)), atol=1e-13)


def test_ad_tangent_equals_differences_of_the_stresses():
    model = _beam()
    x, p = _states(10, seed=7)
    for ad, fd in zip(model.tangent(x, p)[2:], _fd_tangent(model, x, p)):
        np.testing.assert_allclose(ad, fd, rtol=1e-6, atol=2e-7)
    assert Continuum1D.uses_fields(model)


def test_energy_is_frame_invariant():
    """W(Q x + c, log(Q R(psi))) = W(x, psi), the slopes of the moved curve by 5-point differences, for
    either rotation vector of the moved sections (the principal one and the one a turn shorter)."""
    model = _beam()
    W = _energy_function(model)
    rng = np.random.default_rng(5)
    h, s0 = 1e-3, 0.3
    for _ in range(6):
        c0, c1, c2 = rng.uniform(0, 4) * _directions(1, rng)[0], rng.normal(size=3), 0.5 * rng.normal(size=3)
        r0, r1, r2 = rng.normal(size=3), 1.1 * _directions(1, rng)[0], 0.2 * rng.normal(size=3)
        Q, c = rotation_matrix(rng.uniform(0, 3) * _directions(1, rng)[0]), rng.normal(size=3)

        def fields(s, moved, shift=0.0):
            psi, r = _curve(np.array(s), c0, c1, c2), _curve(np.array(s), r0, r1, r2)
            if not moved:
                return np.concatenate([r, psi])
            psi_q = rotation_vector(Q @ rotation_matrix(psi))
            psi_q = psi_q * (1 - shift * 2 * np.pi / np.linalg.norm(psi_q))
            return np.concatenate([Q @ r + c, psi_q])

        for shift in (0.0, 1.0):
            values = []
            for moved in (False, True):
                f = [fields(s0 + k * h, moved, shift) for k in (-2, -1, 1, 2)]
                p = (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h)
                values.append(float(W(fields(s0, moved, shift), p)))
            np.testing.assert_allclose(values[1], values[0], rtol=1e-8)


# -- wave speeds, checks ---------------------------------------------------------------------------
def test_wave_speeds_are_the_six_analytic_ones():
    model = _beam()
    reference, _ = model.straight_configuration(np.array([0.0]), np.zeros(6))
    slope = np.array([[1.0, 0, 0, 0, 0, 0]])
    expected = np.sqrt([0.5 / 0.8, 0.7 / 0.4, 0.9 / 0.45, 2.0 / 1.3, 2.5 / 1.3, 3.0 / 1.3])
    np.testing.assert_allclose(model.wave_speeds(reference, slope)[0], np.sort(expected), rtol=1e-13)
    np.testing.assert_allclose(np.ravel(model.analytic_wave_speeds(1.0)), expected, rtol=1e-15)
    # the mass matrix turns with the state like the stiffness: the same speeds in every state
    x, p = _states(15, seed=9, angles=np.random.default_rng(9).uniform(0, 6, 15))
    analytic = np.sort(np.stack(model.analytic_wave_speeds(model.strain_measure(x, p)), axis=1), axis=1)
    np.testing.assert_allclose(model.wave_speeds(x, p), analytic, rtol=1e-14)
    # and they are the generalised eigenvalues of the AD tangent against the AD mass matrix
    generic = Continuum1D.squared_wave_speeds(model, x, p)
    np.testing.assert_allclose(np.sqrt(generic), analytic, rtol=1e-9)


def test_hyperbolicity_measure_and_rotation_margin():
    model = _beam()
    x, p = _states(5, seed=2)
    gamma, kappa = model.strains(x, p)
    np.testing.assert_allclose(model.strain_measure(x, p), gamma[:, 0])
    assert np.all(gamma[:, 0] > model.measure_limit) and not model.needs_tension()
    np.testing.assert_allclose(model.rotation_margin(x), 2 * np.pi - np.linalg.norm(x[:, 3:], axis=1))
    assert model.rotation_margin(np.r_[np.zeros(3), 7.0, 0, 0]) < 0


# -- configurations, rigid carry, end body, constructor ------------------------------------------------
def test_straight_configuration_is_stress_free():
    model = _beam()
    s = np.linspace(0, 1, 6)
    anchor = np.r_[0.1, -0.2, 0.3, 0.4, -1.2, 2.0]
    X, split = model.straight_configuration(s, anchor)
    assert split is None
    np.testing.assert_allclose(X[-1, :3] - X[0, :3], rotation_matrix(anchor[3:])[:, 0])
    p = np.diff(X, axis=0) / np.diff(s)[:, None]
    for force in model.stress(X[:-1], p):
        np.testing.assert_allclose(force, 0.0, atol=1e-14)


def test_carried_is_a_rigid_motion_of_the_start_and_its_rates_are_exact():
    model = _beam()
    rng = np.random.default_rng(6)
    s = np.linspace(0, 1, 5)
    X0 = np.concatenate([_curve(s, *rng.normal(size=(3, 3))), _curve(s, *(0.8 * rng.normal(size=(3, 3))))], axis=1)
    t = np.linspace(0, 1, 201)
    start = rotation_vector(rotation_matrix(X0[-1, 3:]))
    w = start / np.linalg.norm(start) + 0.3 * rng.normal(size=3)
    w, a = 3.5 * w / np.linalg.norm(w), rng.normal(size=3)  # the end turns through |psi| = pi, up to about 5
    pose = np.concatenate([X0[-1, :3] + np.outer(t**2, a), start + np.outer(t, w)], axis=1)
    rate = np.concatenate([np.outer(2 * t, a), np.broadcast_to(w, (len(t), 3))], axis=1)
    X, V = model.carried(np.r_[X0[:-1], [np.r_[X0[-1, :3], start]]], pose, rate)
    np.testing.assert_allclose(X[-1], pose, atol=1e-12)
    np.testing.assert_allclose(V[-1], rate, atol=1e-12)
    R = rotation_matrix(X[..., 3:])  # (node, time, 3, 3)
    rel = np.einsum("ntji,nmtj->nmti", R, X[None, :, :, :3] - X[:, None, :, :3])  # R_i^T (x_j - x_i)
    np.testing.assert_allclose(rel, np.broadcast_to(rel[:, :, :1], rel.shape), atol=1e-12)
    turn = np.einsum("ntji,mtjk->nmtik", R, R)  # R_i^T R_j
    np.testing.assert_allclose(turn, np.broadcast_to(turn[:, :, :1], turn.shape), atol=1e-12)
    assert np.all(np.linalg.norm(np.diff(X[..., 3:], axis=1), axis=-1) < 0.1)  # continuous through pi
    dt = t[1] - t[0]
    np.testing.assert_allclose((X[:, 2:] - X[:, :-2]) / (2 * dt), V[:, 1:-1], atol=2e-3)


def test_end_body_energy_load_and_inertia():
    J = np.array([[0.3, 0.05, 0.0], [0.05, 0.2, 0.01], [0.0, 0.01, 0.1]])
    model = _beam(gravity=(0.0, 0.0, -9.81), end_mass=0.7, end_inertia=J)
    np.testing.assert_allclose(model.end_inertia(), [0.7, 0.7, 0.7, 0.3, 0.2, 0.1])
    np.testing.assert_allclose(model.end_load([0.0, 1.0]), [[0, 0, -0.7 * 9.81, 0, 0, 0]] * 2)
    np.testing.assert_allclose(model.total_mass(), 1.3 + 0.7)
    assert model.end.kind == "mass" and model.end.mass == 0.7
    x, v = ca.SX.sym("x", 6), ca.SX.sym("v", 6)
    E = ca.Function("e", [x, v], [model.end_kinetic_energy(x, v)])
    rng = np.random.default_rng(8)
    xe, ve = np.r_[rng.normal(size=3), 2.0 * _directions(1, rng)[0]], rng.normal(size=6)
    omega = material_rate(xe[3:], ve[3:])
    np.testing.assert_allclose(float(E(xe, ve)), 0.35 * ve[:3] @ ve[:3] + 0.5 * omega @ J @ omega, rtol=1e-13)
    assert np.all(_beam().end_inertia() == 0) and _beam().end.kind == "free"


def test_the_configuration_dependent_mass_matrix_is_the_hessian_of_the_kinetic_energy():
    model = _beam()
    assert not model.constant_inertia
    x, _ = _states(6, seed=10)
    v = np.random.default_rng(10).normal(size=x.shape)
    pi, tx, pi_v, pi_x, tx_v, tx_x = model.momentum_tangent(x, v)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", pi_v, v), pi, rtol=1e-12, atol=1e-14)  # T quadratic in v
    T = tangent_operator(x[:, 3:])
    D = np.diag(model.inertia[3:])
    np.testing.assert_allclose(pi_v[:, 3:, 3:], T @ D @ np.swapaxes(T, 1, 2), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(pi_v[:, :3, :3], np.broadcast_to(1.3 * np.eye(3), (6, 3, 3)), rtol=1e-15)
    np.testing.assert_allclose(tx_v, np.swapaxes(pi_x, 1, 2), atol=1e-12)
    h = 1e-6
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        dtx = (model.momentum(x + e, v)[1] - model.momentum(x - e, v)[1]) / (2 * h)
        np.testing.assert_allclose(tx_x[:, :, j], dtx, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize(
    "change",
    [
        {"EA": 0.0},
        {"GJ": -1.0},
        {"GA": (1.0, 0.0)},
        {"EI": (1.0, 2.0, 3.0)},
        {"rhoI": np.nan},
        {"L": np.inf},
        {"gravity": (0.0, -9.81)},
        {"end_mass": -1.0},
        {"end_inertia": np.eye(2)},
        {"end_inertia": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]},
        {"end_inertia": np.diag([1.0, -0.1, 1.0])},
    ],
)
def test_constructor_refuses_bad_values(change):
    with pytest.raises(ValueError):
        _beam(**change)


def test_one_value_serves_both_section_axes():
    model = _beam(GA=2.0, EI=0.7, rhoI=0.4)
    assert (model.GA2, model.GA3, model.EI2, model.EI3, model.rhoI2, model.rhoI3) == (2.0, 2.0, 0.7, 0.7, 0.4, 0.4)
    np.testing.assert_allclose(model.inertia, [1.3, 1.3, 1.3, 0.8, 0.4, 0.4])
    np.testing.assert_allclose(_beam(gravity=(1.0, 2.0, 3.0)).body_force, [1.3, 2.6, 3.9, 0, 0, 0])
