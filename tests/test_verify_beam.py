"""Forward verification of planar beam plans in Exudyn (ObjectBeamGeometricallyExact2D).

The reported force and torque at s = 0 drive an independent Exudyn beam; its end s = L follows
the prescribed pose, and the error falls with order two when plan and verification are refined
together.  Exudyn's element has a linear axial law, the plan the hyperelastic one of (2.57): the
verifier adds the difference, and the tests show both that this makes the two models identical
and that leaving it out would matter at the examples' stretches.
"""

import dataclasses
import json

import casadi as ca
import numpy as np
import pytest

from problems import beam_problem

from ffcontrol import plan, scene_from_dict
from ffcontrol.planner import plan_problem
from ffcontrol.cli import main
from ffcontrol.verify import verify
from ffcontrol.verify.beam import axial_correction, verify_beam
from ffcontrol.verify.options import VerifyOptions
from flexible.models.base import Continuum1D
from flexible.models.beam import PlanarBeam
from flexible.semidiscrete import internal_force


def _rates(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


@pytest.mark.parametrize("case", ["circle", "line"])
def test_tracking_error_converges(case):
    """Plan 5x25, 10x50, 20x100 (verification 2x the elements, 4x the steps).

    Measured rates (successive levels):

    * Ex. 4.29 -- position max 1.64, 2.03; RMS 2.03, 2.02; angle max 1.87, 1.96; RMS 1.96, 1.99
      (errors 7.6e-2, 2.4e-2, 5.9e-3 m max; 6.9e-2, 1.9e-2, 4.9e-3 rad max).
    * Ex. 4.30 -- position max 1.59, 2.01; RMS 1.95, 2.04; angle max 1.84, 1.96; RMS 1.91, 1.98
      (errors 4.1e-2, 1.3e-2, 3.4e-3 m max; 6.1e-3, 1.7e-3, 4.4e-4 rad max).

    A fourth level (40x200) continues with 2.03/2.01 (Ex. 4.29) and 2.02/2.06 (Ex. 4.30).
    """
    err = {"max": [], "rms": [], "theta_max": [], "theta_rms": []}
    for ns, nt in ((5, 25), (10, 50), (20, 100)):
        v = verify_beam(plan_problem(beam_problem(case, ns, nt)))
        assert v.settings["model"] == "Exudyn ObjectBeamGeometricallyExact2D"
        err["max"].append(v.max_error)
        err["rms"].append(v.rms_error)
        err["theta_max"].append(v.settings["max_theta_error_rad"])
        err["theta_rms"].append(v.settings["rms_theta_error_rad"])
    for key, e in err.items():
        assert np.all(np.diff(e) < 0), (key, e)
    assert np.all(_rates(err["rms"]) > 1.8), _rates(err["rms"])
    assert np.all(_rates(err["max"]) > 1.4), _rates(err["max"])
    assert np.all(_rates(err["theta_rms"]) > 1.75), _rates(err["theta_rms"])
    assert np.all(_rates(err["theta_max"]) > 1.65), _rates(err["theta_max"])
    assert err["max"][-1] < 7e-3 and err["theta_max"][-1] < 6e-3


def test_unverified_actuation_would_not_track():
    """The check is not trivially satisfied: the static (here zero) actuation instead of the plan's
    leaves the end at its start, about the whole chord (sqrt 2 m) and a quarter turn away."""
    result = plan_problem(beam_problem("circle", 10, 50))
    good = verify_beam(result)
    result.u = np.tile(result.u[0], (len(result.t), 1))
    bad = verify_beam(result)
    assert good.max_error < 0.03 < 1.3 < bad.max_error
    assert good.settings["max_theta_error_rad"] < 0.03 < 1.5 < bad.settings["max_theta_error_rad"]


def test_verify_writes_npz_and_summary(capsys, tmp_path, example):
    out = tmp_path / "beam"
    code = main(
        [
            "plan",
            str(example("ex4_29_beam_circle")),
            "--out",
            str(out),
            "--verify",
            "--set",
            "beam.elements=10",
            "--set",
            "time.elements=50",
        ]
    )
    text = capsys.readouterr().out
    assert code == 0 and "tracking error max" in text
    summary = json.loads((out / "summary.json").read_text())["verification"]
    assert summary["model"] == "Exudyn ObjectBeamGeometricallyExact2D"
    assert summary["elements"] == 20 and summary["steps"] == 200  # defaults finer than the plan
    assert summary["axial_law"] == "hyperelastic" and summary["servo"] == ["x", "y", "theta"]
    assert summary["units"]["tracking_error"] == "m"
    with np.load(out / "verification.npz") as v:
        n = len(v["t"])
        assert v["prescribed"].shape == v["simulated"].shape == (n, 2)
        assert v["theta_error"].shape == v["theta_simulated"].shape == (n,)
        assert v["top_simulated"].shape == v["top_plan"].shape == (n, 3)
        assert v["t"][0] == pytest.approx(0.0) and v["t"][-1] == pytest.approx(6.0)
        # the scene's quarter circle about the origin, (1, 0) to (0, 1), turning from 0 to pi/2
        np.testing.assert_allclose(np.linalg.norm(v["prescribed"], axis=1), 1.0, atol=1e-12)
        np.testing.assert_allclose(v["prescribed"][[0, -1]], [[1.0, 0.0], [0.0, 1.0]], atol=1e-12)
        np.testing.assert_allclose(v["theta_prescribed"][[0, -1]], [0.0, np.pi / 2], atol=1e-12)
        # the simulated end arrives there (measured 9.1e-4 m and 2.1e-3 rad off)
        assert np.linalg.norm(v["simulated"][-1] - [0.0, 1.0]) < 3e-3
        assert abs(v["theta_simulated"][-1] - np.pi / 2) < 5e-3
    # the end travels a quarter circle of radius 1
    assert summary["distance_travelled"] == pytest.approx(np.pi / 2, rel=1e-6)
    assert summary["max_tracking_error"] < 0.03


class _LinearAxialBeam(PlanarBeam):
    """The beam with Exudyn's axial law ``EA (gamma3 - 1)``: energy ``EA/2 (gamma3 - 1)^2``.

    The closed-form derivatives of PlanarBeam are for (2.57); this energy goes through the
    generic automatic differentiation instead.
    """

    stress = Continuum1D.stress
    tangent = Continuum1D.tangent

    def energy(self, x, p):
        g3, g1, k = self.strains(x, p, lib=ca)
        return 0.5 * (self.EI * k**2 + self.GA * g1**2 + self.EA * (g3 - 1) ** 2)


def test_axial_correction_is_the_difference_of_the_laws():
    """Force and tangent of the correction equal the planner's semi-discrete hyperelastic minus the
    linear internal force (same one-point rule), at stretches between about 0.6 and 1.6."""
    n, L = 6, 1.5
    args = (2.0, 3.0, 0.7, 1.0, 0.1, L)
    s = np.linspace(0.0, L, n + 1)
    rng = np.random.default_rng(3)
    X = np.column_stack([s * 1.1, 0.2 * np.sin(2 * s), 0.4 * np.sin(s)]) + 0.05 * rng.standard_normal((n + 1, 3))
    X[:, :2] *= 1 + 0.5 * np.sin(3 * s)[:, None]
    F_h, K_h = internal_force(PlanarBeam(*args), s, X, with_tangent=True)
    F_l, K_l = internal_force(_LinearAxialBeam(*args), s, X, with_tangent=True)
    stretch = PlanarBeam(*args).strain_measure(0.5 * (X[1:] + X[:-1]), np.diff(X, axis=0) / (L / n))
    assert stretch.min() < 0.8 and stretch.max() > 1.3
    F, K = axial_correction(X, L / n, args[0], with_tangent=True)
    np.testing.assert_allclose(F, F_h - F_l, atol=1e-12)
    np.testing.assert_allclose(K, (K_h - K_l).toarray(), atol=1e-11)


def _hanging_beam(elements):
    return scene_from_dict(
        {
            "gravity": [0.0, -9.81],
            "time": {"end": 2.0, "elements": 40},
            "beam": {
                "EA": 50.0,
                "GA": 50.0,
                "EI": 2.0,
                "rhoA": 1.0,
                "rhoI": 0.01,
                "L": 1.0,
                "elements": elements,
                "anchor": [0.0, 0.0, 0.3],
                "end": {"mass": 0.5, "inertia": 0.02},
            },
            "trajectory": {"kind": "constant"},
        }
    )


def test_gravity_and_end_body_hold_the_plans_equilibrium():
    """A cantilever bent by gravity with a rigid end body, held by the plan's constant force and
    torque: on the plan's own mesh the Exudyn beam (with the axial correction) is exactly in
    equilibrium (measured 1.1e-13 m and 7e-15 rad), which checks gravity, end body, torque sign, the curved initial
    state and the law at once.  Exudyn's linear axial law alone drifts by 7e-3 m and 0.026 rad
    (stretch 0.975..1.15); on the default finer mesh the offset is the mesh difference (1.3e-3 m)."""
    scene = _hanging_beam(8)
    result = plan(scene)
    assert result.u[0, 2] > 7.0  # the torque holds the beam up: the sign convention matters
    same = verify_beam(result, VerifyOptions(elements=8))
    assert same.max_error < 5e-13 and same.settings["max_theta_error_rad"] < 5e-13
    linear = verify_beam(result, VerifyOptions(elements=8), axial_law="linear")
    assert linear.max_error > 3e-3 and linear.settings["max_theta_error_rad"] > 0.01
    finer = verify(result, scene)
    assert finer.settings["elements"] == 16 and finer.max_error < 2e-3


@pytest.mark.parametrize("EA, ratio", [(1.0, 5.0), (100.0, None)])
def test_axial_law_effect(EA, ratio):
    """Ex. 4.30 at 10x50: with EA = 1 (stretch 0.47..1.67) the linear law gives 0.143 m instead of
    0.0135 m and does not converge (0.143 m at 20x100 too); with EA = 100 (stretch 0.98..1.02) both
    give 9.05e-3 m (0.1 % apart)."""
    base = beam_problem("line", 10, 50)
    result = plan_problem(dataclasses.replace(base, model=PlanarBeam(EA, 1.0, 1.0, 1.0, 1.0, 1.0, gravity=(0.0, 0.0))))
    hyper = verify_beam(result)
    linear = verify_beam(result, axial_law="linear")
    if ratio is not None:
        assert linear.max_error > ratio * hyper.max_error, (linear.max_error, hyper.max_error)
    else:
        assert linear.max_error == pytest.approx(hyper.max_error, rel=0.01)
