"""``ffcontrol sweep`` and ``--perturb``: every row equals a separate plan of its point, a refused
point is a row and not the end, a dask cluster gives the serial rows, and a model error raises the
tracking error of the nominal plan."""

import json

import numpy as np
import pytest

from ffcontrol.cli import EXIT_INPUT, main
from ffcontrol.scene import examples_dir
from ffcontrol.sweep import read_csv, split_values

SCENE = str(examples_dir() / "ex4_25_string_mass.toml")
MESH = ["rope.elements=12", "time.elements=48"]


def _sweep(tmp_path, *args, out="sweep"):
    argv = ["sweep", SCENE, "--out", str(tmp_path / out), *args]
    for s in MESH:
        argv += ["--set", s]
    return main(argv), tmp_path / out


def _plan(tmp_path, sets, name, *flags):
    argv = ["plan", SCENE, "--out", str(tmp_path / name), *flags]
    for s in MESH + sets:
        argv += ["--set", s]
    assert main(argv) == 0
    return tmp_path / name


def test_each_row_is_the_plan_of_its_point_and_a_refused_point_is_a_row(tmp_path, capsys):
    # time.end = 1.5 is shorter than the causality bound of this rope: refused, with the reason
    code, out = _sweep(tmp_path, "--vary", "rope.EA=20,40", "--vary", "time.end=4,1.5", "--workers", "2")
    assert code == 0
    rows = read_csv(out / "sweep.csv")
    assert [(r["rope.EA"], r["time.end"]) for r in rows] == [("20", "4"), ("20", "1.5"), ("40", "4"), ("40", "1.5")]
    assert [r["status"] for r in rows] == ["ok", "refused", "ok", "refused"]
    assert all("time." in r["reason"] and "too short" in r["reason"] for r in rows if r["status"] == "refused")
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "point 4/4" in printed and "2 of 4 points planned" in printed
    for r in rows:
        if r["status"] != "ok":
            continue
        folder = _plan(tmp_path, [f"rope.EA={r['rope.EA']}", f"time.end={r['time.end']}"], f"p{r['rope.EA']}")
        u = np.load(folder / "result.npz")["u"]
        assert float(r["peak_abs_rope.fx"]) == pytest.approx(np.abs(u[:, 0]).max(), rel=1e-12)
        assert float(r["peak_abs_rope.fy"]) == pytest.approx(np.abs(u[:, 1]).max(), rel=1e-12)
        tension = np.load(folder / "result.npz")["rope.contact"]
        assert float(r["min_tension_N"]) == pytest.approx(np.linalg.norm(tension, axis=2).min(), rel=0.05)


def test_a_model_error_raises_the_tracking_error(tmp_path):
    code, out = _sweep(
        tmp_path, "--vary", "rope.EA=20", "--verify", "--perturb", "rope.EA=0.9,1,1.1", "--executor", "serial"
    )
    assert code == 0
    rows = {r["perturb.rope.EA"]: r for r in read_csv(out / "sweep.csv")}
    nominal = float(rows["1"]["tracking_error_m"])
    # factor 1 is the nominal model: the same forward check, the same error
    assert float(rows["1"]["tracking_error_perturbed_m"]) == pytest.approx(nominal, rel=1e-12)
    for f in ("0.9", "1.1"):
        assert float(rows[f]["tracking_error_perturbed_m"]) > 10 * nominal
        assert float(rows[f]["tracking_error_m"]) == pytest.approx(nominal, rel=1e-12)  # the plan is nominal


def test_plan_perturb_reports_both_errors(tmp_path, capsys):
    folder = _plan(tmp_path, [], "pert", "--verify", "--perturb", "rope.end.mass=1.1")
    summary = json.loads((folder / "summary.json").read_text())
    pert = summary["perturbed"]
    assert pert["factors"] == {"rope.end.mass": 1.1} and pert["values"]["rope.end.mass"] == pytest.approx(1.1)
    assert pert["verification"]["max_tracking_error"] > 10 * summary["verification"]["max_tracking_error"]
    assert "perturbed (rope.end.mass x 1.1)" in capsys.readouterr().out


@pytest.mark.parametrize(
    "args, message",
    [
        (["--vary", "rope.EAX=1,2"], "rope.EAX"),
        (["--vary", "rope.EA=1,-2"], "rope.EA: must be > 0"),
        (["--vary", "rope.EA=1,,2"], "a value is empty"),
        (["--vary", "rope.EA=1", "--vary", "rope.EA=2"], "varied twice"),
        (["--perturb", "rope.EA=1.1"], "add --verify"),
        (["--vary", "rope.EA=1", "--verify", "--perturb", "time.end=1.1"], "not a model parameter"),
        (["--vary", "rope.EA=1", "--verify", "--perturb", "rope.EA=0"], "a factor > 0"),
        ([], "nothing to vary"),
    ],
)
def test_bad_sweeps_are_refused_before_any_plan(tmp_path, capsys, args, message):
    code, out = _sweep(tmp_path, *args)
    assert code == EXIT_INPUT and not out.exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_perturb_needs_verify_and_a_parameter(tmp_path, capsys):
    argv = ["plan", SCENE, "--out", str(tmp_path / "x"), "--perturb", "rope.EA=1.1"]
    assert main(argv) == EXIT_INPUT and "add --verify" in capsys.readouterr().err
    argv = ["plan", SCENE, "--out", str(tmp_path / "x"), "--verify", "--perturb", "rope.name=2"]
    assert main(argv) == EXIT_INPUT and "not a model parameter" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_values_split_at_top_level_commas():
    assert split_values("gravity=[0, -9.81],[0, -1.62]") == ("gravity", ["[0, -9.81]", "[0, -1.62]"])
    assert split_values("rope.law='linear','hyperelastic'") == ("rope.law", ["'linear'", "'hyperelastic'"])


@pytest.mark.slow
def test_a_dask_cluster_gives_the_serial_rows(tmp_path):
    from distributed import LocalCluster

    args = ["--vary", "rope.EA=20,40,80", "--vary", "rope.end.mass=0.5,1"]
    code, serial = _sweep(tmp_path, *args, "--executor", "serial", out="serial")
    assert code == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        address = cluster.scheduler_address.removeprefix("tcp://")
        code, dasked = _sweep(tmp_path, *args, "--executor", f"dask://{address}", out="dask")
    assert code == 0
    a, b = read_csv(serial / "sweep.csv"), read_csv(dasked / "sweep.csv")
    drop = {"runtime_s"}
    assert [{k: v for k, v in r.items() if k not in drop} for r in a] == [
        {k: v for k, v in r.items() if k not in drop} for r in b
    ]
    assert all(r["status"] == "ok" for r in a)


@pytest.mark.parametrize(
    "stem, mesh, key",
    [
        ("ex5_3_cooperative", ["rope.elements=4", "time.elements=60"], "body.mass"),
        ("ex5_arm", ["beam.elements=6", "time.elements=60"], "beam.EI"),
        ("ex4_29_beam_circle", ["beam.elements=6", "time.elements=30"], "beam.rhoA"),
    ],
)
def test_every_kind_perturbs_its_forward_model(tmp_path, stem, mesh, key):
    """Factor 1 reproduces the nominal forward check exactly; 10 % more raises its error."""
    from ffcontrol import api, kinds
    from ffcontrol.perturb import perturbed_scene, perturbed_verification
    from ffcontrol.scene import load_scene
    from ffcontrol.verify import verify

    path = examples_dir() / f"{stem}.toml"
    scene = load_scene(path, mesh)
    kind = kinds.get(scene["scene.kind"])
    plan = api.plan(scene)
    nominal = verify(plan, scene).max_error
    same = perturbed_verification(kind, plan, scene, perturbed_scene(path, mesh, {key: 1.0}))
    assert same.max_error == pytest.approx(nominal, rel=1e-12)
    more = perturbed_verification(kind, plan, scene, perturbed_scene(path, mesh, {key: 1.1}))
    assert more.failure is None and more.max_error > 2 * nominal
