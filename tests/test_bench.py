"""``ffcontrol bench``: the files and sections it writes, the properties its numbers must have, the docs
it writes into, and its refusal of bad options before anything is measured or created.

No test here asks for a run time: a missed target is a measurement, and the bench reports it.
"""

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from ffcontrol import bench
from ffcontrol.cli import main

DOCS = Path(__file__).resolve().parents[1] / "docs" / "performance.md"
# one worker runs this module's tests, so that the quick bench of the fixture runs once
pytestmark = pytest.mark.xdist_group("bench")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """One quick bench for all tests of its output: (exit code, output folder, bench.json)."""
    out = tmp_path_factory.mktemp("bench") / "run"
    code = main(["bench", "--quick", "--repeat", "1", "--out", str(out)])
    data = json.loads((out / "bench.json").read_text()) if (out / "bench.json").exists() else None
    return code, out, data


def test_quick_bench_writes_every_section_and_reports_each_target(quick):
    code, out, data = quick
    assert code == 0
    assert {p.name for p in out.iterdir()} >= {
        "bench.md",
        "bench.json",
        "targets.csv",
        "bench.csv",
        "forward.csv",
        "error_vs_runtime.png",
    }
    md = (out / "bench.md").read_text()
    headings = re.findall(r"^## (.+)$", md, flags=re.M)
    assert headings == list(bench.SECTIONS.values())
    targets = list(csv.DictReader(open(out / "targets.csv")))
    assert [r["case"] for r in targets] == [c for c in bench.CASES if c not in bench.QUICK_SKIP]
    for r in targets:  # each one met or missed, with its measurement
        assert float(r["wall_s"]) > 0 and float(r["peak_rss_mb"]) > 0
        assert re.search(rf"^\| {r['case']} \|.*\| ({'met' if r['met'] == 'True' else 'missed'}) \|$", md, re.M)
    img = imread(out / "error_vs_runtime.png")
    assert img.shape[0] > 400 and img.std() > 0.05


def test_the_study_solves_each_discrete_problem_alike_and_converges(quick):
    _, out, _ = quick
    rows = list(csv.DictReader(open(out / "bench.csv")))
    assert {r["case"] for r in rows} == set(bench.QUICK_STUDY)
    assert {r["method"] for r in rows} == {
        "stfem-recursive",
        "stfem-march",
        "stfem-direct",
        "moc",
        "sequential-dae",
        "optimal-control",
        "stfem-extrapolated",
    }  # baselines by default
    # the sequential DAE of the consistent-mass bar runs away; the space-time plan converges
    assert all(float(r["error"]) > 1.0 for r in rows if r["method"] == "sequential-dae")
    for case in bench.QUICK_STUDY:
        errs = {
            m: [float(r["error"]) for r in rows if r["case"] == case and r["method"] == m]
            for m in ("stfem-recursive", "stfem-march", "stfem-direct")
        }
        assert errs["stfem-recursive"][1] < errs["stfem-recursive"][0]  # finer mesh, smaller error
        for m in ("stfem-march", "stfem-direct"):  # the same discrete problem
            for a, b in zip(errs["stfem-recursive"], errs[m]):
                assert abs(a - b) <= 1e-6 * b
    fwd = list(csv.DictReader(open(out / "forward.csv")))
    forward_cases = [c for c in bench.QUICK_STUDY if bench.QUICK_STUDY[c]["error"] != "analytic (2.22)"]
    assert len(fwd) == sum(len(bench.QUICK_STUDY[c]["levels"]) for c in forward_cases) and all(
        float(r["forward_wall_s"]) > 0 and float(r["plan_wall_s"]) > 0 for r in fwd
    )
    for r in fwd:  # the chain is either as accurate as the plan or said not to be
        assert (float(r["forward_error_m"]) <= float(r["tracking_error_m"])) == (r["matched"] == "True")


def test_the_studies_measure_what_their_captions_claim(quick):
    _, _, data = quick
    for r in data["march"]:  # the march and the sparse LU solve the same linear system
        assert r["difference"] < 1e-9 and r["lu_factor_nonzeros"] > r["jacobian_nonzeros"]
    composite = [r for r in data["accuracy"] if r["trajectory"].startswith("composite") and r["plan"] == "bilinear"]
    assert all(r["max_error_order"] > 1.8 for r in composite[1:])  # order 2 for C3 data
    smooth = {
        p: [r["max_error"] for r in data["accuracy"] if "(C5)" in r["trajectory"] and r["plan"] == p]
        for p in ("bilinear", "extrapolated")
    }
    assert all(e < 0.2 * b for e, b in zip(smooth["extrapolated"][1:], smooth["bilinear"][1:]))
    degree = {r["degree"]: r for r in data["degree"] if r["n_s"] == max(q["n_s"] for q in data["degree"])}
    assert degree["1 x 1"]["determined_error_order"] > 1.0  # the bilinear elements converge ...
    assert degree["2 x 2"]["whole_error_order"] < 0.5  # ... degree 2 does not at the end of the window
    for r in data["courant"]:  # the check refuses exactly the meshes the estimate condemns
        assert (r["check"] == "refused") == (r["amplification"] > r["limit"])
    bad = max(data["courant"], key=lambda r: r["amplification"])
    assert bad["error"] > 10 * min(r["error"] for r in data["courant"])
    dev = [r["edge_deviation_m"] for r in data["membrane"]]
    assert dev[1] < dev[0] / 3
    assert data["membrane_forward"]["tracking_relative"] < 0.01  # of the edge's path
    extension = [r["error"] for r in data["discrete_routes"] if r["route"] == "BDF2 on the minimal extension"]
    assert extension[1] < extension[0] / 3
    for example in ("crane (Ex. 3.17)", "carriage (Ex. 3.15)"):
        checks = [r["tracking_error_m"] for r in data["discrete_forward"] if r["example"] == example]
        assert checks[1] < checks[0] / 3
    for r in data["equilibria"]:  # the discrete length is the midpoint rule of the continuum's
        assert r["length_m"] == pytest.approx(r["continuum_length_m"], rel=2e-4)
    bar = [r for r in data["unknown_counts"] if r["convention"] == "velocities kept"]
    assert bar and all(r["unknowns"] == r["thesis"] for r in bar)
    stability = {r["case"]: r for r in data["stability"]}
    assert stability["stiff free end EA/rhoA = 1e5"]["result"] == "refused"
    assert all(np.isfinite(r["ratio"]) for r in data["stability"] if r["ratio"] is not None)


def _exit_code(argv):
    """The CLI's exit code, whether ``main`` returns it or the argument parser exits with it."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def test_every_table_of_the_performance_docs_is_a_bench_section():
    text = DOCS.read_text()
    assert bench.marker_problems(text, bench.SECTIONS) == []
    inside = None
    for k, line in enumerate(text.splitlines(), 1):
        m = re.fullmatch(r"<!-- (/?)bench:([\w-]+) -->", line.strip())
        if m:
            inside = None if m.group(1) else m.group(2)
        elif line.startswith("|"):
            assert inside is not None, f"docs/performance.md:{k} is a table line outside the bench's sections"
    assert not re.search(r"\bissues? \d|\bstop \d", text)


def test_replace_blocks_keeps_the_prose():
    text = "# T\n\nprose 1\n<!-- bench:a -->\nold\n<!-- /bench:a -->\nprose 2\n<!-- bench:b --><!-- /bench:b -->\n"
    assert bench.marker_problems(text, ["a", "b"]) == []
    assert bench.marker_problems(text, ["a", "c"]) == ["needs exactly one <!-- bench:c --> ... <!-- /bench:c --> pair"]
    new = bench.replace_blocks(text, {"a": "| x |\n", "b": "y"})
    assert new == (
        "# T\n\nprose 1\n<!-- bench:a -->\n| x |\n<!-- /bench:a -->\nprose 2\n<!-- bench:b -->\ny\n<!-- /bench:b -->\n"
    )
    assert bench.replace_blocks(new, {"a": "| x |\n", "b": "y"}) == new


@pytest.mark.parametrize(
    "extra, option",
    [
        (["--repeat", "0"], "--repeat"),
        (["--repeat", "-2"], "--repeat"),
        (["--quick", "--docs", "DOCS"], "--docs"),
        (["--docs", "NOMARKERS"], "--docs"),
        (["--docs", "MISSING"], "--docs"),
    ],
)
def test_bad_options_are_refused_before_anything_is_created(tmp_path, capsys, extra, option):
    plain = tmp_path / "plain.md"
    plain.write_text("# no markers\n")
    extra = [
        {"DOCS": str(DOCS), "NOMARKERS": str(plain), "MISSING": str(tmp_path / "missing.md")}.get(a, a) for a in extra
    ]
    out = tmp_path / "out"
    before = plain.read_text()
    assert _exit_code(["bench", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option in err[0], err
    assert not out.exists() and plain.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain.md"]


@pytest.mark.parametrize("where", ["file", "under a file", "foreign folder"])
def test_bad_out_is_refused_before_anything_is_measured(tmp_path, capsys, where):
    f = tmp_path / "results.txt"
    f.write_text("mine\n")
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine\n")
    out = {"file": f, "under a file": f / "bench", "foreign folder": foreign}[where]
    assert _exit_code(["bench", "--out", str(out)]) == 2
    err = capsys.readouterr()
    lines = err.err.strip().splitlines()
    assert len(lines) == 1 and "--out" in lines[0], lines
    assert "targets" not in err.out  # nothing was measured
    assert f.read_text() == "mine\n" and sorted(p.name for p in foreign.iterdir()) == ["notes.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine", "results.txt"]


def test_a_command_target_times_the_whole_plan_process_and_fills_its_row():
    from ffcontrol.bench.tables import md_targets
    from ffcontrol.bench.worker import measure

    spec = {"stem": "ex4_24_string_line", "overrides": ["rope.elements=12", "time.elements=36"], "timed": "command"}
    r = measure(spec)
    assert r["mesh"] == "12x36" and r["unknowns"] > 0 and r["iterations"] >= 1
    # the whole process (the interpreter, numpy, SciPy, CasADi) outlasts and outweighs the solve inside it
    assert r["wall_s"] > r["solve_s"] > 0 and r["peak_rss_mb"] > 30 and r["base_rss_mb"] is None
    row = {**r, "case": "x_command", "target_s": 0.4, "memory_target_mb": 1024, "met": False}
    line = [ln for ln in md_targets([{**row, "tracking_error_m": None}], 1) if ln.startswith("| x_command ")]
    assert len(line) == 1 and "| 12x36 |" in line[0] and line[0].endswith("| missed |")
