"""Forward verification in Exudyn: the reported actuation reproduces the prescribed motion,
and the tracking error falls when plan and verification are refined together."""

import json

import numpy as np
import pytest

from problems import string_problem

from ffcontrol.cli import main
from ffcontrol.planner import plan_problem
from ffcontrol.verify.rope import verify_rope


def _rates(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


@pytest.mark.parametrize(
    "case, levels, rms_finest",
    [
        # Ex. 4.24: measured RMS rates 1.91, 1.73 (C^1 smooth step (4.101) limits them below 2); finest
        # RMS 4.5e-4 m
        ("line", [(12, 36), (25, 75), (50, 150)], 1e-3),
        # Ex. 4.25: measured RMS rates 2.27, 1.54; finest RMS 6.3e-5 m
        ("mass", [(12, 48), (25, 100), (50, 200)], 2e-4),
    ],
)
def test_tracking_error_converges(case, levels, rms_finest):
    max_err, rms_err = [], []
    for ns, nt in levels:
        v = verify_rope(plan_problem(string_problem(case, ns, nt)))
        max_err.append(v.max_error)
        rms_err.append(v.rms_error)
    assert np.all(np.diff(max_err) < 0) and np.all(np.diff(rms_err) < 0), (max_err, rms_err)
    assert np.all(_rates(rms_err) > 1.3), _rates(rms_err)
    assert np.all(_rates(max_err) > 1.0), _rates(max_err)
    assert rms_err[-1] < rms_finest


def test_helix_verification_converges_with_order_two():
    """Ex. 4.26: the phase of the helix is C^3, and the tracking error falls with order 2."""
    errs = []
    for ns, nt in ((8, 75), (16, 150)):
        errs.append(verify_rope(plan_problem(string_problem("helix", ns, nt))).rms_error)
    assert _rates(errs)[0] > 1.8, errs


def test_unverified_actuation_would_not_track():
    """The check is not trivially satisfied: the static suspension force instead of the plan's
    actuation leaves the load at rest, so behind by the whole displacement sqrt(2) m at the end
    (measured 1.41424 m: 2e-5 relative more, the offset between the plan's and the verifier's
    equilibria); the plan's actuation tracks to 2.8e-3 m."""
    result = plan_problem(string_problem("mass", 12, 48))
    good = verify_rope(result)
    result.u = np.tile(result.u[0], (len(result.t), 1))
    bad = verify_rope(result)
    assert good.max_error < 0.01
    assert bad.max_error == pytest.approx(np.sqrt(2), rel=1e-4)


def test_verify_writes_npz_and_summary(capsys, tmp_path, example):
    out = tmp_path / "v"
    code = main(
        [
            "plan",
            str(example("ex4_25_string_mass")),
            "--out",
            str(out),
            "--verify",
            "--set",
            "rope.elements=12",
            "--set",
            "time.elements=48",
        ]
    )
    text = capsys.readouterr().out
    assert code == 0 and "tracking error max" in text
    summary = json.loads((out / "summary.json").read_text())["verification"]
    assert summary["elements"] == 24 and summary["steps"] == 192  # defaults finer than the plan
    assert summary["units"]["tracking_error"] == "m"
    with np.load(out / "verification.npz") as v:
        assert v["prescribed"].shape == v["simulated"].shape == (len(v["t"]), 2)
        start, sim = v["prescribed"][0], v["simulated"]
        # the load starts at the hanging equilibrium, l(0) = 3.258 m below the top (thesis Ex. 4.25),
        # and the prescribed line is the scene's displacement (1, 1) m
        np.testing.assert_allclose(start, [0.0, -3.258], atol=5e-4)
        np.testing.assert_allclose(v["prescribed"][-1] - start, [1.0, 1.0], atol=1e-12)
        # the simulated load starts there (measured 4.1e-5 m off: the verifier's mesh is twice as fine)
        # and arrives at the end of the line (measured 3.3e-4 m off)
        assert np.linalg.norm(sim[0] - start) < 2e-4
        assert np.linalg.norm(sim[-1] - start - [1.0, 1.0]) < 1e-3
    assert summary["max_tracking_error_relative"] == pytest.approx(summary["max_tracking_error"] / np.sqrt(2), rel=1e-3)


def test_verification_of_prescribed_end_force():
    """Rem. 2.3: with a prescribed end force the forward model applies it too (measured 6.6e-4 m)."""
    from ffcontrol import plan, scene_from_dict
    from ffcontrol.verify import verify

    scene = scene_from_dict(
        {
            "gravity": [0.0, -9.81],
            "time": {"end": 4.0, "elements": 60},
            "rope": {
                "EA": 10.0,
                "rhoA": 1.0,
                "L": 1.0,
                "elements": 12,
                "end": {"kind": "force", "force": {"kind": "constant", "start": [2.0, -5.0]}},
            },
            "trajectory": {
                "kind": "line",
                "displacement": [0.5, 0.5],
                "profile": "composite_step",
                "t0": 1.0,
                "tf": 3.0,
            },
        }
    )
    v = verify(plan(scene), scene)
    assert v.max_error < 2e-3
