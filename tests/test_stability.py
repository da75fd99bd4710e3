"""Stability suite: stiff, heavy, fast, long and noisy cases either plan or are refused
with a reason; nothing returns NaN.  Small meshes; the measured limits are in docs/why_spacetime.md."""

from pathlib import Path

import numpy as np
import pytest

from ffcontrol.planner import PlanError, plan
from ffcontrol.scene import load_scene

EX425 = Path(__file__).resolve().parents[1] / "examples" / "ex4_25_string_mass.toml"
EX424 = Path(__file__).resolve().parents[1] / "examples" / "ex4_24_string_line.toml"
BASE = ["rope.elements=10", "time.elements=100", "trajectory.profile='composite_step'"]


def _ok(p):
    assert np.all(np.isfinite(p.u)) and np.all(np.isfinite(p.x))
    assert p.stats.newton.residual_abs < 1e-6 * np.abs(p.u).max()
    return p


def test_stiff_ropes_up_to_1e6():
    """EA/rhoA from 1e2 to 1e6 with an end mass: Newton converges (measured at most 2, 3, 9 iterations per
    slab) and the actuation approaches the nearly inextensible rope's (peak 24.16, 24.465, 24.468 N)."""
    peaks = {}
    for ea in (1e2, 1e4, 1e6):
        p = _ok(plan(load_scene(EX425, BASE + [f"rope.EA={ea}"])))
        peaks[ea] = np.abs(p.u).max()
    assert abs(peaks[1e4] - peaks[1e6]) < 1e-3 * peaks[1e6] < abs(peaks[1e2] - peaks[1e6])


def test_heavy_end_mass():
    """M / (rhoA L) = 1e3: the plan holds the total weight at rest exactly."""
    p = _ok(plan(load_scene(EX425, BASE + ["rope.end.mass=1000.0"])))
    np.testing.assert_allclose(p.u[0], [0.0, (1.0 + 1000.0) * 9.81], rtol=1e-12, atol=1e-9)


def test_long_horizon_of_100_travel_times():
    p = _ok(
        plan(
            load_scene(
                EX425, ["rope.elements=10", "time.end=48", "time.elements=1800", "trajectory.profile='composite_step'"]
            )
        )
    )
    assert (p.t[-1] - p.t[0]) / p.travel_time > 100
    after = p.t > 3.0 + 3 * p.travel_time  # long after the motion: at rest, the weight again
    np.testing.assert_allclose(p.u[after], np.broadcast_to([0.0, 2 * 9.81], p.u[after].shape), atol=1e-5)


def test_fast_maneuver_near_the_travel_time():
    p = _ok(plan(load_scene(EX425, BASE + ["trajectory.tf=1.5"])))  # 0.5 s of motion, travel time 0.47 s
    assert (1.5 - 1.0) / p.travel_time < 1.1 and p.stats.min_stretch.value > 1


def test_noisy_data_depend_stably_on_the_perturbation():
    """Rem. 4.28: the actuation's change is proportional to the data's (Hadamard stability at this mesh):
    measured 19.46, 19.49, 19.58 N per m of path perturbation for amplitudes 1e-3, 0.01, 0.05 (0.5 %
    apart); the bounds are 4x that spread and 2x the ratio."""
    ref = plan(load_scene(EX425, BASE))
    ratios = []
    for amp in (0.01, 0.05):
        p = _ok(plan(load_scene(EX425, BASE + [f"trajectory.noise.amplitude={amp}"])))
        ratios.append(np.abs(p.u - ref.u).max() / np.abs(p.gamma - ref.gamma).max())
    assert ratios[0] == pytest.approx(ratios[1], rel=0.02) and ratios[0] < 40


def test_stiff_free_end_is_refused_with_a_place():
    """A free end carries no tension, so the stretch of a stiff rope there is within 1e-5 of slack: the
    discrete solution goes slack behind the motion, and the plan says where (measured s = 0.85, t = 3.8)."""
    with pytest.raises(PlanError, match=r"goes slack or into compression .* at s = [0-9.]+ m, t = [0-9.]+ s"):
        plan(load_scene(EX424, ["rope.EA=1e5", "rope.elements=10", "time.elements=60"]))
