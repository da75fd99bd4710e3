"""The recorded behaviour of the command line: what every command returns and writes.

Each case is one ``ffcontrol`` command line.  Its record is the exit code, the names of the
files it wrote and, for a plan, the keys of ``result.npz`` and the actuation ``u`` at the time
nodes.  ``tests/test_behaviour.py`` runs every case and compares it with the record in
``tests/data/``; ``python tests/behaviour.py`` writes that record (only after a deliberate change
of behaviour).
"""

import contextlib
import io
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
EXAMPLES = ROOT / "examples"

# a mesh small enough for the suite for every example that plans
SMALL = {
    "ex3_15_carriage": ["time.elements=100"],
    "ex3_17_crane": ["time.elements=100"],
    "ex4_23_bar": ["rope.elements=10", "time.elements=40"],
    "ex4_24_string_line": ["rope.elements=12", "time.elements=36"],
    "ex4_25_string_mass": ["rope.elements=12", "time.elements=48"],
    "ex4_26_string_helix": ["rope.elements=8", "time.elements=75"],
    "ex4_28_helix_noise": ["rope.elements=8", "time.elements=75"],
    "ex4_29_beam_circle": ["beam.elements=6", "time.elements=60"],
    "ex4_30_beam_line": ["beam.elements=6", "time.elements=60"],
    "ex4_31_membrane": ["membrane.elements=[2, 2]", "time.elements=20"],
    "ex5_3_cooperative": ["rope.elements=5", "time.elements=60", "solver.executor=serial"],
    "ex5_3_cooperative_optimal": ["rope.elements=5", "time.elements=60", "solver.executor=serial"],
    "ex5_arm": ["beam.elements=10", "time.elements=60"],
    "ex5_arm_horizontal": ["beam.elements=10", "time.elements=60"],
}


def _sets(values):
    return [a for v in values for a in ("--set", v)]


def cases():
    """``{name: argv}``; ``{out}`` stands for a fresh folder, ``{tmp}`` for a scratch folder."""
    out = {}
    for stem, small in SMALL.items():
        out[f"plan {stem}"] = ["plan", f"{{examples}}/{stem}.toml", "--out", "{out}", *_sets(small)]
        out[f"check {stem}"] = ["check", f"{{examples}}/{stem}.toml", *_sets(small)]
    out["plan ex4_24 plots animate"] = [
        "plan",
        "{examples}/ex4_24_string_line.toml",
        "--out",
        "{out}",
        "--plots",
        "--animate",
        *_sets(SMALL["ex4_24_string_line"]),
    ]
    out["plan crane animate"] = [
        "plan",
        "{examples}/ex3_17_crane.toml",
        "--out",
        "{out}",
        "--animate",
        *_sets(SMALL["ex3_17_crane"]),
    ]
    out["plan pendulum"] = ["plan", "{examples}/ex5_2_pendulum.toml", "--out", "{out}"]
    out["simulate pendulum"] = ["simulate", "{examples}/ex5_2_pendulum.toml", "--out", "{out}", "--set", "time.end=0.5"]
    out["simulate rope"] = ["simulate", "{examples}/ex4_24_string_line.toml", "--out", "{out}"]
    out["examples"] = ["examples"]
    out["examples copy"] = ["examples", "--copy", "{out}"]
    out["diagnose"] = ["diagnose", "--elements", "3"]
    out["diagnose crane"] = ["diagnose", "--crane"]
    out["diagnose carriage"] = ["diagnose", "--carriage", "0.5"]
    out["diagnose json"] = ["diagnose", "--elements", "2", "--json", "{out}/d.json"]
    out["baseline bar"] = ["baseline", "{examples}/ex4_23_bar.toml", *_sets(["rope.elements=4", "time.elements=16"])]
    out["unknown key"] = ["plan", "{examples}/ex4_24_string_line.toml", "--out", "{out}", "--set", "rope.EAA=1"]
    out["bad value"] = ["plan", "{examples}/ex4_24_string_line.toml", "--out", "{out}", "--set", "rope.EA=-1"]
    out["missing scene"] = ["plan", "{tmp}/nothing.toml", "--out", "{out}"]
    out["bad option"] = ["plan", "{examples}/ex4_24_string_line.toml", "--workers", "0"]
    out["out is a file"] = ["plan", "{examples}/ex4_24_string_line.toml", "--out", "{tmp}/file.txt"]
    out["slack rope"] = [
        "plan",
        "{examples}/ex4_24_string_line.toml",
        "--out",
        "{out}",
        *_sets(SMALL["ex4_24_string_line"] + ["gravity=[0, 0]"]),
    ]
    out["tolerance missed"] = [
        "plan",
        "{examples}/ex4_25_string_mass.toml",
        "--out",
        "{out}",
        "--verify",
        *_sets(SMALL["ex4_25_string_mass"] + ["verify.tolerance=1e-9"]),
    ]
    out["membrane animate"] = [
        "plan",
        "{examples}/ex4_31_membrane.toml",
        "--out",
        "{out}",
        "--animate",
        *_sets(SMALL["ex4_31_membrane"]),
    ]
    return out


def run(name, argv):
    """Run one case in this process; its record (exit code, files, result keys) and its actuation."""
    from ffcontrol.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "file.txt").write_text("not a folder\n")
        out = tmp / "out"
        args = [
            a.replace("{examples}", str(EXAMPLES)).replace("{out}", str(out)).replace("{tmp}", str(tmp)) for a in argv
        ]
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            try:
                code = main(args)
            except SystemExit as exc:  # the argument parser's refusals
                code = exc.code
        files = sorted(str(p.relative_to(out)) for p in out.rglob("*")) if out.is_dir() else []
        record = {"argv": argv, "exit": code, "files": files}
        u = None
        if (out / "result.npz").exists():
            with np.load(out / "result.npz") as r:
                record["result_keys"] = sorted(r.files)
                u = np.asarray(r["u"], float) if "u" in r.files else None
                if "u_names" in r.files:
                    record["u_names"] = [str(n) for n in r["u_names"]]
        return record, u


def record():
    DATA.mkdir(exist_ok=True)
    records, arrays = {}, {}
    for name, argv in cases().items():
        rec, u = run(name, argv)
        records[name] = rec
        if u is not None:
            arrays[name] = u
        print(f"{name}: exit {rec['exit']}, {len(rec['files'])} files", file=sys.stderr)
    (DATA / "behaviour.json").write_text(json.dumps(records, indent=1, sort_keys=True) + "\n")
    np.savez_compressed(DATA / "behaviour.npz", **arrays)


if __name__ == "__main__":
    record()
