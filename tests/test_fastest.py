"""``ffcontrol fastest``: the shortest admissible motion duration, to 1 %, for ropes, beams, the
transport and the arm; a maneuver 3 % shorter than the one found must violate a limit."""

import json

import numpy as np
import pytest

import ffcontrol
from ffcontrol import kinds
from ffcontrol.cli import EXIT_INPUT, EXIT_PLAN, main
from ffcontrol.fastest import window_overrides
from ffcontrol.scene import examples_dir, load_scene

CASES = {
    # stem: (small mesh, the limit that the search runs into)
    "ex4_25_string_mass": (["rope.elements=12", "time.elements=96"], "limits.force_max=25"),
    "ex4_29_beam_circle": (["beam.elements=10", "time.elements=50"], "limits.moment_max=1.8"),
    "ex5_3_cooperative": (["rope.elements=4", "time.elements=40"], "limits.force_max=14"),
    "ex5_arm": (["beam.elements=5", "time.elements=40"], "limits.torque_max=[40, 40, 12]"),
}


def _run(tmp_path, stem, *sets, out="out"):
    args = ["fastest", str(examples_dir() / f"{stem}.toml"), "--out", str(tmp_path / out)]
    for s in sets:
        args += ["--set", s]
    return main(args), tmp_path / out


@pytest.mark.parametrize("stem", list(CASES))
def test_three_percent_shorter_violates_a_limit(tmp_path, stem):
    mesh, limit = CASES[stem]
    code, out = _run(tmp_path, stem, *mesh, limit)
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    found = summary["fastest"]
    duration = found["duration_s"]
    assert summary["limits"]["passed"] and found["binding"] == limit.split("=")[0]
    # the bracket: an inadmissible duration within 1 % below the one found
    below = [t["duration_s"] for t in found["trials"] if not t["admissible"] and t["duration_s"] < duration]
    assert below and duration - max(below) <= 0.01 * duration
    assert found["plans"] == len(found["trials"])
    # the plan written is the one of that duration
    scene = load_scene(examples_dir() / f"{stem}.toml", mesh + [limit])
    kind = kinds.get(scene["scene.kind"])
    t0_key, tf_key = kind.motion_keys
    t = np.load(out / "result.npz")["t"]
    assert t[-1] == pytest.approx(scene["time.end"] - (scene[tf_key] - scene[t0_key]) + duration, rel=1e-9)
    # independently of the search: plans at the duration found and 3 % shorter
    at = ffcontrol.plan(
        load_scene(examples_dir() / f"{stem}.toml", mesh + [limit] + window_overrides(scene, kind, duration))
    )
    assert at.limits.passed
    shorter = window_overrides(scene, kind, 0.97 * duration)
    assert not ffcontrol.plan(load_scene(examples_dir() / f"{stem}.toml", mesh + [limit] + shorter)).limits.passed


def test_a_scene_over_its_limit_is_slowed_down(tmp_path):
    """The scene's own duration violates the limit: the search lengthens the maneuver."""
    mesh, _ = CASES["ex4_25_string_mass"]
    code, out = _run(tmp_path, "ex4_25_string_mass", *mesh, "limits.force_max=20.5")
    assert code == 0
    found = json.loads((out / "summary.json").read_text())["fastest"]
    assert found["duration_s"] > 2.0  # the scene's tf - t0
    assert not found["trials"][0]["admissible"]


def test_without_a_binding_limit_the_time_mesh_binds(tmp_path):
    mesh = ["rope.elements=12", "time.elements=48"]
    code, out = _run(tmp_path, "ex4_25_string_mass", *mesh, "limits.force_max=1e6")
    assert code == 0
    found = json.loads((out / "summary.json").read_text())["fastest"]
    assert found["binding"].startswith("plan refused: time mesh")
    steps = (4.0 - 0.0) / 48  # the scene's time step (time.end - time.start) / time.elements
    assert 10 * steps <= found["duration_s"] <= 1.01 * 10 * steps


@pytest.mark.parametrize(
    "sets, message",
    [
        ([], "fastest: the scene sets no limit"),
        (["limits.force_max=1e6", "solver.method='bogus'"], "solver.method"),
    ],
)
def test_what_cannot_be_searched_is_refused(tmp_path, capsys, sets, message):
    mesh, _ = CASES["ex4_25_string_mass"]
    code, out = _run(tmp_path, "ex4_25_string_mass", *mesh, *sets)
    assert code == EXIT_INPUT and not out.exists()
    assert message in capsys.readouterr().err


def test_an_unknown_limit_is_a_scene_error(tmp_path, capsys):
    code, _ = _run(tmp_path, "ex4_25_string_mass", "limits.speed=3")
    assert code == EXIT_INPUT and "limits.speed" in capsys.readouterr().err


def test_the_plan_command_refuses_the_duration_below(tmp_path):
    """`ffcontrol plan` at 3 % below the duration found exits 3 (the limit's verdict on the command line)."""
    mesh, limit = CASES["ex4_25_string_mass"]
    code, out = _run(tmp_path, "ex4_25_string_mass", *mesh, limit)
    duration = json.loads((out / "summary.json").read_text())["fastest"]["duration_s"]
    scene = load_scene(examples_dir() / "ex4_25_string_mass.toml", mesh)
    sets = mesh + [limit] + window_overrides(scene, kinds.get("rope"), 0.97 * duration)
    args = ["plan", str(examples_dir() / "ex4_25_string_mass.toml"), "--out", str(tmp_path / "below")]
    for s in sets:
        args += ["--set", s]
    assert main(args) == EXIT_PLAN and not (tmp_path / "below").exists()


def test_a_scene_that_cannot_be_planned_is_not_searched(tmp_path, capsys):
    """A mesh refused at the scene's own duration ends the search at once (exit 3), not after slowing down."""
    code, out = _run(tmp_path, "ex4_29_beam_circle", "beam.elements=5", "time.elements=100", "limits.moment_max=3")
    err = capsys.readouterr().err
    assert code == EXIT_PLAN and not out.exists()
    assert "cannot be planned at its own duration" in err and "too fine in time" in err


def test_a_kind_without_limits_is_refused_before_any_plan(tmp_path, capsys):
    args = ["fastest", str(examples_dir() / "ex3_17_crane.toml"), "--out", str(tmp_path / "c")]
    assert main(args) == EXIT_INPUT and not (tmp_path / "c").exists()
    captured = capsys.readouterr()
    assert "a crane scene takes no limits" in captured.err and captured.out == ""
