"""``ffcontrol bench`` writes its table, CSV files and the error-against-run-time plot."""

import csv

from matplotlib.image import imread

from ffcontrol.cli import main


def test_quick_bench_writes_its_files(tmp_path, capsys):
    code = main(["bench", "--quick", "--repeat", "1", "--methods", "all", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0, out                        # every target met
    rows = list(csv.DictReader(open(tmp_path / "bench.csv")))
    assert {r["case"] for r in rows} == {"bar", "ex4_24", "ex4_26", "ex4_29"}
    assert {r["method"] for r in rows} == {"stfem-recursive", "stfem-march", "stfem-direct", "moc",
                                           "sequential-dae", "optimal-control"}
    # the sequential DAE of the consistent-mass bar runs away; the space-time plan converges
    seq = [float(r["error"]) for r in rows if r["method"] == "sequential-dae"]
    assert len(seq) == 2 and min(seq) > 1.0
    assert {r["case"] for r in rows if r["method"] == "moc"} == {"bar", "ex4_24"}
    for case in ("bar", "ex4_24", "ex4_26", "ex4_29"):
        errs = {m: [float(r["error"]) for r in rows if r["case"] == case and r["method"] == m]
                for m in ("stfem-recursive", "stfem-march")}
        assert errs["stfem-recursive"][1] < errs["stfem-recursive"][0]    # finer mesh, smaller error
        # both solve the same discrete problem
        for a, b in zip(errs["stfem-recursive"], errs["stfem-march"]):
            assert abs(a - b) <= 1e-6 * b
    fwd = list(csv.DictReader(open(tmp_path / "forward.csv")))
    assert len(fwd) == 6 and all(float(r["forward_wall_s"]) > 0 and float(r["ratio"]) > 0 for r in fwd)
    img = imread(tmp_path / "error_vs_runtime.png")
    assert img.shape[0] > 400 and img.std() > 0.05
    md = (tmp_path / "bench.md").read_text()
    assert "| ex4_24_verify |" in md and "ratio plan / forward" in md
    assert "| stiff EA/rhoA = 1e6 | plans |" in md and "| stiff free end EA/rhoA = 1e5 | refused |" in md
    assert "Growth of run time with the number of space-time nodes" in md and "| bar | stfem-recursive |" in md
