import casadi as ca
import numpy as np
import pytest

from ffcontrol.trajectories import (
    PROFILES,
    Trajectory,
    composite_step,
    constant,
    helix,
    line,
    polynomial_step,
    profile_smoothness,
    smooth_step,
    with_noise,
)


def scalar_fn(expr, t, order):
    """CasADi function of t returning the derivatives 0..order of expr."""
    derivs = [expr]
    for _ in range(order):
        derivs.append(ca.jacobian(derivs[-1], t))
    f = ca.Function("f", [t], derivs)
    return lambda x: np.array([float(d) for d in f.call([x])])


# ---------------------------------------------------------------- line (4.102)


def test_line_derivatives_match_hand_formulas_of_smooth_step():
    t0, tf = 0.3, 2.1
    T = tf - t0
    traj = line([0.0, 0.0], [1.0, 1.0], t0=t0, tf=tf)
    times = np.linspace(t0 + 1e-3, tf - 1e-3, 37)
    pos, vel, acc = traj.evaluate(times)
    tau = (times - t0) / T
    y = 0.5 * np.sin(np.pi * tau - np.pi / 2) + 0.5
    dy = np.pi / (2 * T) * np.sin(np.pi * tau)
    ddy = np.pi**2 / (2 * T**2) * np.cos(np.pi * tau)
    for k in range(2):
        np.testing.assert_allclose(pos[:, k], y, atol=1e-12, rtol=0)
        np.testing.assert_allclose(vel[:, k], dy, atol=1e-12, rtol=0)
        np.testing.assert_allclose(acc[:, k], ddy, atol=1e-12, rtol=0)
    np.testing.assert_allclose(traj.velocity(times), vel, atol=0, rtol=0)
    np.testing.assert_allclose(traj.acceleration(times), acc, atol=0, rtol=0)


@pytest.mark.parametrize("profile", list(PROFILES))
def test_ad_agrees_with_central_differences(profile):
    traj = line([1.0, -2.0, 0.5], [0.3, 2.0, -1.0], profile=profile, t0=0.0, tf=1.5, smoothness=3)
    times = np.linspace(0.05, 1.45, 29)
    h = 1e-5
    vel_fd = (traj.position(times + h) - traj.position(times - h)) / (2 * h)
    acc_fd = (traj.velocity(times + h) - traj.velocity(times - h)) / (2 * h)
    np.testing.assert_allclose(traj.velocity(times), vel_fd, atol=1e-6)
    np.testing.assert_allclose(traj.acceleration(times), acc_fd, atol=1e-6)


@pytest.mark.parametrize("profile", list(PROFILES))
def test_line_end_points_and_window(profile):
    start, disp = np.array([1.0, 2.0]), np.array([-3.0, 0.5])
    traj = line(start, disp, profile=profile, t0=1.0, tf=4.0)
    pos = traj.position([0.0, 1.0, 4.0, 6.0])
    np.testing.assert_allclose(pos, [start, start, start + disp, start + disp], atol=1e-14)
    assert traj.motion_window(0.0, 10.0) == (1.0, 4.0)
    assert traj.dim == 2 and (traj.t0, traj.tf) == (1.0, 4.0)


def test_scalar_time_and_scalar_expression():
    t = ca.SX.sym("t")
    traj = Trajectory(t**2, t)
    assert traj.dim == 1
    assert traj.position(3.0).shape == (1, 1)
    pos, vel, acc = traj.evaluate(np.array([1.0, 2.0]))
    np.testing.assert_allclose(np.hstack([pos, vel, acc]), [[1, 2, 2], [4, 4, 2]], atol=1e-15)
    traj2 = Trajectory([t, 2 * t], t)
    assert traj2.position([0.0, 1.0, 2.0]).shape == (3, 2)
    shifted = traj2.shifted([1.0, -1.0])
    np.testing.assert_allclose(shifted.position([2.0]), [[3.0, 3.0]])
    np.testing.assert_allclose(shifted.velocity([2.0]), [[1.0, 2.0]])


def test_mapped_function_cached_per_size():
    traj = line([0.0], [1.0])
    traj.position(np.linspace(0, 1, 11))
    traj.velocity(np.linspace(0, 1, 11))
    traj.position(np.linspace(0, 1, 5))
    assert sorted(traj._mapped) == [5, 11]


# --------------------------------------------------------- smoothness classes


def test_smooth_step_acceleration_jumps_at_t0():
    t = ca.SX.sym("t")
    t0, tf = 1.0, 3.0
    f = scalar_fn(smooth_step(t, t0, tf), t, 2)
    eps = 1e-9
    left, right = f(t0 - eps), f(t0 + eps)
    assert left[2] == 0.0
    assert right[2] == pytest.approx(np.pi**2 / (2 * (tf - t0) ** 2), rel=1e-9)
    assert abs(left[1]) < 1e-12 and abs(right[1]) < 1e-8


def test_composite_step_three_derivatives_vanish_at_ends():
    t = ca.SX.sym("t")
    t0, tf = -0.5, 1.5
    f = scalar_fn(composite_step(t, t0, tf), t, 4)
    for end, value in ((t0, 0.0), (tf, 1.0)):
        for s in (-1e-7, 1e-7):
            d = f(end + s)
            assert d[0] == pytest.approx(value, abs=1e-12)
            np.testing.assert_allclose(d[1:4], 0.0, atol=1e-5)
    # The fourth derivative is the first one that jumps (C^3, not C^4).
    assert abs(f(t0 + 1e-9)[4]) > 1.0 and f(t0 - 1e-9)[4] == 0.0
    assert profile_smoothness("composite_step") == 3
    assert profile_smoothness("smooth_step") == 1


def test_composite_step_equals_cosine_of_smooth_step():
    t = ca.SX.sym("t")
    times = np.linspace(-1.0, 4.0, 101)
    comp = scalar_fn(composite_step(t, 0.2, 3.3), t, 0)
    smooth = scalar_fn(smooth_step(t, 0.2, 3.3), t, 0)
    c = np.array([comp(x)[0] for x in times])
    s = np.array([smooth(x)[0] for x in times])
    np.testing.assert_allclose(c, 0.5 * (1 - np.cos(np.pi * s)), atol=1e-15)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_polynomial_step_rest_to_rest(k):
    t = ca.SX.sym("t")
    t0, tf = 0.5, 2.5
    f = scalar_fn(polynomial_step(t, t0, tf, k), t, k + 1)
    for end, value in ((t0, 0.0), (tf, 1.0)):
        d = f(end)
        assert d[0] == pytest.approx(value, abs=1e-14)
        # Interior limits: derivatives 1..k vanish from inside the interval.
        inside = f(end + (1e-9 if end == t0 else -1e-9))
        np.testing.assert_allclose(inside[1 : k + 1], 0.0, atol=1e-6)
    # Derivative k+1 does not vanish at t0 (exactly C^k).
    assert abs(f(t0 + 1e-9)[k + 1]) > 1e-3
    traj = line([0.0], [1.0], profile="polynomial", t0=t0, tf=tf, smoothness=k)
    y = traj.position(np.linspace(t0, tf, 2001))[:, 0]
    assert np.all(np.diff(y) >= 0) and np.all(np.diff(y)[1:-1] > 0)
    assert profile_smoothness("polynomial", k) == k


def test_profile_argument_validation():
    t = ca.SX.sym("t")
    with pytest.raises(ValueError, match="tf"):
        smooth_step(t, 1.0, 1.0)
    with pytest.raises(ValueError, match="tf"):
        composite_step(t, 2.0, 1.0)
    with pytest.raises(ValueError, match="tf"):
        line([0.0], [1.0], t0=1.0, tf=0.0)
    for bad in (0, 1.5, True, "2"):
        with pytest.raises(ValueError):
            polynomial_step(t, 0.0, 1.0, bad)
    with pytest.raises(ValueError):
        profile_smoothness("nope")
    with pytest.raises(ValueError):
        line([0.0], [1.0], profile="nope")


# ------------------------------------------------------------- helix (4.103)


def test_helix_axis_z_is_thesis_formula():
    zf, t0, tf = 5.0, 2.0, 8.0
    traj = helix([0.0, 0.0, 0.0], height=zf, t0=t0, tf=tf)
    times = np.linspace(0.0, 10.0, 301)
    tau = np.clip((times - t0) / (tf - t0), 0.0, 1.0)
    y = 0.5 * np.sin(np.pi * tau - np.pi / 2) + 0.5
    phi = -0.5 * np.cos(np.pi * y) + 0.5
    expected = np.column_stack([np.cos(2 * np.pi * phi) - 1, np.sin(2 * np.pi * phi), zf * phi])
    np.testing.assert_allclose(traj.position(times), expected, atol=1e-13)
    end = traj.position(tf)[0]
    np.testing.assert_allclose(end, [0.0, 0.0, zf], atol=1e-13)


def test_helix_general_axis_geometry():
    start = np.array([1.0, -2.0, 0.5])
    radius, height = 0.7, 3.0
    for axis in [(0, 1, 0), (1, 0, 0), (1.0, 2.0, -2.0)]:
        a = np.asarray(axis, float) / np.linalg.norm(axis)
        traj = helix(start, radius=radius, height=height, axis=axis, t0=0.0, tf=1.0)
        end = traj.position(1.0)[0]
        np.testing.assert_allclose(end, start + height * a, atol=1e-13)
        assert np.linalg.norm(end - start) == pytest.approx(height, rel=1e-13)
        times = np.linspace(0.0, 1.0, 201)
        rel = traj.position(times) - start
        along = rel @ a
        perp = rel - np.outer(along, a)
        # The orthogonal part lies on a circle of the given radius through
        # the start point, centred at -radius * e1; along-axis part is
        # monotone from 0 to height.
        centre = perp[np.argmax(np.linalg.norm(perp, axis=1))] / 2
        np.testing.assert_allclose(np.linalg.norm(perp - centre, axis=1), radius, atol=1e-9)
        assert np.all(np.diff(along) >= -1e-15)
        assert along[0] == 0.0 and along[-1] == pytest.approx(height)


def test_helix_requires_three_dimensions():
    with pytest.raises(ValueError):
        helix([0.0, 0.0])
    with pytest.raises(ValueError):
        helix([0.0, 0.0, 0.0], axis=(0.0, 0.0))
    with pytest.raises(ValueError):
        helix([0.0, 0.0, 0.0], axis=(0.0, 0.0, 0.0))


# ------------------------------------------------------------ motion windows


@pytest.mark.parametrize("power", [2, 4])
def test_motion_window_detected_for_raw_expression(power):
    # power 4 starts with acc ~ (t - 1)^2: only a small tolerance finds it.
    t = ca.SX.sym("t")
    bump = ca.if_else(ca.logic_and(t > 1.0, t < 3.0), ca.sin(ca.pi * (t - 1.0) / 2) ** power, 0)
    traj = Trajectory(ca.vertcat(bump, 0.5 * bump), t)
    assert traj.t0 is None and traj.tf is None
    start, end, samples = 0.0, 5.0, 4001
    window = traj.motion_window(start, end, samples=samples)
    dt = (end - start) / (samples - 1)
    assert window is not None
    assert abs(window[0] - 1.0) <= dt and abs(window[1] - 3.0) <= dt


def test_constant_never_moves():
    traj = constant([1.0, 2.0, 3.0])
    assert traj.t0 is None and traj.tf is None
    assert traj.motion_window(0.0, 10.0) is None
    pos, vel, acc = traj.evaluate(np.linspace(0, 1, 7))
    np.testing.assert_array_equal(pos, np.tile([1.0, 2.0, 3.0], (7, 1)))
    assert not vel.any() and not acc.any()


# --------------------------------------------------------------------- noise


def test_with_noise_deterministic_bounded_and_windowed():
    base = line([0.0, 0.0], [1.0, 1.0], t0=1.0, tf=3.0)
    amp = 0.01
    noisy = with_noise(base, amp, seed=3)
    again = with_noise(base, amp, seed=3)
    other = with_noise(base, amp, seed=4)
    times = np.linspace(0.0, 4.0, 4001)
    diff = noisy.position(times) - base.position(times)
    np.testing.assert_array_equal(noisy.position(times), again.position(times))
    change = other.position(times) - noisy.position(times)
    assert np.max(np.abs(change)) > amp / 10
    assert np.max(np.abs(diff)) <= 1.5 * amp
    assert np.max(np.abs(diff)) > 0.3 * amp
    outside = (times <= 1.0) | (times >= 3.0)
    assert np.all(diff[outside] == 0.0)
    _, vel, acc = noisy.evaluate(times)
    _, bvel, bacc = base.evaluate(times)
    assert np.all(vel[outside] == bvel[outside])
    assert np.all(acc[outside] == bacc[outside])
    assert np.all(np.isfinite(acc))


def test_with_noise_requires_window():
    with pytest.raises(ValueError):
        with_noise(constant([0.0]), 0.1)
    noisy = with_noise(constant([0.0]), 0.1, t0=0.0, tf=1.0)
    window = noisy.motion_window(-1.0, 2.0)
    assert window is not None and 0.0 <= window[0] < window[1] <= 1.0


# ------------------------------------------------------------------ failures


def test_nan_expression_raises():
    t = ca.SX.sym("t")
    traj = Trajectory(ca.sqrt(-1 - t * t), t, name="bad")
    with pytest.raises(ValueError, match="bad"):
        traj.position([0.0, 1.0])
    with pytest.raises(ValueError, match="bad"):
        traj.evaluate(0.5)


def test_nan_reported_at_first_bad_time():
    t = ca.SX.sym("t")
    traj = Trajectory(ca.sqrt(t), t, name="root")
    with pytest.raises(ValueError, match=r"-0\.5"):
        traj.position([0.0, 1.0, -0.5, -1.0])


def test_foreign_symbol_rejected():
    t, s = ca.SX.sym("t"), ca.SX.sym("s")
    with pytest.raises(ValueError):
        Trajectory(t + s, t)
