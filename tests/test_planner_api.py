"""Python API: scenes from dicts, user CasADi trajectories, stability under noisy data."""

import casadi as ca
import numpy as np
import pytest

from ffcontrol import plan, scene_from_dict
from ffcontrol.scene import load_scene


def _rope_dict(**traj):
    return {
        "gravity": [0.0, -9.81],
        "time": {"end": 4.0, "elements": 60},
        "rope": {"EA": 10.0, "rhoA": 1.0, "L": 1.0, "elements": 10, "end": {"kind": "mass", "mass": 1.0}},
        "trajectory": traj
        or {"kind": "line", "displacement": [1.0, 1.0], "profile": "composite_step", "t0": 1.0, "tf": 3.0},
    }


def test_user_casadi_expression_equals_scene_trajectory():
    """A hand-written CasADi expression of (4.105) gives the same plan as the scene table."""
    scene = scene_from_dict(_rope_dict())
    t = ca.SX.sym("t")
    tau = (t - 1.0) / 2.0
    y = ca.if_else(t < 1.0, 0, ca.if_else(t > 3.0, 1, 0.5 * (1 - ca.cos(np.pi * (0.5 - 0.5 * ca.cos(np.pi * tau))))))
    a = plan(scene)
    b = plan(scene, trajectory=(ca.vertcat(y, y), t))
    np.testing.assert_allclose(b.u, a.u, atol=1e-9 * np.abs(a.u).max())
    np.testing.assert_allclose(b.gamma, a.gamma, atol=1e-12)


def test_absolute_origin_places_the_rope_above_the_start():
    d = _rope_dict(
        kind="line",
        origin="absolute",
        start=[2.0, 5.0],
        displacement=[1.0, 0.0],
        profile="composite_step",
        t0=1.0,
        tf=3.0,
    )
    r = plan(scene_from_dict(d))
    np.testing.assert_allclose(r.x[0, -1], [2.0, 5.0], atol=1e-12)
    assert r.x[0, 0, 1] > 5.0 and abs(r.x[0, 0, 0] - 2.0) < 1e-9  # the anchor hangs straight above


def test_wrong_dimension_of_user_trajectory():
    t = ca.SX.sym("t")
    with pytest.raises(ValueError, match="components"):
        plan(scene_from_dict(_rope_dict()), trajectory=(ca.vertcat(t, t, t), t))


def test_noisy_data_changes_the_actuation_continuously(example):
    """Rem. 4.28 (Hadamard stability): the change of the actuation is proportional
    to the perturbation of the prescribed path and stays a few per cent of it."""
    base = plan(load_scene(example("ex4_26_string_helix"), ["time.elements=100"]))
    ratios = []
    for amp in (0.05, 0.025):
        r = plan(load_scene(example("ex4_28_helix_noise"), ["time.elements=100", f"trajectory.noise.amplitude={amp}"]))
        du = np.abs(r.u - base.u).max()
        dg = np.abs(r.gamma - base.gamma).max()
        assert du < 0.06 * np.abs(base.u).max()
        ratios.append(du / dg)
    assert ratios[0] == pytest.approx(ratios[1], rel=0.05)


def test_prescribed_end_force_scene():
    """Rem. 2.3: a constant horizontal end force; at rest the actuator balances it and the weight."""
    d = _rope_dict()
    d["rope"]["end"] = {"kind": "force", "force": {"kind": "constant", "start": [2.0, 0.0]}}
    r = plan(scene_from_dict(d))
    np.testing.assert_allclose(r.u[0], [-2.0, 9.81], atol=1e-8)
    # after the maneuver the rope rests again: the same force balance
    np.testing.assert_allclose(r.u[-1], [-2.0, 9.81], atol=5e-3)
