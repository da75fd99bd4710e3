"""Actuator and rope limits (``[limits]``): the peaks a plan is judged by, the verdict at the limit,
and what the command line writes and exits with.

The peaks are recomputed here from ``result.npz`` by other routes than the planner's (norms of the
written actuation, finite differences of the joint angles, the contact forces between the lines), so
a wrong measure fails these tests.
"""

import json

import numpy as np
import pytest

import ffcontrol
from ffcontrol import kinds
from ffcontrol.cli import EXIT_INPUT, EXIT_PLAN, main
from ffcontrol.scene import load_scene


SMALL = {
    "ex4_25_string_mass": ["rope.elements=16", "time.elements=64"],
    "ex4_29_beam_circle": ["beam.elements=6", "time.elements=30"],
    "beam3d_spatial": ["beam.elements=6", "time.elements=40"],
    "ex5_3_cooperative": ["rope.elements=5", "time.elements=60"],
    "ex5_arm": ["beam.elements=6", "time.elements=40"],
}


def _scene(stem, *more):
    from ffcontrol.scene import examples_dir

    return load_scene(examples_dir() / f"{stem}.toml", SMALL[stem] + list(more))


def _plan_cli(tmp_path, stem, *sets, keep=False, out="out"):
    from ffcontrol.scene import examples_dir

    out = tmp_path / out
    args = ["plan", str(examples_dir() / f"{stem}.toml"), "--out", str(out)]
    for s in SMALL[stem] + list(sets):
        args += ["--set", s]
    if keep:
        args.append("--keep-infeasible")
    return main(args), out


@pytest.fixture(scope="module")
def rope_plan():
    return ffcontrol.plan(_scene("ex4_25_string_mass"))


def test_the_rope_force_limit_holds_just_above_the_peak_and_fails_just_below(tmp_path, rope_plan, capsys):
    peak = np.linalg.norm(rope_plan.u, axis=1).max()  # the written actuation's own norm
    code, out = _plan_cli(tmp_path, "ex4_25_string_mass", f"limits.force_max={1.01 * peak}")
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())["limits"]
    assert summary["passed"] and summary["binding"] == "limits.force_max"
    u = np.load(out / "result.npz")["u"]
    assert summary["limits.force_max"]["peak"] == pytest.approx(np.linalg.norm(u, axis=1).max(), rel=1e-12)
    t_peak = np.load(out / "result.npz")["t"][np.argmax(np.linalg.norm(u, axis=1))]
    assert summary["limits.force_max"]["t"] == pytest.approx(t_peak)
    capsys.readouterr()
    code, out = _plan_cli(tmp_path, "ex4_25_string_mass", f"limits.force_max={0.99 * peak}", out="refused")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == EXIT_PLAN and not out.exists()  # nothing written
    assert len(err) == 1 and "limits.force_max" in err[0] and f"{peak:.4g} N" in err[0] and "t = " in err[0]


def test_keep_infeasible_writes_the_plan_and_still_exits_3(tmp_path, rope_plan):
    peak = np.linalg.norm(rope_plan.u, axis=1).max()
    code, out = _plan_cli(tmp_path, "ex4_25_string_mass", f"limits.force_max={0.5 * peak}", keep=True)
    assert code == EXIT_PLAN
    summary = json.loads((out / "summary.json").read_text())["limits"]
    assert summary["passed"] is False
    assert summary["limits.force_max"]["utilisation"] == pytest.approx(2.0, rel=1e-9)


def test_the_least_rope_tension_agrees_with_the_contact_forces(rope_plan):
    """Element tensions from the law against the contact forces between the lines (the slab balance):
    two routes to the tension, which agree to the mesh's order."""
    scene = _scene("ex4_25_string_mass", "limits.tension_min=0.0", "limits.tension_max=1e6")
    report = ffcontrol.plan(scene).limits
    least = report.worst("limits.tension_min").extreme
    largest = report.worst("limits.tension_max").extreme
    contact = np.linalg.norm(rope_plan.contact, axis=2)
    assert least == pytest.approx(contact.min(), rel=0.05)
    assert largest == pytest.approx(contact.max(), rel=0.05)
    assert least > 0


def test_a_lower_limit_counts_the_least_value_and_reports_where(rope_plan):
    from ffcontrol.limits import rope_measures, usage

    m = [x for x in rope_measures(rope_plan) if x.key == "limits.tension_min"][0]
    least = float(np.min(m.values))
    ok, bad = usage(m, 0.9 * least), usage(m, 1.1 * least)
    assert ok.passed and not bad.passed
    assert ok.utilisation == pytest.approx(0.9) and bad.utilisation == pytest.approx(1.1)
    assert 0.0 <= bad.place <= rope_plan.s[-1] and rope_plan.t[0] <= bad.t <= rope_plan.t[-1]


def test_the_python_api_returns_an_infeasible_plan_with_its_verdict(rope_plan):
    peak = np.linalg.norm(rope_plan.u, axis=1).max()
    result = ffcontrol.plan(_scene("ex4_25_string_mass", f"limits.force_max={0.9 * peak}"))
    assert result.limits is not None and not result.limits.passed
    assert "limits.force_max" in result.limits.violation()
    assert ffcontrol.plan(_scene("ex4_25_string_mass")).limits is None  # no [limits]: not judged


def test_the_arm_joint_speeds_agree_with_differences_of_its_angles(tmp_path):
    """On a time mesh fine enough for the 2 s maneuver (differences of the angles at 40 time elements
    are 7 % off the peak speed, at 120 2 %, at 480 0.1 %)."""
    code, out = _plan_cli(
        tmp_path, "ex5_arm", "time.elements=160", "limits.torque_max=1e6", "limits.joint_speed_max=[1e3, 1e3, 1e3]"
    )
    assert code == 0
    r = np.load(out / "result.npz")
    summary = json.loads((out / "summary.json").read_text())["limits"]
    rates = np.gradient(r["arm.q"], r["t"], axis=0)  # finite differences, not the planner's joint speeds
    each = summary["limits.joint_speed_max"]["each"]
    assert [e["what"][-1] for e in each] == ["A", "B", "C"]
    for j, e in enumerate(each):
        assert e["peak"] == pytest.approx(np.abs(rates[:, j]).max(), rel=0.015)
    torques = [e["peak"] for e in summary["limits.torque_max"]["each"]]
    assert torques == pytest.approx(np.abs(r["u"]).max(axis=0), rel=1e-12)


def test_a_per_joint_limit_applies_to_its_joint(tmp_path):
    plan = ffcontrol.plan(_scene("ex5_arm"))
    peaks = np.abs(plan.u).max(axis=0)
    limit = [float(2 * peaks[0]), float(2 * peaks[1]), float(0.5 * peaks[2])]  # only joint C is over its limit
    result = ffcontrol.plan(_scene("ex5_arm", f"limits.torque_max={limit}"))
    bad = [u for u in result.limits.usages if not u.passed]
    assert [u.measure.what for u in bad] == ["the torque at joint C"]


@pytest.mark.parametrize(
    "sets, message",
    [
        (["limits.torque_max=3"], "limits.torque_max: does not apply"),
        (["limits.force_max=-1"], "limits.force_max: must be > 0"),
        (["limits.tension_min=-1"], "limits.tension_min: must be >= 0"),
    ],
)
def test_bad_limits_are_scene_errors(tmp_path, capsys, sets, message):
    code, out = _plan_cli(tmp_path, "ex4_25_string_mass", *sets)
    assert code == EXIT_INPUT and not out.exists()
    assert message in capsys.readouterr().err


def test_a_torque_limit_needs_one_or_three_values(tmp_path, capsys):
    code, _ = _plan_cli(tmp_path, "ex5_arm", "limits.torque_max=[1.0, 2.0]")
    assert code == EXIT_INPUT and "limits.torque_max" in capsys.readouterr().err


@pytest.mark.parametrize("stem", ["ex4_29_beam_circle", "beam3d_spatial", "ex5_3_cooperative", "ex5_arm"])
def test_every_limit_a_kind_takes_is_measured(stem):
    """The seam: a kind that takes a limit key measures it in its plans."""
    scene = _scene(stem)
    kind = kinds.get(scene["scene.kind"])
    from ffcontrol.scene import SCHEMA

    taken = {k.path for k in SCHEMA if k.path.startswith("limits.") and kind.takes(k.path)}
    assert taken
    plan = ffcontrol.plan(scene)
    measured = {m.key for m in kind.limit_measures(plan)}
    assert taken == measured
    for m in kind.limit_measures(plan):
        assert np.all(np.isfinite(m.values)) and m.values.shape[0] == len(plan.t)


def test_the_transport_pull_is_the_force_on_the_body():
    scene = _scene("ex5_3_cooperative", "limits.pull_min=0.0")
    result = ffcontrol.plan(scene)
    pulls = [u.extreme for u in result.limits.usages]
    assert pulls == pytest.approx(np.linalg.norm(result.contact, axis=2).min(axis=0), rel=1e-12)
    assert min(pulls) > 0  # the ropes of Ex. 5.3 stay taut at the body
