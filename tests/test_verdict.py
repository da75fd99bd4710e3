"""`--verify` can say no: a plan is judged against `verify.tolerance`, and a failed check exits 4."""

import dataclasses
import json

import numpy as np
import pytest

from ffcontrol.cli import EXIT_VERIFY, main
from ffcontrol.planner import plan
from ffcontrol.scene import load_scene
from ffcontrol.verify import default_tolerance, verify

# every example that plans, on a mesh coarse enough for the suite
COARSE = {
    "ex3_15_carriage": ["time.elements=100"],
    "ex3_17_crane": ["time.elements=100"],
    "ex4_23_bar": [],
    "ex4_24_string_line": ["rope.elements=12", "time.elements=36"],
    "ex4_25_string_mass": ["rope.elements=12", "time.elements=48"],
    "ex4_26_string_helix": ["rope.elements=8", "time.elements=75"],
    "ex4_28_helix_noise": ["rope.elements=8", "time.elements=75"],
    "ex4_29_beam_circle": [],
    "ex4_30_beam_line": [],
    "ex4_31_membrane": ["membrane.elements=[2, 2]", "time.elements=20"],
    "ex5_3_cooperative": ["rope.elements=5", "time.elements=60"],
    "ex5_3_cooperative_optimal": ["rope.elements=5", "time.elements=60"],
    "ex5_arm": ["beam.elements=10", "time.elements=60"],
    "ex5_arm_horizontal": ["beam.elements=10", "time.elements=60"],
    "beam3d_planar": ["beam.elements=5", "time.elements=25"],
    "beam3d_twist": ["beam.elements=5", "time.elements=20"],
    "beam3d_spatial": ["beam.elements=5", "time.elements=25"],
}


def _sets(overrides):
    return [a for o in overrides for a in ("--set", o)]


def test_every_example_is_covered(example):
    from ffcontrol.cli import examples_dir

    stems = {p.stem for p in examples_dir().glob("*.toml")} - {"ex5_2_pendulum"}
    assert stems == set(COARSE)


@pytest.mark.slow
@pytest.mark.parametrize("stem", sorted(COARSE))
def test_an_impossible_tolerance_fails_with_exit_4(stem, example, tmp_path, capsys):
    """No forward model tracks to 1e-9: the check must say no, write its evidence, and exit 4."""
    out = tmp_path / "r"
    code = main(
        ["plan", str(example(stem)), "--out", str(out), "--verify", *_sets(COARSE[stem] + ["verify.tolerance=1e-9"])]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == EXIT_VERIFY, err
    assert len(err) == 1 and "verify.tolerance = 1e-09" in err[0] and "worst at t =" in err[0]
    ver = json.loads((out / "summary.json").read_text())["verification"]
    assert ver["passed"] is False and ver["tolerance"] == 1e-9
    assert ver["max_tracking_error"] > ver["tolerance_m"] > 0
    with np.load(out / "verification.npz") as v:  # the evidence is written
        assert v["error"].max() == pytest.approx(ver["max_tracking_error"])
        assert v["t"][np.argmax(v["error"])] == pytest.approx(ver["worst_time_s"])


@pytest.mark.parametrize(
    "stem, kind", [("ex4_25_string_mass", "rope"), ("ex4_29_beam_circle", "beam"), ("ex3_17_crane", "crane")]
)
def test_the_example_passes_at_its_default_tolerance(stem, kind, example, tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["plan", str(example(stem)), "--out", str(out), "--verify"]) == 0
    assert "verification passed" in capsys.readouterr().out
    ver = json.loads((out / "summary.json").read_text())["verification"]
    assert ver["passed"] is True and ver["tolerance"] == default_tolerance(kind)
    assert ver["max_tracking_error"] <= ver["tolerance_m"]


@pytest.mark.parametrize("factor", [0.97, 1.03])
def test_a_perturbed_actuation_fails(example, factor):
    """Three percent more or less force than planned lets the load drift off: the same check that
    passes the plan refuses the perturbed one."""
    scene = load_scene(example("ex4_25_string_mass"), ["rope.elements=12", "time.elements=48"])
    p = plan(scene)
    good = verify(p, scene)
    bad = verify(dataclasses.replace(p, u=factor * p.u, verification=None), scene)
    assert good.passed and good.max_error < 0.2 * good.tolerance * good.scale
    assert not bad.passed and bad.max_error > 5 * good.max_error
    assert "exceeds verify.tolerance" in bad.verdict()


def test_a_forward_simulation_that_cannot_finish_fails_the_verification(example, tmp_path, capsys, monkeypatch):
    import ffcontrol.verify.rope as v

    def broken(*args, **kwargs):
        raise RuntimeError("the integrator stopped at t = 1.5 s")

    monkeypatch.setattr(v, "verify_rope", broken)
    out = tmp_path / "r"
    code = main(["plan", str(example("ex4_23_bar")), "--out", str(out), "--verify"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == EXIT_VERIFY and len(err) == 1 and "could not finish" in err[0]
    ver = json.loads((out / "summary.json").read_text())["verification"]
    assert ver["passed"] is False and "t = 1.5 s" in ver["failure"]
    assert not (out / "verification.npz").exists() and (out / "result.npz").exists()


def test_the_tolerance_is_relative_to_the_size_where_nothing_moves(example):
    import tomllib
    from ffcontrol.scene import scene_from_dict

    data = tomllib.loads(example("ex4_25_string_mass").read_text())
    data["trajectory"] = {"kind": "constant"}
    scene = scene_from_dict(data, ["rope.elements=6", "time.elements=24"])
    ver = verify(plan(scene), scene)
    assert ver.distance == 0 and ver.scale == scene["rope.L"] and ver.relative_to == "size of the system"
    assert ver.passed
