"""The command line: examples end to end, overrides, and every bad input of the issue."""

import json
import subprocess
import sys

import numpy as np
import pytest

from ffcontrol.cli import main


def run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


STEMS = [
    "ex4_23_bar",
    "ex4_24_string_line",
    "ex4_25_string_mass",
    "ex4_26_string_helix",
    "ex4_28_helix_noise",
    "ex4_29_beam_circle",
    "ex4_30_beam_line",
]


@pytest.mark.parametrize("stem", STEMS)
def test_every_example_plans(capsys, tmp_path, example, stem):
    out = tmp_path / stem
    code, text, err = run(capsys, "plan", example(stem), "--out", out)
    assert code == 0, err
    with np.load(out / "result.npz") as res:
        t, u, names = res["t"], res["u"], list(res["u_names"])
        name = names[0].split(".")[0]
        x = res[f"{name}.x"]
        v = res[f"{name}.v"]
    summary = json.loads((out / "summary.json").read_text())
    d = u.shape[1]
    beam = "beam" in stem
    assert names == ([f"{name}.{c}" for c in ("fx", "fy", "m")] if beam else [f"{name}.f{c}" for c in "xyz"[:d]])
    assert x.shape == (len(t), summary["subsystems"][name]["mesh"]["n_s"] + 1, d) == v.shape
    assert summary["newton_iterations"] <= 6 and summary["residual"] <= 1e-10
    assert summary["unknowns"] == (x.shape[1] * 2 * (len(t) - 1) * d + (len(t) - 1) * d)
    assert np.all(np.isfinite(u))
    # at rest before the motion the actuator carries the weight: u = -m g
    g = np.zeros(d) if stem == "ex4_23_bar" or beam else np.eye(d)[-1] * -9.81
    mass = 1.0 if stem in ("ex4_23_bar", "ex4_24_string_line") else 2.0
    np.testing.assert_allclose(u[0], -mass * g, atol=1e-8)


def test_plots_are_written(capsys, tmp_path, example):
    code, _, err = run(capsys, "plan", example("ex4_23_bar"), "--out", tmp_path / "bar", "--plots")
    assert code == 0, err
    for f in ("actuation.png", "snapshots.png", "stretch.png"):
        assert (tmp_path / "bar" / f).stat().st_size > 10_000


def test_set_overrides_make_a_sweep(capsys, tmp_path, example):
    peaks = []
    for EA in (5.0, 20.0):
        code, _, err = run(
            capsys,
            "plan",
            example("ex4_25_string_mass"),
            "--out",
            tmp_path / f"EA{EA}",
            "--set",
            f"rope.EA={EA}",
            "--set",
            "rope.elements=10",
            "--set",
            "time.elements=60",
        )
        assert code == 0, err
        summary = json.loads((tmp_path / f"EA{EA}" / "summary.json").read_text())
        peaks.append(summary["subsystems"]["rope"]["equilibrium"]["length"])
        assert summary["subsystems"]["rope"]["mesh"]["n_s"] == 10
    assert peaks[0] > peaks[1]  # a softer rope hangs longer


def test_check_and_examples_commands(capsys, example):
    code, out, _ = run(capsys, "check", example("ex4_24_string_line"))
    assert code == 0 and "30900 unknowns" in out and "travel time" in out
    code, out, _ = run(capsys, "examples")
    assert code == 0 and all(stem in out for stem in STEMS)


BAD = [
    # (scene stem, overrides, exit code, text that must appear, key named)
    ("ex4_24_string_line", ["rope.EAA=1"], 2, "unknown key", "rope.EAA"),
    ("ex4_24_string_line", ['rope.elements="ten"'], 2, "must be an integer", "rope.elements"),
    ("ex4_24_string_line", ["rope.elements=2.5"], 2, "must be an integer", "rope.elements"),
    ("ex4_24_string_line", ["rope.EA=0"], 2, "must be > 0", "rope.EA"),
    ("ex4_24_string_line", ["rope.rhoA=-1"], 2, "must be > 0", "rope.rhoA"),
    ("ex4_24_string_line", ["rope.L=0.0"], 2, "must be > 0", "rope.L"),
    ("ex4_25_string_mass", ["rope.end.mass=0"], 2, "must be > 0", "rope.end.mass"),
    ("ex4_24_string_line", ["rope.elements=0"], 2, "must be >= 1", "rope.elements"),
    ("ex4_24_string_line", ["time.elements=0"], 2, "must be >= 1", "time.elements"),
    ("ex4_24_string_line", ["rope.EA=nan"], 2, "must be finite", "rope.EA"),
    ("ex4_24_string_line", ["gravity=[0.0, -inf]"], 2, "must be finite", "gravity"),
    ("ex4_24_string_line", ["time.end=inf"], 2, "must be finite", "time.end"),
    ("ex4_24_string_line", ["trajectory.displacement=[1.0]"], 2, "components", "trajectory.displacement"),
    ("ex4_24_string_line", ["trajectory.radius=2.0"], 2, "does not apply", "trajectory.radius"),
    ("ex4_26_string_helix", ["gravity=[0.0, -9.81]"], 2, "3-D", "trajectory.kind"),
    ("ex4_24_string_line", ["time.end=4.5"], 3, "too short", "time.end"),
    ("ex4_24_string_line", ["time.start=1.0"], 3, "too short", "time.start"),
    (
        "ex4_24_string_line",
        ["trajectory.displacement=[0.0, -3.0]", "trajectory.tf=2.6"],
        3,
        "goes slack",
        "rope 'rope'",
    ),
    ("ex4_28_helix_noise", ["trajectory.noise.spacing=0.1"], 3, "goes slack", "rope 'rope'"),
    ("ex4_24_string_line", ["time.elements=600"], 3, "too fine in time", "time.elements"),
    ("ex4_24_string_line", ["solver.max_iterations=2"], 3, "Newton did not converge", "rope 'rope'"),
]


@pytest.mark.parametrize("stem, overrides, code, text, key", BAD, ids=[f"{b[1][0]}" for b in BAD])
def test_bad_input_is_refused_in_one_line(capsys, tmp_path, example, stem, overrides, code, text, key):
    out = tmp_path / "out"
    args = ["plan", example(stem), "--out", out]
    for o in overrides:
        args += ["--set", o]
    got, stdout, err = run(capsys, *args)
    assert got == code
    assert err.count("\n") == 1 and text in err and key in err, err
    assert not out.exists() and list(tmp_path.iterdir()) == []  # nothing written, no temp files


def test_slack_error_names_place_and_time(capsys, tmp_path, example):
    _, _, err = run(
        capsys,
        "plan",
        example("ex4_24_string_line"),
        "--out",
        tmp_path / "o",
        "--set",
        "trajectory.displacement=[0.0, -3.0]",
        "--set",
        "trajectory.tf=2.6",
    )
    assert " at s = " in err and " t = " in err and "stretch" in err


def test_bad_scene_files(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        "gravity = [0.0, -9.81]\n[time]\nend = 6.0\nelements = 10\n[rope]\nEA = 1.0\n"
        "rhoA = 1.0\nL = 1.0\nelements = 5\nwidth = 3\n"
    )
    code, _, err = run(capsys, "plan", bad, "--out", tmp_path / "o")
    assert code == 2 and "rope.width: unknown key" in err
    bad.write_text(
        "gravity = [0.0, -9.81]\n[time]\nend = 6.0\nelements = 10\n[rope]\nEA = 1.0\nL = 1.0\nelements = 5\n"
    )
    code, _, err = run(capsys, "plan", bad, "--out", tmp_path / "o")
    assert code == 2 and "rope.rhoA: missing" in err
    bad.write_text("[rope\nEA = 1")
    code, _, err = run(capsys, "plan", bad, "--out", tmp_path / "o")
    assert code == 2 and "not valid TOML" in err
    assert not (tmp_path / "o").exists()


def test_console_entry_point_exit_code(tmp_path, example):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ffcontrol",
            "plan",
            str(example("ex4_24_string_line")),
            "--out",
            str(tmp_path / "o"),
            "--set",
            "rope.EA=-1",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and "rope.EA" in proc.stderr and not (tmp_path / "o").exists()


def test_scene_reference_documents_every_key():
    from pathlib import Path
    from ffcontrol.scene import SCHEMA, schema_markdown

    text = (Path(__file__).resolve().parents[1] / "docs" / "scenes.md").read_text()
    missing = [k.path for k in SCHEMA if f"`{k.path}`" not in text]
    assert not missing, missing
    assert schema_markdown() in text  # the reference table is the current schema
