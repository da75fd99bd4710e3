"""Forward verification of the cooperative transport (Ex. 5.3) in Exudyn: the four ropes' reported
actuation carries the rigid body along its prescribed pose, and the pose error falls when plan
and verification are refined together."""

import json

import numpy as np
import pytest

from ffcontrol.cascade import plan_transport
from ffcontrol.cli import main
from ffcontrol.transport_problem import StressOptions
from ffcontrol.verify.options import VerifyOptions
from ffcontrol.verify.transport import verify_transport, rotation_angle
from transport_problems import ex5_3

STEM = "ex5_3_cooperative"


def _rates(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


@pytest.mark.slow
def test_pose_tracking_error_converges():
    """Ex. 5.3 on (rope.elements, time.elements) = (5, 60), (10, 120), (20, 240), verified on twice
    the segments and four times the steps.  Measured errors of the centre 2.85e-2, 7.24e-3,
    1.82e-3 m (max; rates 1.98, 1.99) and 1.19e-2, 3.05e-3, 7.66e-4 m (RMS; rates 1.97, 1.99);
    of the orientation 1.72e-2, 4.40e-3, 1.11e-3 rad (max; rates 1.97, 1.99) and 8.49e-3,
    2.15e-3, 5.41e-4 rad (RMS; rates 1.98, 1.99): second order, as the planner's and the
    verifier's schemes are."""
    errors = {"max": [], "rms": [], "max_angle": [], "rms_angle": []}
    for ns, nt in ((5, 60), (10, 120), (20, 240)):
        v = verify_transport(plan_transport(ex5_3(ns, nt)))
        errors["max"].append(v.max_error)
        errors["rms"].append(v.rms_error)
        errors["max_angle"].append(v.settings["max_orientation_error_rad"])
        errors["rms_angle"].append(v.settings["rms_orientation_error_rad"])
    for name, e in errors.items():
        assert np.all(_rates(e) > 1.8), (name, e, _rates(e))
    assert errors["max"][-1] < 2.5e-3 and errors["max_angle"][-1] < 1.5e-3, errors


def test_constant_actuation_leaves_the_body_behind():
    """The check is not trivially satisfied: holding every rope top with its initial force keeps
    the body where it started (measured 1.8e-13 m, since each chain starts in its own equilibrium and
    the body in its), the whole 3.46 m displacement and the turn by pi away from its target."""
    result = plan_transport(ex5_3(5, 60))
    good = verify_transport(result)
    assert (good.settings["elements"], good.settings["steps"]) == (10, 240)  # twice the segments, 4x the steps
    for rope in result.ropes:
        rope.u = np.tile(rope.u[0], (len(rope.t), 1))
    bad = verify_transport(result)
    assert good.max_error < 0.05 and good.settings["max_orientation_error_rad"] < 0.03
    assert np.abs(bad.simulated - bad.simulated[0]).max() < 1e-12
    assert bad.error[-1] == pytest.approx(np.sqrt(12), rel=1e-10)
    assert bad.extra["orientation_error"][-1] == pytest.approx(np.pi, rel=1e-10)


def test_inclined_ropes_are_verified():
    """With the optimal internal stress the ropes pull at an angle, so the chains start inclined
    and the joints carry sideways forces; the plan is verified as closely as with vertical ropes
    (measured 7.06e-3 m and 3.63e-3 rad).  The inclined start is a true equilibrium of the forward
    model: with every top held at its initial force, body and chains stay where they start (measured
    3.2e-14 m for the centre, 4.1e-14 for the rotation matrix, 8.5e-14 m for the tops over the 12 s),
    so the body's weight, the four inclined contact forces and the chains' equilibria balance."""
    result = plan_transport(ex5_3(10, 120, stress=StressOptions("optimal", margin=1.5, cone=40.0)))
    assert np.abs(result.contact[:, :, :2]).max() > 0.1  # the premise: sideways pulls
    v = verify_transport(result, VerifyOptions(elements=20, steps=480))
    assert v.max_error < 1e-2 and v.settings["max_orientation_error_rad"] < 5e-3
    for rope in result.ropes:
        rope.u = np.tile(rope.u[0], (len(rope.t), 1))
    held = verify_transport(result)
    # round-off level; the bound leaves a margin of about 10x for other BLAS and Exudyn builds
    assert np.abs(held.simulated - held.simulated[0]).max() < 1e-12
    assert np.abs(held.extra["rotation_simulated"] - held.extra["rotation_simulated"][0]).max() < 1e-12
    assert np.abs(held.extra["top_simulated"] - held.extra["top_simulated"][0]).max() < 1e-12


def test_rotation_angle_is_accurate_for_small_and_large_angles():
    axis = np.array([1.0, 2.0, 2.0]) / 3
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    angles = np.array([1e-9, 1e-4, 0.5, 2.0])
    R = np.stack([np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K for a in angles])
    R_ref = np.repeat(np.eye(3)[None], len(angles), axis=0)
    np.testing.assert_allclose(rotation_angle(R, R_ref), angles, rtol=1e-7)
    # the angle does not depend on the frame both are seen in
    np.testing.assert_allclose(rotation_angle(R[::-1] @ R, R[::-1]), angles, rtol=1e-7)


def test_cli_verifies_a_transport(capsys, tmp_path, example):
    out = tmp_path / "transport"
    code = main(["plan", str(example(STEM)), "--out", str(out), "--verify", "--executor", "serial"])
    text = capsys.readouterr().out
    assert code == 0 and "tracking error max" in text
    summary = json.loads((out / "summary.json").read_text())["verification"]
    assert summary["model"] == "Exudyn rigid body on four point-mass rope chains"
    assert summary["elements"] == 20 and summary["steps"] == 480  # defaults finer than the plan
    assert summary["distance_travelled"] == pytest.approx(np.sqrt(12), rel=1e-6)
    with np.load(out / "verification.npz") as v:
        assert v["prescribed"].shape == v["simulated"].shape == (len(v["t"]), 3)
        assert v["rotation_simulated"].shape == (len(v["t"]), 3, 3)
        assert v["t"][0] == pytest.approx(-1.0) and v["t"][-1] == pytest.approx(11.0)
        # the scene's pose, rest to rest: from the origin, unturned, to (2, 2, 2) turned by pi about z
        turned = np.diag([-1.0, -1.0, 1.0])
        np.testing.assert_allclose(v["prescribed"][[0, -1]], [[0, 0, 0], [2, 2, 2]], atol=1e-12)
        np.testing.assert_allclose(v["rotation_prescribed"][[0, -1]], [np.eye(3), turned], atol=1e-12)
        # ... and the simulated body arrives there (measured 2.2e-3 m and 2.2e-3 rad off) nearly at rest
        # (the ropes' swing leaves 0.0125 m/s, 0.74 % of the peak speed 1.68 m/s)
        assert np.linalg.norm(v["simulated"][-1] - [2, 2, 2]) < 5e-3
        assert rotation_angle(v["rotation_simulated"][-1:], turned[None])[0] < 5e-3
        speed = np.linalg.norm(np.diff(v["simulated"], axis=0), axis=1) / np.diff(v["t"])
        assert speed[-1] < 0.02 * speed.max()
    assert summary["max_tracking_error"] < 1e-2 and summary["max_orientation_error_rad"] < 5e-3
