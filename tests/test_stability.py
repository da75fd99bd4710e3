"""Stability suite: stiff, heavy, fast, long and noisy cases either plan or are refused
with a reason; nothing returns NaN.  Small meshes; the measured limits are in docs/why_spacetime.md."""

import numpy as np
import pytest

from ffcontrol import trajectories as tr
from ffcontrol.planner import PlanError, plan_problem
from ffcontrol.problem import ContinuumProblem
from flexible.models.base import EndCondition
from flexible.models.string import String


def _rope(EA=10.0, mass=1.0, elements=10, t_end=4.0, time_elements=100, profile="composite_step", noise=0.0, **motion):
    """Ex. 4.25 (planar string, end mass 1 kg, its end on a line from 1 s to 3 s) on a 10 x 100 mesh, C3
    motion; without ``mass`` the free end of Ex. 4.24's string."""
    line = dict(displacement=[1.0, 1.0], profile=profile, t0=1.0, tf=3.0, smoothness=3) | motion

    def path(start):
        traj = tr.line(start, **line)
        return tr.with_noise(traj, noise, seed=0, spacing=0.5) if noise else traj

    end = EndCondition("mass", mass=mass) if mass else EndCondition()
    return ContinuumProblem(
        kind="rope",
        name="rope",
        scene_name="python",
        model=String(EA, 1.0, 1.0, [0.0, -9.81], end=end),
        elements=elements,
        t_start=0.0,
        t_end=t_end,
        time_elements=time_elements,
        path=path,
        servo_components=(0, 1),
        actuated_components=(0, 1),
        equilibrium={"anchor": None, "direction": None},
    )


def _ok(p):
    assert np.all(np.isfinite(p.u)) and np.all(np.isfinite(p.x))
    assert p.stats.newton.residual_abs < 1e-6 * np.abs(p.u).max()
    return p


def test_stiff_ropes_up_to_1e6():
    """EA/rhoA from 1e2 to 1e6 with an end mass: Newton converges (measured at most 2, 3, 9 iterations per
    slab) and the actuation approaches the nearly inextensible rope's (peak 24.16, 24.465, 24.468 N)."""
    peaks = {}
    for ea in (1e2, 1e4, 1e6):
        p = _ok(plan_problem(_rope(EA=ea)))
        peaks[ea] = np.abs(p.u).max()
    assert abs(peaks[1e4] - peaks[1e6]) < 1e-3 * peaks[1e6] < abs(peaks[1e2] - peaks[1e6])


def test_heavy_end_mass():
    """M / (rhoA L) = 1e3: the plan holds the total weight at rest exactly."""
    p = _ok(plan_problem(_rope(mass=1000.0)))
    np.testing.assert_allclose(p.u[0], [0.0, (1.0 + 1000.0) * 9.81], rtol=1e-12, atol=1e-9)


def test_long_horizon_of_100_travel_times():
    p = _ok(plan_problem(_rope(t_end=48.0, time_elements=1800)))
    assert (p.t[-1] - p.t[0]) / p.travel_time > 100
    after = p.t > 3.0 + 3 * p.travel_time  # long after the motion: at rest, the weight again
    np.testing.assert_allclose(p.u[after], np.broadcast_to([0.0, 2 * 9.81], p.u[after].shape), atol=1e-5)


def test_fast_maneuver_near_the_travel_time():
    p = _ok(plan_problem(_rope(tf=1.5)))  # 0.5 s of motion, travel time 0.47 s
    assert (1.5 - 1.0) / p.travel_time < 1.1 and p.stats.min_stretch.value > 1


def test_noisy_data_depend_stably_on_the_perturbation():
    """Rem. 4.28: the actuation's change is proportional to the data's (Hadamard stability at this mesh):
    measured 19.46, 19.49, 19.58 N per m of path perturbation for amplitudes 1e-3, 0.01, 0.05 (0.5 %
    apart); the bounds are 4x that spread and 2x the ratio."""
    ref = plan_problem(_rope())
    ratios = []
    for amp in (0.01, 0.05):
        p = _ok(plan_problem(_rope(noise=amp)))
        ratios.append(np.abs(p.u - ref.u).max() / np.abs(p.gamma - ref.gamma).max())
    assert ratios[0] == pytest.approx(ratios[1], rel=0.02) and ratios[0] < 40


def test_stiff_free_end_is_refused_with_a_place():
    """A free end carries no tension, so the stretch of a stiff rope there is within 1e-5 of slack: the
    discrete solution goes slack behind the motion, and the plan says where (measured s = 0.85, t = 3.8)."""
    with pytest.raises(PlanError, match=r"goes slack or into compression .* at s = [0-9.]+ m, t = [0-9.]+ s"):
        plan_problem(_rope(EA=1e5, mass=0.0, t_end=6.0, time_elements=60, profile="smooth_step", t0=2.0, tf=4.0))
