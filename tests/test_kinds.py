"""The registry of kinds: every built-in kind is complete, plans of every kind share the Plan protocol,
and a kind from another package, registered through the real entry-point API, is loaded, checked,
planned, verified and written by the unchanged scene loader and command line."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from ffcontrol import kinds
from ffcontrol.cli import EXIT_VERIFY, main
from ffcontrol.plan_protocol import Plan
from ffcontrol.scene import load_scene, schema

PLUGINS = Path(__file__).resolve().parent / "plugins"


def test_the_builtin_order_does_not_depend_on_what_was_imported_first():
    """A planner that imports another kind's module (the arm's imports the beam's) before any scene is
    loaded must not reorder the registry."""
    import subprocess

    code = "import ffcontrol.kinds.beam, ffcontrol.kinds.arm; from ffcontrol import kinds; print(kinds.names())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == str(list(kinds.BUILTIN))


def test_every_builtin_kind_is_registered_with_its_keys():
    assert kinds.names()[: len(kinds.BUILTIN)] == list(kinds.BUILTIN)
    owned = {}
    for kind in kinds.kinds():
        assert 0 < kind.tolerance < 0.1 and kind.summary
        for key in kind.keys():
            assert key.path not in owned, f"{key.path} defined by {owned.get(key.path)} and {kind.name}"
            owned[key.path] = kind.name
    # the schema holds every key once, and a kind's own key applies to that kind
    paths = [k.path for k in schema()]
    assert len(paths) == len(set(paths))
    for key in schema():
        if key.path in owned:
            assert owned[key.path] in key.when["scene.kind"]


@pytest.mark.parametrize(
    "stem, sets",
    [("ex4_24_string_line", ["rope.elements=12", "time.elements=36"]), ("ex3_17_crane", ["time.elements=200"])],
)
def test_plans_of_every_kind_follow_the_plan_protocol(example, stem, sets, tmp_path):
    import ffcontrol

    scene = load_scene(example(stem), sets)
    p = ffcontrol.plan(scene)
    assert isinstance(p, Plan) and p.kind == scene["scene.kind"]
    assert p.u.shape == (len(p.t), len(p.u_names))
    ver = p.verify(scene)
    assert p.verification is ver and ver.passed
    written = p.write(tmp_path / "r")
    assert {f.name for f in written} >= {"result.npz", "summary.json", "verification.npz"}


@pytest.fixture
def point_mass(tmp_path, monkeypatch):
    """The test plugin installed as a distribution with an ``ffcontrol.kinds`` entry point."""
    info = tmp_path / "ffcontrol_point_mass-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: ffcontrol-point-mass\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[ffcontrol.kinds]\npoint_mass = ffcontrol_point_mass:KIND\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.syspath_prepend(str(PLUGINS))
    saved = dict(kinds._KINDS)
    monkeypatch.setattr(kinds, "_loaded", False)
    yield
    kinds._KINDS.clear()
    kinds._KINDS.update(saved)
    sys.modules.pop("ffcontrol_point_mass", None)


SCENE = """
gravity = [0.0, -9.81]
[time]
end = 2.0
elements = 200
[mass]
m = 3.0
[trajectory]
kind = "line"
origin = "absolute"
start = [0.0, 1.0]
displacement = [1.0, 0.5]
profile = "polynomial"
t0 = 0.0
tf = 2.0
"""


def test_a_plugin_kind_is_planned_verified_and_written(point_mass, tmp_path, capsys):
    path = tmp_path / "mass.toml"
    path.write_text(SCENE)
    scene = load_scene(path)
    assert scene["scene.kind"] == "point_mass" and scene.dim == 2  # claimed by its table
    assert "point_mass" in next(k for k in schema() if k.path == "scene.kind").choices
    out = tmp_path / "r"
    assert main(["plan", str(path), "--out", str(out), "--verify"]) == 0
    assert "point mass, peak force" in capsys.readouterr().out
    with np.load(out / "result.npz") as r:
        u = r["u"]
    # the exact inverse m (gamma'' - g) of a smooth step: at rest at both ends, m g held up
    assert np.allclose(u[0], [0.0, 3.0 * 9.81]) and np.allclose(u[-1], [0.0, 3.0 * 9.81])
    ver = json.loads((out / "summary.json").read_text())["verification"]
    assert ver["passed"] and ver["tolerance"] == 1e-3
    # the same check says no to an impossible tolerance
    assert main(["plan", str(path), "--out", str(out), "--verify", "--set", "verify.tolerance=1e-12"]) == EXIT_VERIFY
    # its keys are checked like any other: a negative mass is refused naming the key
    assert main(["check", str(path), "--set", "mass.m=-1"]) == 2
    assert "mass.m: must be > 0" in capsys.readouterr().err


def test_a_broken_plugin_is_one_line_naming_it(tmp_path, monkeypatch, capsys):
    info = tmp_path / "broken-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: broken\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[ffcontrol.kinds]\nbroken = no_such_module_anywhere:KIND\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    saved = dict(kinds._KINDS)
    monkeypatch.setattr(kinds, "_loaded", False)
    try:
        code = main(["check", str(Path(__file__).resolve().parents[1] / "examples" / "ex4_24_string_line.toml")])
    finally:
        kinds._KINDS.clear()
        kinds._KINDS.update(saved)
        kinds._loaded = True
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "plugin kind 'broken'" in err[0]
