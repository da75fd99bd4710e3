"""Forward verification of the rotational arm (thesis Sec. 5.2) in Exudyn.

Two rigid links on revolute joints, the hub and the geometrically exact beam with its tool, driven
by nothing but the plan's motor torques m_A, m_B, m_C as action/reaction pairs.  Open loop, so the
examples are arms that are not inverted pendulums under their torques (see ffcontrol/verify/arm.py):
the vertical ex5_arm lowers its tool, ex5_arm_horizontal runs (5.13) in a horizontal plane.
"""

import json

import numpy as np
import pytest

from arm_problems import START, arm_problem
from ffcontrol import trajectories as tr
from ffcontrol.arm import plan_arm
from ffcontrol.cli import main
from ffcontrol.verify.arm import DIVERGENCE, verify_arm
from ffcontrol.verify.options import VerifyOptions

LEVELS = ((10, 60), (20, 120), (40, 240))  # beam x time elements; the verifier doubles and quadruples them


def _rates(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


def _errors(case):
    err = {"max": [], "rms": [], "theta": [], "q": []}
    for ns, nt in LEVELS:
        v = verify_arm(plan_arm(arm_problem(case, ns, nt)))
        assert v.settings["stopped_at_s"] is None
        assert v.settings["elements"] == 2 * ns and v.settings["steps"] == 4 * nt
        err["max"].append(v.max_error)
        err["rms"].append(v.rms_error)
        err["theta"].append(v.settings["max_theta_error_rad"])
        err["q"].append(list(v.settings["max_joint_angle_error_rad"].values()))
    for key, e in err.items():
        assert np.all(np.diff(e, axis=0) < 0), (key, e)
    return err


@pytest.mark.slow
def test_tracking_error_converges_with_order_two_in_the_horizontal_plane():
    """(5.13) without gravity in the plane: plan and verifier refined together by 2x per level.

    Measured (max over the window): tool position 7.12e-2, 1.69e-2, 4.17e-3 m (rates 2.08, 2.02);
    RMS 2.86e-2, 6.83e-3, 1.69e-3 m; a coarser 5x30 plan drifts off (the arm is neutrally stable
    without gravity, so a torque error grows into a position error like t^2)."""
    err = _errors("horizontal")
    for key in ("max", "rms", "theta"):
        assert np.all(_rates(err[key]) > 1.8), (key, _rates(err[key]))


@pytest.mark.slow
def test_tracking_error_converges_under_gravity():
    """The vertical example: measured tool position 9.70e-3, 3.06e-3, 1.11e-3 m (rates 1.66, 1.47;
    a fourth level 80x480 gives 3.23e-4 m, 1.78), below 0.1 % of the 3.14 m path from 20x120 on.
    The order is less regular than without gravity; the test asserts better than first order."""
    err = _errors("vertical")
    for key in ("max", "rms", "theta"):
        assert np.all(_rates(err[key]) > 1.0), (key, _rates(err[key]))
    assert err["max"][1] < 1e-3 * np.pi * 1.5


def test_rest_torques_hold_the_arm_still():
    """The torques of a plan at rest hold the arm where it is: on the plan's own beam mesh the
    Exudyn arm starts in exactly the plan's equilibrium and stays there (measured drift 4.8e-12 m,
    beam angle 1.3e-12 rad, joint angles 9.8e-12 rad over 2 s), which checks gravity on every body, the hub and tool, the
    joints, and the sign and body of each of the five torques at once (all three are far from
    zero).  On the verifier's default mesh the offset is the difference of the two meshes'
    equilibria (3.9e-5 m), and it stays of that size (5.9e-5 m at most) over the 2 s."""
    result = plan_arm(arm_problem(n_s=8, n_t=20, trajectory=tr.constant(START), t_end=2.0))
    assert np.all(np.abs(result.u[0]) > 5.0)
    same = verify_arm(result, VerifyOptions(elements=8))
    assert same.max_error < 3e-11 and same.settings["max_theta_error_rad"] < 3e-11
    assert max(same.settings["max_joint_angle_error_rad"].values()) < 3e-11
    finer = verify_arm(result)
    assert finer.settings["elements"] == 16
    assert 1e-5 < finer.settings["initial_offset"] < 1e-4 and finer.max_error < 2e-4


def test_divergence_is_reported(capsys, tmp_path, example):
    """(5.13) upward in a vertical plane holds links and beam above their joints: under the planned
    torques alone the arm is an inverted pendulum (growth rates 3.7 to 5 1/s), so the open-loop
    check leaves the path (at about 3.6 s).  The verifier stops there instead of following the
    tumbling arm with ever smaller steps (unstopped, Exudyn had not finished after 10 minutes) and
    says so; the CLI writes the results as evidence and exits with code 4, whatever the tolerance."""
    out = tmp_path / "arm"
    code = main(
        [
            "plan",
            str(example("ex5_arm_horizontal")),
            "--out",
            str(out),
            "--verify",
            "--set",
            "gravity=[0.0, -9.81]",
            "--set",
            "beam.elements=10",
            "--set",
            "time.elements=60",
            "--set",
            "verify.tolerance=1e6",
        ]
    )
    captured = capsys.readouterr()
    text, err = captured.out, captured.err
    assert code == 4 and "tracking error max" in text and "diverged and was stopped at t =" in text
    assert len(err.strip().splitlines()) == 1 and "diverged" in err
    summary = json.loads((out / "summary.json").read_text())["verification"]
    assert summary["passed"] is False
    assert summary["elements"] == 20 and summary["steps"] == 240
    assert summary["units"]["tracking_error"] == "m"
    assert summary["distance_travelled"] == pytest.approx(np.pi, rel=1e-6)  # quarter circle, radius 2
    assert summary["divergence_limit_m"] == pytest.approx(DIVERGENCE * 1.0)
    assert 2.0 < summary["stopped_at_s"] < 6.0
    assert summary["max_tracking_error"] > summary["divergence_limit_m"]
    with np.load(out / "verification.npz") as v:
        n = len(v["t"])
        assert v["t"][-1] == pytest.approx(summary["stopped_at_s"], abs=0.03)
        assert v["simulated"].shape == v["prescribed"].shape == (n, 2)
        assert v["q_simulated"].shape == v["q_plan"].shape == v["q_error"].shape == (n, 3)
        assert v["joints_simulated"].shape == (n, 3, 2)
        np.testing.assert_allclose(np.linalg.norm(v["simulated"] - v["prescribed"], axis=1), v["error"])
        np.testing.assert_allclose(v["q_simulated"] - v["q_plan"], v["q_error"])
        # joint B on its link's circle about A
        np.testing.assert_allclose(np.linalg.norm(v["joints_simulated"][:, 1] - [0.3, 0.3], axis=1), 0.6, atol=1e-6)
