"""A results folder holds one run, whole; a place that cannot take it is refused before planning."""

import json

import pytest

import ffcontrol.planner
from ffcontrol.cli import EXIT_INPUT, EXIT_INTERNAL, main
from ffcontrol.output import MARKER, atomic_directory

BAR = ["--set", "rope.elements=5", "--set", "time.elements=20"]


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


def _one_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_a_second_run_replaces_the_first_whole(example, tmp_path, capsys):
    out = tmp_path / "bar"
    assert main(["plan", str(example("ex4_23_bar")), "--out", str(out), "--verify", *BAR]) == 0
    assert "verification.npz" in _files(out)
    assert main(["plan", str(example("ex4_23_bar")), "--out", str(out), *BAR]) == 0
    assert _files(out) == sorted([MARKER, "result.npz", "summary.json"])
    assert "verification" not in json.loads((out / "summary.json").read_text())
    assert _files(tmp_path) == ["bar"]  # no temporary folder left beside it


def test_a_failing_write_leaves_the_old_run_untouched(tmp_path):
    out = tmp_path / "run"
    with atomic_directory(out) as (tmp, _):
        (tmp / "a.txt").write_text("first")
    with pytest.raises(ZeroDivisionError):
        with atomic_directory(out) as (tmp, _):
            (tmp / "b.txt").write_text("second")
            raise ZeroDivisionError("a bug in the middle of writing")
    assert _files(out) == [MARKER, "a.txt"] and (out / "a.txt").read_text() == "first"
    assert _files(tmp_path) == ["run"]


def _no_planning(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("planned although the destination was refusable")

    monkeypatch.setattr(ffcontrol.planner, "plan", refuse)


def test_a_folder_not_written_by_ffcontrol_is_refused_not_deleted(example, tmp_path, capsys, monkeypatch):
    _no_planning(monkeypatch)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("precious")
    assert main(["plan", str(example("ex4_23_bar")), "--out", str(mine)]) == EXIT_INPUT
    assert "--out" in _one_line(capsys) and (mine / "thesis.tex").read_text() == "precious"


@pytest.mark.parametrize("where", ["file", "under_a_file"])
def test_an_out_that_cannot_be_a_folder_is_refused_before_planning(where, example, tmp_path, capsys, monkeypatch):
    _no_planning(monkeypatch)
    f = tmp_path / "notes.txt"
    f.write_text("x")
    out = f if where == "file" else f / "results"
    assert main(["plan", str(example("ex4_23_bar")), "--out", str(out)]) == EXIT_INPUT
    line = _one_line(capsys)
    assert line.startswith("ffcontrol: invalid input: --out:") and str(out) in line
    assert f.read_text() == "x" and _files(tmp_path) == ["notes.txt"]


def test_an_empty_folder_is_accepted_and_marked(example, tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    assert main(["plan", str(example("ex4_23_bar")), "--out", str(out), *BAR]) == 0
    assert (out / MARKER).is_file() and (out / "result.npz").is_file()


def test_diagnose_json_destination_is_checked_first(tmp_path, capsys):
    assert main(["diagnose", "--elements", "2", "--json", str(tmp_path)]) == EXIT_INPUT
    assert "--json" in _one_line(capsys)
    target = tmp_path / "new" / "table.json"
    assert main(["diagnose", "--elements", "2", "--json", str(target)]) == 0
    rows = json.loads(target.read_text())
    assert {r["p"] for r in rows} == {1, 2}


def test_an_internal_error_is_reported_as_a_bug(example, tmp_path, capsys, monkeypatch):
    def bug(*args, **kwargs):
        raise ValueError("operands could not be broadcast together")

    monkeypatch.setattr(ffcontrol.planner, "plan", bug)
    out = tmp_path / "r"
    assert main(["plan", str(example("ex4_23_bar")), "--out", str(out)]) == EXIT_INTERNAL
    line = _one_line(capsys)
    assert "internal error" in line and "bug" in line and "invalid input" not in line
    assert not out.exists()
