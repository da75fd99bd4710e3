"""``ffcontrol bench``: every measured table of ``docs/performance.md``.

The bench is a list of *sections* (:data:`SECTIONS`), each one table or a few
with their captions, all measured by this run:

* **machine**: the computer, the library versions and this run's options.
* **targets**: median wall time and peak memory of the target cases, each run
  a fresh Python process, so its peak memory (``VmHWM``) belongs to one run.
  A target is reported as met or missed; a missed target is a measurement, not
  an error, and the exit code stays 0.
* **work-precision**, **scaling**: every method on refined meshes (fresh
  processes): wall time, Newton iterations, unknowns, peak memory, and the
  error against the analytic bar (2.22) or a fine-mesh reference.
* **forward**: for each plan of Ex. 4.24/4.26/4.29, the cheapest Exudyn
  forward simulation whose own error does not exceed the plan's tracking
  error, and the ratio of the two run times.
* **stability**, **membrane**, **discrete**, **march** (one linear solve of a
  Newton step: block march against a sparse LU), **accuracy** (convergence of
  the bar), **courant** (the reverse Courant condition) and **values**
  (static equilibrium, travel times, unknown counts).

How the clock is read, the same for plans and forward simulations: in a
fresh process the Python packages the call needs (numpy, SciPy, CasADi, and
Exudyn, Pinocchio or python-control where used) are imported before the clock
starts, and the first call is timed; in the bench's own process (the forward
comparison, the linear solves) every call is timed warm, after one untimed
call of the same kind.

``--out`` receives ``bench.md`` (every section under its heading),
``bench.json`` (every row of every section), ``targets.csv``, ``bench.csv``,
``forward.csv`` and ``error_vs_runtime.png``; the folder is replaced as a
whole at the end.  With ``--docs FILE`` the text between the markers
``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->`` of FILE is replaced by
section NAME, and the plot is copied to ``img/`` beside FILE.
"""

from __future__ import annotations

import csv
import datetime
import importlib
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# case -> (example stem, overrides, target wall time [s], what is timed)
CASES = {
    # the default solver (recursive space stepping) against the simultaneous Newton
    "ex4_24_50x150": ("ex4_24_string_line", [], 0.2, "plan"),
    "ex4_24_50x150_simultaneous": ("ex4_24_string_line", ["solver.method='stfem'"], 1.0, "plan"),
    "ex4_26_15x149": ("ex4_26_string_helix", [], 1.0, "plan"),
    "bar_80x400": ("ex4_23_bar", ["rope.elements=80", "time.elements=400"], 0.2, "plan"),
    "bar_80x400_simultaneous": ("ex4_23_bar", ["rope.elements=80", "time.elements=400", "solver.method='stfem'"],
                                2.0, "plan"),
    "ex4_24_verify": ("ex4_24_string_line", [], 2.0, "verify"),
    "ex4_29_10x50": ("ex4_29_beam_circle", [], 0.5, "plan"),
    "ex4_29_40x200": ("ex4_29_beam_circle", ["beam.elements=40", "time.elements=200"], 5.0, "plan"),
    "ex5_3_serial": ("ex5_3_cooperative", [], 5.0, "serial"),
    "ex5_3_2workers": ("ex5_3_cooperative", [], 5.0, "process"),
    "ex5_3_optimal_2workers": ("ex5_3_cooperative_optimal", [], 5.0, "process"),
    "ex5_3_verify": ("ex5_3_cooperative", [], 5.0, "verify"),
    "ex5_arm_20x120": ("ex5_arm", [], 2.0, "plan"),
    "ex5_arm_40x480": ("ex5_arm", ["beam.elements=40", "time.elements=480"], 2.0, "plan"),
    "ex5_arm_verify": ("ex5_arm", [], 2.0, "verify"),
    # a finer mesh shows what the parallel rope solves gain once they outweigh starting the workers
    "ex5_3_40x480_serial": ("ex5_3_cooperative", ["rope.elements=40", "time.elements=480"], 10.0, "serial"),
    "ex5_3_40x480_2workers": ("ex5_3_cooperative", ["rope.elements=40", "time.elements=480"], 10.0, "process"),
    # the membrane of Ex. 4.31 at the thesis's mesh and its forward check
    "ex4_31_10x10x80": ("ex4_31_membrane", [], 30.0, "plan"),
    "ex4_31_verify": ("ex4_31_membrane", [], 30.0, "verify"),
    # the discrete examples of Ch. 3
    "ex3_17_crane": ("ex3_17_crane", [], 1.0, "plan"),
    "ex3_15_carriage": ("ex3_15_carriage", [], 2.0, "plan"),
}
MEMORY_TARGET_MB = 1024
MEMORY_TARGETS_MB = {"ex4_31_10x10x80": 4096, "ex4_31_verify": 4096}
# a quick run (a first look, and the tests) times one case of each kind of call: a plan, a forward
# check, a beam, a discrete example; each costs a fresh process
QUICK_TARGETS = ("ex4_24_50x150", "ex4_24_verify", "ex4_29_10x50", "ex3_17_crane")
QUICK_SKIP = tuple(c for c in CASES if c not in QUICK_TARGETS)

# study case -> example, mesh levels (n_s, n_t), reference mesh, methods, error kind
STUDY = {
    "bar": dict(stem="ex4_23_bar", levels=[(5, 20), (10, 40), (20, 80), (40, 160), (80, 320)],
                reference=None, methods=("recursive", "march", "direct", "moc"), error="analytic (2.22)"),
    "ex4_24": dict(stem="ex4_24_string_line", levels=[(12, 36), (25, 75), (50, 150)], reference=(150, 450),
                   methods=("recursive", "march", "direct", "moc"), error="fine-mesh reference"),
    "ex4_26": dict(stem="ex4_26_string_helix", levels=[(8, 75), (15, 149), (30, 298)], reference=(60, 596),
                   methods=("recursive", "march", "direct"), error="fine-mesh reference"),
    "ex4_29": dict(stem="ex4_29_beam_circle", levels=[(5, 25), (10, 50), (20, 100), (40, 200)],
                   reference=(80, 400), methods=("recursive", "march", "direct"), error="fine-mesh reference"),
}
# a small version of every section that exercises every step (for tests and a first look)
QUICK_STUDY = {
    "bar": dict(STUDY["bar"], levels=[(5, 20), (10, 40)]),
    "ex4_24": dict(STUDY["ex4_24"], levels=[(12, 36), (25, 75)], reference=(50, 150)),
}
# run time against nodes on larger meshes (16x and more the nodes), without the accuracy study
SCALING = {"bar": dict(stem="ex4_23_bar", levels=[(40, 160), (80, 320), (160, 640), (320, 1280)],
                       methods=("recursive", "march", "moc")),
           "ex4_24": dict(stem="ex4_24_string_line", levels=[(25, 75), (50, 150), (100, 300), (200, 600)],
                          methods=("recursive", "march", "moc"))}
QUICK_SCALING = {"bar": dict(SCALING["bar"], levels=[(10, 40), (20, 80)], methods=("recursive",))}
DIRECT_MAX_UNKNOWNS = 25_000     # the whole-matrix LU fills badly; beyond this it only costs time
BASELINE_MAX_ELEMENTS = 20       # the optimal control takes minutes beyond 20 x 80
# study method -> scene overrides and row label
METHODS = {"recursive": (["solver.method='stfem-recursive'"], "stfem-recursive"),
           "march": (["solver.method='stfem'", "solver.linear_solver='march'"], "stfem-march"),
           "direct": (["solver.method='stfem'", "solver.linear_solver='direct'"], "stfem-direct"),
           "moc": (["solver.method='moc'"], "moc"),
           # the sequential routes of docs/why_spacetime.md (bar only)
           "sequential": ([], "sequential-dae"), "ocp": ([], "optimal-control")}
BASELINES = ("sequential", "ocp")
FORWARD_FACTORS = (1, 2, 4, 8, 16)
FORWARD_REFERENCE = (8, 16)      # the accurate forward model: 8x the plan's elements, 16x its steps

# stability suite (docs/why_spacetime.md): name -> (example, overrides, noise-free reference overrides or None)
_S = ["rope.elements=10", "time.elements=100", "trajectory.profile='composite_step'"]
STABILITY = {
    "stiff EA/rhoA = 1e4": ("ex4_25_string_mass", _S + ["rope.EA=1e4"], None),
    "stiff EA/rhoA = 1e6": ("ex4_25_string_mass", _S + ["rope.EA=1e6"], None),
    "heavy end mass M/(rhoA L) = 1e3": ("ex4_25_string_mass", _S + ["rope.end.mass=1000.0"], None),
    "fast: tf - t0 = 1.06 travel times": ("ex4_25_string_mass", _S + ["trajectory.tf=1.5"], None),
    "long: 100 travel times": ("ex4_25_string_mass", ["rope.elements=10", "time.end=48", "time.elements=1800",
                                                      "trajectory.profile='composite_step'"], None),
    "noise 0.01": ("ex4_25_string_mass", _S + ["trajectory.noise.amplitude=0.01"], _S),
    "noise 0.05": ("ex4_25_string_mass", _S + ["trajectory.noise.amplitude=0.05"], _S),
    "noisy helix of Rem. 4.28 (Ex. 4.28 scene)": ("ex4_28_helix_noise", [], ["trajectory.noise.amplitude=0.0"]),
    "stiff free end EA/rhoA = 1e5": ("ex4_24_string_line", ["rope.EA=1e5", "rope.elements=10",
                                                             "time.elements=60"], None),
}

# the membrane's self-convergence: (n, n_t) meshes of n x n elements, space and time refined together
MEMBRANE_LEVELS = [(2, 20), (4, 40), (8, 80)]
QUICK_MEMBRANE_LEVELS = [(2, 20), (4, 40)]
MEMBRANE_TARGET = "ex4_31_10x10x80"     # the thesis's mesh: the target case is the study's finest row
DISCRETE_STEPS = (200, 400, 800)
QUICK_DISCRETE_STEPS = (100, 200)
ROUTES = {"minimal_extension": "BDF2 on the minimal extension", "index5": "BDF2 on the original DAE",
          "bdf2": "BDF2 on the DAE"}
# one linear solve of a Newton step: case -> (example, n_s, n_t)
MARCH = {"Ex. 4.24": ("ex4_24_string_line", 50, 150), "bar (Ex. 4.23)": ("ex4_23_bar", 80, 400)}
QUICK_MARCH = {"Ex. 4.24": ("ex4_24_string_line", 12, 36), "bar (Ex. 4.23)": ("ex4_23_bar", 20, 80)}
# the bar's convergence: meshes n_s x 4 n_s on [0, 4] s (c h_t / h_s = 1)
ACCURACY_LEVELS = (5, 10, 20, 40, 80)
QUICK_ACCURACY_LEVELS = (5, 10, 20)
PROFILES = {"composite step (4.105), C3": ["trajectory.profile='composite_step'"],
            "smooth step (4.101), C1": ["trajectory.profile='smooth_step'"],
            "polynomial step, smoothness 3 (C3)": ["trajectory.profile='polynomial'", "trajectory.smoothness=3"]}
THESIS_BAR_MESH = (10, 50)
_COMPOSITE = ["trajectory.profile='composite_step'"]
# reverse Courant condition: (label, example, n_s, n_t, overrides)
COURANT = [("bar, composite step", "ex4_23_bar", 40, 320, _COMPOSITE),
           ("bar, composite step", "ex4_23_bar", 10, 100, _COMPOSITE),
           ("bar, composite step", "ex4_23_bar", 20, 200, _COMPOSITE),
           ("Ex. 4.24", "ex4_24_string_line", 50, 150, []),
           ("Ex. 4.24", "ex4_24_string_line", 50, 300, []),
           ("Ex. 4.24", "ex4_24_string_line", 20, 240, []),
           ("Ex. 4.24", "ex4_24_string_line", 50, 450, []),
           ("Ex. 4.26", "ex4_26_string_helix", 15, 1200, [])]
QUICK_COURANT = COURANT[:3]
# static equilibrium and travel time: (label, example, elements)
EQUILIBRIA = [("Ex. 4.23 (bar)", "ex4_23_bar", 10), ("Ex. 4.24", "ex4_24_string_line", 50),
              ("Ex. 4.25", "ex4_25_string_mass", 50), ("Ex. 4.26", "ex4_26_string_helix", 15)]
# published values the measurements are compared with (Ex. 4.24-4.26 of the thesis)
THESIS_LENGTH = {"ex4_24_string_line": 9.985, "ex4_25_string_mass": 3.258, "ex4_26_string_helix": 3.258}
# unknown counts the thesis gives: (label, example, n_s, n_t, thesis count, the thesis's convention)
UNKNOWN_COUNTS = [("Ex. 4.23 (bar)", "ex4_23_bar", 5, 15, 195, "velocities kept"),
                  ("Ex. 4.23 (bar)", "ex4_23_bar", 10, 50, 1150, "velocities kept"),
                  ("Ex. 4.24", "ex4_24_string_line", 50, 150, 15600, "velocities eliminated")]

#: section name -> heading in ``bench.md`` (and the marker ``<!-- bench:NAME -->`` of ``--docs``)
SECTIONS = {
    "machine": "Machine and run",
    "targets": "Targets",
    "work-precision": "Work-precision: error against run time",
    "scaling": "Growth of run time and memory with the mesh",
    "stability": "Stability suite",
    "forward": "Inverse plan against forward simulation",
    "membrane": "The membrane of Ex. 4.31",
    "discrete": "The discrete examples of Ch. 3",
    "march": "Why it is fast: the space march",
    "accuracy": "Accuracy: convergence of the actuation for the linear bar (Ex. 4.23)",
    "courant": "The reverse Courant condition",
    "values": "Other measured values",
}
TARGET_SECTIONS = ("machine", "targets")     # what --targets-only produces
PLOT = "error_vs_runtime.png"


# ----------------------------------------------------------------------------- measuring in a fresh process

def _rss_mb():
    """Peak resident memory of this process [MB].

    ``VmHWM`` belongs to the current program image; ``ru_maxrss`` survives
    ``exec`` on Linux and would report the parent's peak for a worker.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _load(stem, overrides):
    from ffcontrol.scene import examples_dir
    from ffcontrol.scene import load_scene
    return load_scene(examples_dir() / f"{stem}.toml", overrides)


# the modules a plan of each kind imports when it runs (ffcontrol's own and the third-party ones)
def _preload(kind, timed, method=None):
    """Import what the timed call needs, and only that, so that no row's time is an import's."""
    names = ["ffcontrol.planner", *kind.plan_modules]
    if method == "moc":
        names.append("flexible.characteristics")
    if timed == "verify":
        names += ["ffcontrol.verify", *kind.verify_modules]
    for name in names:
        importlib.import_module(name)


def _plan_kind(scene, timed):
    """Plan a scene of any kind; returns (what the verifier takes, the row's solver fields)."""
    from ffcontrol import kinds
    kind = kinds.get(scene["scene.kind"])
    # a plan with independent solves (the transport's ropes) is timed on the executor the case names
    executor = None if timed == "plan" else "serial" if timed == "verify" else timed
    result = kind.plan(scene, workers=2, executor=executor)
    return result, kind.bench_fields(result, scene)


def _worker(spec):
    """Run one measurement in this (fresh) process and print it as JSON."""
    # a study names its method; a target case may set solver.method in its own overrides
    scene = _load(spec["stem"], spec["overrides"] + (METHODS[spec["method"]][0] if spec.get("method") else []))
    timed = spec.get("timed", "plan")
    from ffcontrol import kinds
    _preload(kinds.get(scene["scene.kind"]), timed, spec.get("method"))
    base = _rss_mb()
    if spec.get("method") in BASELINES:
        print(json.dumps({**_baseline(scene, spec["method"]), "peak_rss_mb": _rss_mb(), "base_rss_mb": base}))
        return
    t0 = time.perf_counter()
    result, out = _plan_kind(scene, timed)
    wall = time.perf_counter() - t0
    if timed == "verify":
        from ffcontrol.verify import verify
        t0 = time.perf_counter()
        v = verify(result, scene)
        wall = time.perf_counter() - t0
        out.update(solve_s=None, tracking_error_m=v.max_error,
                   tracking_relative=v.max_error / v.scale if v.scale > 0 else None,
                   forward_model=v.settings.get("model"), forward_steps=v.settings.get("steps"),
                   tracking_during_motion_m=v.settings.get("max_tracking_error_during_motion_m"))
    if spec.get("save"):
        from ffcontrol import kinds
        field = kinds.get(scene["scene.kind"]).actuation_field
        np.savez(spec["save"], t=result.t, **{field: getattr(result, field)})
    print(json.dumps({**out, "wall_s": wall, "peak_rss_mb": _rss_mb(), "base_rss_mb": base}))


def _baseline(scene, method):
    """A sequential baseline on a bar scene: wall time and the error against (2.22)."""
    from ffcontrol.baselines import run
    t0 = time.perf_counter()
    u, exact, info = run(scene, method)
    wall = time.perf_counter() - t0
    ns, nt = scene["rope.elements"], scene["time.elements"]
    # a run that went away before the end of the window has no actuation there: no finite error
    error = float("inf") if info.get("failed") else float(np.max(np.abs(u - exact)) / np.abs(exact).max())
    return {"wall_s": wall, "solve_s": wall, "unknowns": info.get("variables", 2 * ns * (nt + 1)), "iterations": 0,
            "mesh": f"{ns}x{nt}", "error": error, "blew_up_at": info.get("blew_up_at")}


def _run_worker(spec, repeat):
    """Median over ``repeat`` fresh processes of one measurement."""
    runs = []
    for _ in range(repeat):
        proc = subprocess.run([sys.executable, "-m", "ffcontrol.bench", "--worker", json.dumps(spec)],
                              capture_output=True, text=True)
        if proc.returncode:
            last = (proc.stderr.strip().splitlines() or ["no message"])[-1]
            raise RuntimeError(f"bench worker failed for {spec}: {last}")
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    med = {k: statistics.median(r[k] for r in runs) for k in ("wall_s", "peak_rss_mb", "base_rss_mb")}
    med["solve_s"] = None if runs[0]["solve_s"] is None else statistics.median(r["solve_s"] for r in runs)
    return {**runs[0], **med, "runs": repeat}


def _median_time(call, repeat):
    """Median wall time of ``repeat`` calls (after the caller's untimed warm-up) and the last result."""
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = call()
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls), out


# ----------------------------------------------------------------------------- the sections' measurements

def run_targets(repeat, quick=False, workdir=None, log=print):
    """Each target case in fresh processes, reported as met or missed.

    Parameters
    ----------
    repeat : int
        Fresh processes per case; the medians are reported.
    quick : bool
        Leave out :data:`QUICK_SKIP`.
    workdir : str or pathlib.Path, optional
        Where the membrane target saves its traction for :func:`run_membrane`.
    log : callable

    Returns
    -------
    list of dict
        One row per case; ``met`` is true when both the wall time and the peak memory are below
        their targets.
    """
    rows = []
    for case, (stem, overrides, target, timed) in CASES.items():
        if quick and case in QUICK_SKIP:
            continue
        spec = {"stem": stem, "overrides": overrides, "timed": timed}
        if workdir is not None and case == MEMBRANE_TARGET:     # the membrane study compares its traction
            spec["save"] = str(Path(workdir) / f"target_{case}.npz")
        r = _run_worker(spec, repeat)
        memory = MEMORY_TARGETS_MB.get(case, MEMORY_TARGET_MB)
        r.update(case=case, target_s=target, memory_target_mb=memory, save=spec.get("save"),
                 met=bool(r["wall_s"] < target and r["peak_rss_mb"] < memory))
        r.setdefault("tracking_error_m", None)
        r.setdefault("tracking_relative", None)
        rows.append(r)
        log(f"  {case:28s} {r['mesh']:>10s} {r['unknowns']:7d} unknowns, {r['wall_s']:.3f} s "
            f"(target < {target:g}), peak {r['peak_rss_mb']:.0f} MB (target < {memory}): "
            f"{'met' if r['met'] else 'missed'}")
    return rows


def _actuation_error(t, u, t_ref, u_ref):
    """Max error of u against a reference at u's time nodes, relative to the reference's maximum."""
    ref = np.stack([np.interp(t, t_ref, u_ref[:, c]) for c in range(u.shape[1])], axis=1)
    return float(np.max(np.abs(u - ref)) / np.max(np.abs(u_ref)))


def _forward(scene, result, n, steps):
    """Exudyn forward simulation of a plan's actuation; returns (wall time, Verification)."""
    from ffcontrol.verify import verify
    t0 = time.perf_counter()
    v = verify(result, scene, elements=n, steps=steps)
    return time.perf_counter() - t0, v


def _nodes(mesh):
    ns, nt = (int(v) for v in mesh.split("x")[-2:])
    return (ns + 1) * (nt + 1)


def scaling(rows, span=16.0):
    """Exponent of run time against space-time nodes per (case, method): a log-log least-squares fit
    over the finest levels that span at least ``span`` times the nodes (all levels if fewer)."""
    out = []
    for case, method in sorted({(r["case"], r["method"]) for r in rows}):
        sel = sorted((r for r in rows if r["case"] == case and r["method"] == method), key=lambda r: r["nodes"])
        if len(sel) < 2:
            continue
        k = len(sel) - 2
        while k > 0 and sel[-1]["nodes"] / sel[k]["nodes"] < span:
            k -= 1
        use = sel[k:]
        x = np.log([r["nodes"] for r in use])
        fit = {key: float(np.polyfit(x, np.log([r[key] for r in use]), 1)[0]) for key in ("wall_s", "solve_s")}
        out.append({"case": case, "method": method, "from": use[0]["mesh"], "to": use[-1]["mesh"],
                    "node_ratio": use[-1]["nodes"] / use[0]["nodes"], "exponent_wall": fit["wall_s"],
                    "exponent_solve": fit["solve_s"], "peak_rss_mb_finest": use[-1]["peak_rss_mb"]})
    return out


def run_scaling(repeat, config=None, log=print):
    """Run time and peak memory of each method on growing meshes (no error measurement)."""
    rows = []
    for case, cfg in (config or SCALING).items():
        for ns, nt in cfg["levels"]:
            for method in cfg["methods"]:
                r = _run_worker({"stem": cfg["stem"], "overrides": [f"rope.elements={ns}", f"time.elements={nt}"],
                                 "method": method}, repeat)
                rows.append({"case": case, "method": METHODS[method][1], "mesh": r["mesh"], "nodes": _nodes(r["mesh"]),
                             "unknowns": r["unknowns"], "wall_s": r["wall_s"], "solve_s": r["solve_s"],
                             "peak_rss_mb": r["peak_rss_mb"], "base_rss_mb": r["base_rss_mb"]})
                log(f"  scaling {case} {rows[-1]['method']} {r['mesh']}: {r['wall_s']:.3f} s, "
                    f"{r['peak_rss_mb']:.0f} MB")
    return rows


def run_stability(log=print):
    """Each case plans or is refused with a reason; noisy data report |du| / |d gamma| (Hadamard)."""
    from ffcontrol.planner import PlanError, plan
    rows = []
    for name, (stem, overrides, ref) in STABILITY.items():
        t0 = time.perf_counter()
        try:
            p = plan(_load(stem, overrides))
            row = {"case": name, "result": "plans", "newton": p.stats["newton"]["iterations"],
                   "wall_s": time.perf_counter() - t0, "finite": bool(np.all(np.isfinite(p.u))),
                   "min_stretch": p.stats["min_stretch"]["value"], "ratio": None, "reason": ""}
            if ref is not None:
                r = plan(_load(stem, ref))
                row["ratio"] = float(np.abs(p.u - r.u).max() / np.abs(p.gamma - r.gamma).max())
        except PlanError as exc:
            row = {"case": name, "result": "refused", "newton": None, "wall_s": time.perf_counter() - t0,
                   "finite": True, "min_stretch": None, "ratio": None, "reason": _short(str(exc), 110)}
        rows.append(row)
        log(f"  stability {name}: {row['result']}")
    return rows


def _matched_forward(scene, result, ns, nt, tracking, v_ref, repeat):
    """The cheapest forward chain (k x the plan's elements and steps) at least as accurate as the plan."""
    trials = []
    for m in FORWARD_FACTORS:
        wall, v = _median_time(lambda: _forward(scene, result, m * ns, m * nt)[1], repeat)
        ref_pos = np.stack([np.interp(v.t, v_ref.t, v_ref.simulated[:, c]) for c in range(v.simulated.shape[1])],
                           axis=1)
        own = float(np.max(np.linalg.norm(v.simulated - ref_pos, axis=1)))
        trials.append((m, wall, own))
        if own <= tracking:
            break
    m, wall_f, own = trials[-1]
    matched = own <= tracking
    # forward time at exactly the plan's error, interpolated log-log between the last trial above and
    # the first below it
    wall_i = wall_f
    if matched and len(trials) > 1:
        (_, w0, e0), (_, w1, e1) = trials[-2], trials[-1]
        a = np.log(tracking / e0) / np.log(e1 / e0)
        wall_i = float(np.exp(np.log(w0) + a * (np.log(w1) - np.log(w0))))
    return m, wall_f, own, matched, wall_i


def run_study(repeat, workdir, study=None, log=print, baselines=True):
    """Work-precision sweep (fresh processes) and the inverse-against-forward comparison (warm, in process).

    Parameters
    ----------
    repeat : int
        Fresh processes per row, and timed calls per plan and forward simulation.
    workdir : str or pathlib.Path
        Where the workers save their actuations.
    study : dict, optional
        :data:`STUDY` (default) or :data:`QUICK_STUDY`.
    log : callable
    baselines : bool
        The sequential routes (semi-discrete DAE, optimal control) join the bar on its levels up to
        :data:`BASELINE_MAX_ELEMENTS` elements.

    Returns
    -------
    rows, forward_rows : list of dict
    """
    from ffcontrol.planner import plan
    rows, forward_rows = [], []
    study = dict(study or STUDY)
    if baselines:
        study["bar"] = dict(study["bar"], methods=study["bar"]["methods"] + BASELINES)
    for case, cfg in study.items():
        kind = "beam" if "beam" in cfg["stem"] else "rope"
        ref, error_kind = None, cfg["error"]
        if cfg["reference"] is not None:
            ns, nt = cfg["reference"]
            log(f"  {case}: reference {ns}x{nt}")
            ref_result = plan(_load(cfg["stem"], [f"{kind}.elements={ns}", f"time.elements={nt}"]))
            ref = (ref_result.t, ref_result.u)
            error_kind = f"{cfg['error']} {ns}x{nt}"
        for ns, nt in cfg["levels"]:
            overrides = [f"{kind}.elements={ns}", f"time.elements={nt}"]
            scene = _load(cfg["stem"], overrides)
            for method in cfg["methods"]:
                unknowns = (ns + 1) * 2 * nt * scene.dim + nt * scene.dim
                if method == "direct" and unknowns > DIRECT_MAX_UNKNOWNS:
                    continue
                if method in BASELINES and ns > BASELINE_MAX_ELEMENTS:
                    continue
                save = str(Path(workdir) / f"{case}_{ns}x{nt}.npz")
                r = _run_worker({"stem": cfg["stem"], "overrides": overrides, "method": method, "save": save},
                                repeat)
                row = {"case": case, "method": METHODS[method][1], "mesh": r["mesh"], "unknowns": r["unknowns"],
                       "newton_iterations": r["iterations"], "wall_s": r["wall_s"], "solve_s": r["solve_s"],
                       "nodes": _nodes(r["mesh"]), "peak_rss_mb": r["peak_rss_mb"],
                       "error_kind": error_kind, "error": r.get("error"), "tracking_error_m": None}
                if ref is not None:
                    with np.load(save) as z:
                        row["error"] = _actuation_error(z["t"], z["u"], *ref)
                if ref is not None and method == "recursive":
                    # plan and forward simulations, both warm in this process: the first call of each is
                    # untimed (the plan's warm-up is the result; the forward's is the accurate reference)
                    scene_r = _load(cfg["stem"], overrides + METHODS["recursive"][0])
                    result = plan(scene_r)
                    plan_wall, _ = _median_time(lambda: plan(scene_r), repeat)
                    nf, sf = FORWARD_REFERENCE[0] * ns, FORWARD_REFERENCE[1] * nt
                    _, v_ref = _forward(scene_r, result, nf, sf)
                    row["tracking_error_m"] = v_ref.max_error
                    m, wall_f, own, matched, wall_i = _matched_forward(scene_r, result, ns, nt, v_ref.max_error,
                                                                       v_ref, repeat)
                    forward_rows.append({"case": case, "plan_mesh": r["mesh"], "plan_wall_s": plan_wall,
                                         "tracking_error_m": v_ref.max_error, "forward_elements": m * ns,
                                         "forward_steps": m * nt, "forward_error_m": own,
                                         "forward_wall_s": wall_f, "ratio": plan_wall / wall_f,
                                         "forward_wall_interpolated_s": wall_i,
                                         "ratio_interpolated": plan_wall / wall_i, "matched": matched})
                rows.append(row)
                log(f"  {case} {row['method']} {row['mesh']}: {row['wall_s']:.3f} s, error {row['error']:.3e}")
    return rows, forward_rows


def run_membrane(repeat, levels, targets, workdir, log=print):
    """The membrane planned on refined meshes (fresh processes), with the thesis's mesh from the targets.

    Returns (rows, forward): the plans, and the forward check of the finest plan.
    """
    by_case = {r["case"]: r for r in targets}
    rows = []
    for n, nt in levels:
        save = str(Path(workdir) / f"membrane_{n}x{n}x{nt}.npz")
        r = _run_worker({"stem": "ex4_31_membrane", "overrides": [f"membrane.elements=[{n}, {n}]",
                                                                   f"time.elements={nt}", "checks.mesh=false"],
                         "timed": "plan", "save": save}, repeat)
        rows.append({**r, "save": save, "source": "refinement"})
        log(f"  membrane {r['mesh']}: {r['wall_s']:.3f} s")
    if MEMBRANE_TARGET in by_case:
        rows.append({**by_case[MEMBRANE_TARGET], "source": f"target {MEMBRANE_TARGET}"})
    previous = None
    for row in rows:
        with np.load(row["save"]) as z:
            t, F = z["t"], z["traction"]
        n, nt = int(row["mesh"].split("x")[0]), int(row["mesh"].split("x")[-1])
        row["traction_change_N_per_m"] = row["edge_deviation_order"] = None
        if previous is not None:
            t0, F0, n0, nt0, dev0 = previous
            # the change of the traction at the coarser mesh's time nodes
            Fi = np.stack([np.interp(t0, t, F[:, k, c]) for k in range(F.shape[1]) for c in range(F.shape[2])], axis=1)
            row["traction_change_N_per_m"] = float(np.abs(Fi - F0.reshape(len(t0), -1)).max())
            if n * nt0 == nt * n0:     # an order only where space and time were refined together
                row["edge_deviation_order"] = float(np.log(dev0 / row["edge_deviation_m"]) / np.log(n / n0))
        previous = (t, F, n, nt, row["edge_deviation_m"])
    if "ex4_31_verify" in by_case:
        forward = dict(by_case["ex4_31_verify"], source="target ex4_31_verify")
    else:
        n, nt = levels[-1]
        forward = _run_worker({"stem": "ex4_31_membrane", "overrides": [f"membrane.elements=[{n}, {n}]",
                                                                         f"time.elements={nt}", "checks.mesh=false"],
                               "timed": "verify"}, repeat)
        forward["source"] = "finest refinement"
    return rows, forward


def run_discrete(steps, log=print):
    """The crane's and the carriage's exact inverses against the sequential BDF2 routes, and forward checks."""
    from ffcontrol.discrete import plan_discrete
    from ffcontrol.verify import verify
    routes, forward = [], []
    for label, stem in (("crane (Ex. 3.17)", "ex3_17_crane"), ("carriage (Ex. 3.15)", "ex3_15_carriage")):
        for n in steps:
            scene = _load(stem, [f"time.elements={n}"])
            r = plan_discrete(scene)
            v = verify(r, scene)
            forward.append({"example": label, "steps": n, "model": v.settings["model"],
                            "integrator": v.settings["integrator"], "tracking_error_m": v.max_error})
            for route, info in r.stats["sequential"].items():
                routes.append({"example": label, "route": ROUTES.get(route, route), "index": info.get("index"),
                               "steps": n,
                               "error": (info["max_relative_difference"][0] if "failed" not in info else None),
                               "step_condition": info.get("step_condition"), "failed": info.get("failed")})
            log(f"  discrete {stem} {n} steps: forward check {v.max_error:.2e} m")
    for rows, key, group in ((routes, "error", ("example", "route")), (forward, "tracking_error_m", ("example",))):
        _orders(rows, key, group, "steps")
    return routes, forward


def _orders(rows, key, group, by):
    """Add ``<key>_order``: log(e_prev / e) / log(by / by_prev) within each group of rows."""
    last = {}
    for r in rows:
        g = tuple(r[k] for k in group)
        r[f"{key}_order"] = None
        if g in last and r[key] and last[g][0]:
            e0, b0 = last[g]
            r[f"{key}_order"] = float(np.log(e0 / r[key]) / np.log(r[by] / b0))
        last[g] = (r[key], r[by])


def _first_newton_matrix(stem, ns, nt):
    """The Jacobian and residual of the first Newton step of the simultaneous solve, as the planner builds them."""
    from ffcontrol.planner import prepare
    from flexible.spacetime import SpaceTimeSystem
    scene = _load(stem, [f"rope.elements={ns}", f"time.elements={nt}", "solver.method='stfem'"])
    prep = prepare(scene)
    system = SpaceTimeSystem(prep["model"], prep["mesh"], prep["X0"], np.zeros_like(prep["X0"]), prep["f0"],
                             prep["servo"].position, time_quadrature=scene["solver.time_quadrature"],
                             servo_components=prep["servo_components"],
                             actuated_components=prep["actuated_components"])
    pose, rate, _ = prep["servo"].evaluate(prep["mesh"].t)
    J, R = system.jacobian(system.initial_guess(pose, rate))
    return system, J, R


def run_march(repeat, cases, log=print):
    """One linear solve of a Newton step: the block march against a sparse LU of the whole Jacobian."""
    from flexible.spacetime import BlockForwardSubstitution, DirectSolver
    rows = []
    for label, (stem, ns, nt) in cases.items():
        system, J, R = _first_newton_matrix(stem, ns, nt)
        march = BlockForwardSubstitution(system.block_ranges())
        t0 = time.perf_counter()
        march.factor(J).solve(-R)          # the first step builds the block orderings, later steps reuse them
        first = time.perf_counter() - t0
        t_march, x_march = _median_time(lambda: march.factor(J).solve(-R), repeat)
        direct = DirectSolver()
        t_lu, x_lu = _median_time(lambda: direct.factor(J).solve(-R), repeat)
        rows.append({"case": label, "mesh": f"{ns}x{nt}", "unknowns": system.size, "jacobian_nonzeros": int(J.nnz),
                     "march_s": t_march, "march_first_s": first, "lu_s": t_lu, "lu_factor_nonzeros": direct.factor_nnz,
                     "difference": float(np.abs(x_march - x_lu).max() / np.abs(x_lu).max())})
        log(f"  march {label} {ns}x{nt}: {t_march:.4f} s against LU {t_lu:.3f} s")
    return rows


def run_accuracy(levels, log=print):
    """The bar's actuation against (2.22) for three trajectories, meshes n_s x 4 n_s, and the thesis's mesh."""
    from ffcontrol.planner import plan
    rows = []
    groups = [(name, overrides, [(ns, 4 * ns) for ns in levels]) for name, overrides in PROFILES.items()]
    groups.append(("smooth step (4.101), C1, the thesis's mesh", PROFILES["smooth step (4.101), C1"],
                   [THESIS_BAR_MESH]))
    for name, overrides, meshes in groups:
        for ns, nt in meshes:
            p = plan(_load("ex4_23_bar", overrides + [f"rope.elements={ns}", f"time.elements={nt}"]))
            scale = np.abs(p.u_analytic).max()
            rows.append({"trajectory": name, "mesh": f"{ns}x{nt}", "n_s": ns, "unknowns": p.stats["unknowns"],
                         "newton_iterations": p.stats["newton"]["iterations"],
                         "max_error": float(np.abs(p.u - p.u_analytic).max() / scale),
                         "rms_error": float(np.sqrt(np.mean((p.u - p.u_analytic) ** 2)) / scale)})
        log(f"  accuracy {name}: {len(meshes)} meshes")
    _orders(rows, "max_error", ("trajectory",), "n_s")
    _orders(rows, "rms_error", ("trajectory",), "n_s")
    return rows


def run_courant(cases, log=print):
    """Meshes too fine in time: the estimate, the planner's check, and what the solve gives without the check."""
    from ffcontrol.planner import MAX_AMPLIFICATION, PlanError, plan, prepare
    rows, references = [], {}
    for label, stem, ns, nt, extra in cases:
        # the simultaneous Newton solves the discrete problem as posed (the recursive one may stall first)
        overrides = extra + [f"rope.elements={ns}", f"time.elements={nt}", "solver.method='stfem'"]
        prep = prepare(_load(stem, overrides + ["checks.mesh=false"]))
        mesh = prep["mesh"]
        courant = prep["wave_speeds"][:, 0] * mesh.h_t / mesh.h_s
        row = {"case": label, "mesh": f"{ns}x{nt}", "min_courant": float(courant.min()),
               "below_half": int(np.sum(courant < 0.5)), "elements": int(len(courant)),
               "amplification": prep["amplification"], "limit": MAX_AMPLIFICATION}
        try:
            p = plan(_load(stem, overrides))
            row["check"] = "passes"
        except PlanError as exc:
            row["check"] = "refused" if "too fine in time" in str(exc) else f"fails: {_short(str(exc), 80)}"
            p = None
        if p is None and row["check"] == "refused":
            try:
                p = plan(_load(stem, overrides + ["checks.mesh=false"]))
            except PlanError as exc:
                row["result"] = f"fails: {_short(str(exc), 90)}"
        if p is not None:
            peak = float(np.abs(p.u).max())
            row["peak_force_N"] = peak
            if p.u_analytic is not None:
                row["error"] = float(np.abs(p.u - p.u_analytic).max() / np.abs(p.u_analytic).max())
                row["result"] = f"max error {row['error']:.2e} against (2.22)"
            else:
                if stem not in references:
                    scene = _load(stem, extra)
                    references[stem] = (f"{scene['rope.elements']}x{scene['time.elements']}", plan(scene))
                mesh_ref, ref = references[stem]
                u = np.stack([np.interp(ref.t, p.t, p.u[:, c]) for c in range(p.u.shape[1])], axis=1)
                row["difference_N"] = float(np.abs(u - ref.u).max())
                row["result"] = (f"peak force {peak:.4g} N; off the example's mesh ({mesh_ref}, peak "
                                 f"{np.abs(ref.u).max():.4g} N) by at most {row['difference_N']:.2g} N at its "
                                 "time nodes")
        row.setdefault("result", row["check"])
        rows.append(row)
        log(f"  courant {label} {ns}x{nt}: amplification {row['amplification']:.2g}, {row['check']}")
    return rows


def _continuum_length(model):
    """Length of the hanging string in equilibrium, int_0^L v(N(s)) ds, by Gauss-Legendre quadrature."""
    x, w = np.polynomial.legendre.leggauss(64)
    s = 0.5 * model.length * (x + 1)
    g = float(np.linalg.norm(model.gravity))
    tension = g * (model.rhoA * (model.length - s) + model.end.mass)
    return float(0.5 * model.length * np.sum(w * model.stretch_for_tension(tension)))


def run_values(log=print):
    """Static equilibrium lengths and wave travel times of the string examples, and the unknown counts."""
    from ffcontrol.planner import plan, prepare
    equilibria = []
    for label, stem, n in EQUILIBRIA:
        prep = prepare(_load(stem, [f"rope.elements={n}"]))
        fine = prepare(_load(stem, [f"rope.elements={16 * n}"]))
        equilibria.append({"example": label, "elements": n, "length_m": prep["length0"],
                           "continuum_length_m": _continuum_length(prep["model"]),
                           "thesis_length_m": THESIS_LENGTH.get(stem), "travel_time_s": prep["travel_time"],
                           "travel_time_fine_s": fine["travel_time"]})
    counts = []
    for label, stem, ns, nt, thesis, convention in UNKNOWN_COUNTS:
        p = plan(_load(stem, [f"rope.elements={ns}", f"time.elements={nt}"]))
        counts.append({"example": label, "mesh": f"{ns}x{nt}", "unknowns": p.stats["unknowns"],
                       "thesis": thesis, "convention": convention})
    log("  static equilibria, travel times and unknown counts")
    return equilibria, counts


def machine(args, run_s=None):
    """Where and how this run was measured."""
    from importlib.metadata import PackageNotFoundError, version
    cpu = platform.processor() or platform.machine()
    try:
        names = [ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                 if ln.startswith("model name")]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    memory = None
    try:
        for ln in Path("/proc/meminfo").read_text().splitlines():
            if ln.startswith("MemTotal:"):
                memory = int(ln.split()[1]) / 1024 ** 2
    except OSError:
        pass
    versions = []
    for name, dist in (("numpy", "numpy"), ("SciPy", "scipy"), ("CasADi", "casadi"), ("Exudyn", "exudyn"),
                       ("Pinocchio", "pin"), ("python-control", "control")):
        try:
            versions.append(f"{name} {version(dist)}")
        except PackageNotFoundError:
            pass
    options = [f"--repeat {args.repeat}", f"--methods {args.methods}"]
    options += [o for o, on in (("--quick", args.quick), ("--targets-only", args.targets_only)) if on]
    return {"cpu": f"{os.cpu_count()} x {cpu}", "memory_gb": memory,
            "load_average_1min_at_start": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
            "python": platform.python_version(), "libraries": ", ".join(versions),
            "command": "ffcontrol bench " + " ".join(options), "date": datetime.date.today().isoformat(),
            "run_s": run_s}


# ----------------------------------------------------------------------------- markdown

def _fmt(v, spec):
    return "—" if v is None else format(v, spec)


def _short(text, n):
    """``text`` cut at a word boundary to at most ``n`` characters (marked by an ellipsis)."""
    text = " ".join(text.split())
    return text if len(text) <= n else text[:n].rsplit(" ", 1)[0] + " …"


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    # a cell holding "|" (a message, a norm) would split its column
    out += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return out


def md_machine(m):
    load = m["load_average_1min_at_start"]
    rows = [("CPU", m["cpu"]), ("memory", _fmt(m["memory_gb"], ".1f") + " GB"), ("Python", m["python"]),
            ("libraries", m["libraries"]), ("command", f"`{m['command']}`"), ("date", m["date"]),
            ("load average (1 min) at the start", _fmt(load, ".2f")),
            ("run time of the whole bench", _fmt(None if m["run_s"] is None else m["run_s"] / 60, ".1f") + " min")]
    return _table(["", ""], rows)


def md_targets(targets, repeat):
    met = sum(r["met"] for r in targets)
    out = [f"Median of {repeat} runs, each a fresh process whose first call is timed, after the imports of "
           "the Python packages it needs. *wall* is `plan()` (static equilibrium, checks, assembly and Newton), "
           "`plan_transport()` for Ex. 5.3 (*Newton*: the rope solves), `plan_arm()` for the arm (the whole "
           "cascade; *Newton*: the beam's), the planners of the membrane and of the discrete examples, or, for "
           "the `_verify` cases, `verify()` at the scene's default settings after an untimed plan in the same "
           "process. *peak RSS* is the whole process (`VmHWM`); *RSS after imports* is the process before the "
           f"timed call. {met} of {len(targets)} targets met.", ""]
    out += _table(["case", "mesh", "unknowns", "Newton its", "wall [s]", "Newton [s]", "peak RSS [MB]",
                   "RSS after imports [MB]", "tracking error [m]", "target [s]", "memory target [MB]", "met"],
                  [(r["case"], r["mesh"], r["unknowns"], r["iterations"], f"{r['wall_s']:.3f}",
                    _fmt(r["solve_s"], ".3f"), f"{r['peak_rss_mb']:.0f}", f"{r['base_rss_mb']:.0f}",
                    _fmt(r["tracking_error_m"], ".2e"), f"< {r['target_s']:g}", f"< {r['memory_target_mb']}",
                    "met" if r["met"] else "missed") for r in targets])
    return out


def md_study(rows, repeat, image, baselines):
    methods = "the sequential baselines join the bar" if baselines else "without the sequential baselines"
    out = [f"![error against run time]({image})", "",
           f"Median of {repeat} fresh processes per row ({methods}, up to {BASELINE_MAX_ELEMENTS} elements). "
           "*error*: relative max error of the applied actuation at the time nodes; *tracking error*: max "
           f"|x(L,t) - gamma(t)| of an Exudyn simulation with {FORWARD_REFERENCE[0]}x the plan's elements and "
           f"{FORWARD_REFERENCE[1]}x its steps. *stfem-direct* runs up to {DIRECT_MAX_UNKNOWNS} unknowns.", ""]
    out += _table(["case", "method", "mesh", "unknowns", "Newton its", "wall [s]", "peak RSS [MB]", "error",
                   "error against", "tracking error [m]"],
                  [(r["case"], r["method"], r["mesh"], r["unknowns"], r["newton_iterations"], f"{r['wall_s']:.3f}",
                    f"{r['peak_rss_mb']:.0f}", _fmt(r["error"], ".2e"), r["error_kind"],
                    _fmt(r["tracking_error_m"], ".2e")) for r in rows])
    return out


def md_scaling(fit_rows, scaling_rows, repeat):
    out = ["Log-log fit of run time against space-time nodes over the finest levels spanning at least 16x "
           "the nodes (*solve*: the Newton loop or the slab march alone):", ""]
    out += _table(["case", "method", "meshes", "node ratio", "exponent, wall", "exponent, solve",
                   "peak RSS finest [MB]"],
                  [(r["case"], r["method"], f"{r['from']} .. {r['to']}", f"{r['node_ratio']:.1f}",
                    f"{r['exponent_wall']:.2f}", f"{r['exponent_solve']:.2f}", f"{r['peak_rss_mb_finest']:.0f}")
                   for r in fit_rows])
    if scaling_rows:
        out += ["", f"The rows of the fit (median of {repeat} fresh processes; *of it the plan*: peak RSS minus "
                "the RSS after imports):", ""]
        out += _table(["case", "method", "mesh", "unknowns", "wall [s]", "solve [s]", "peak RSS [MB]",
                       "of it the plan [MB]"],
                      [(r["case"], r["method"], r["mesh"], r["unknowns"], f"{r['wall_s']:.3f}", f"{r['solve_s']:.3f}",
                        f"{r['peak_rss_mb']:.0f}", f"{r['peak_rss_mb'] - r['base_rss_mb']:.0f}")
                       for r in scaling_rows])
    return out


def md_stability(rows):
    out = ["Each case plans or is refused with a reason, in the bench's process; *ratio* is the change of the "
           "actuation per change of the path for noisy data, N/m (Hadamard stability at this mesh):", ""]
    out += _table(["case", "result", "Newton its per slab", "wall [s]", "least stretch", "ratio", "reason"],
                  [(r["case"], r["result"], _fmt(r["newton"], "d"), f"{r['wall_s']:.3f}",
                    _fmt(r["min_stretch"], ".5g"), _fmt(r["ratio"], ".3g"), r["reason"]) for r in rows])
    return out


def md_forward(rows, repeat):
    out = ["For each plan (the recursive solver), its tracking error is measured with an accurate forward "
           f"model ({FORWARD_REFERENCE[0]}x its elements, {FORWARD_REFERENCE[1]}x its steps); then Exudyn chains "
           f"with k = {', '.join(map(str, FORWARD_FACTORS))} times the plan's elements and steps, driven by the "
           "same actuation, are timed until one is at least as accurate. The plan and the forward "
           f"simulations are both timed warm in the bench's process, median of {repeat} calls after an "
           "untimed first one (so these plan times differ from the fresh-process times above). The "
           "interpolated columns estimate the forward cost at exactly the plan's error (log-log between the "
           "last two chains).", ""]
    out += _table(["case", "plan mesh", "plan wall [s]", "plan tracking error [m]", "forward elements x steps",
                   "forward error [m]", "forward wall [s]", "ratio plan / forward",
                   "forward wall at the plan's error, interpolated [s]", "ratio, interpolated"],
                  [(r["case"], r["plan_mesh"], f"{r['plan_wall_s']:.3f}", f"{r['tracking_error_m']:.2e}",
                    f"{r['forward_elements']} x {r['forward_steps']}",
                    f"{r['forward_error_m']:.2e}" + ("" if r["matched"] else " (not matched)"),
                    f"{r['forward_wall_s']:.3f}", f"{r['ratio']:.2f}", f"{r['forward_wall_interpolated_s']:.3f}",
                    f"{r['ratio_interpolated']:.2f}") for r in rows])
    return out


def md_membrane(rows, forward, repeat):
    out = [f"Plans of `ex4_31_membrane` on n x n x n_t meshes (fresh processes, median of {repeat}; the "
           "refinements without the mesh check; the thesis's mesh is the target case). *LU "
           "factorisations*: the chord Newton keeps one sparse LU while convergence is fast enough; "
           "*traction change*: largest change of the traction from the previous row, at that row's time "
           "nodes; *edge deviation*: largest distance of the prescribed edge from its target (the edge's "
           "shape is prescribed only in two moments); *order*: its rate against n where space and time are "
           "refined together.", ""]
    out += _table(["mesh", "unknowns", "Newton its", "LU factorisations", "Jacobian nonzeros", "wall [s]",
                   "Newton [s]", "peak RSS [MB]", "peak traction [N/m]", "max Green strain",
                   "traction change [N/m]", "edge deviation [m]", "order"],
                  [(r["mesh"], r["unknowns"], r["iterations"], r["factorisations"], r["jacobian_nonzeros"],
                    f"{r['wall_s']:.3f}", _fmt(r["solve_s"], ".3f"), f"{r['peak_rss_mb']:.0f}",
                    f"{r['peak_traction_N_per_m']:.3g}", f"{r['max_green_strain']:.3g}",
                    _fmt(r["traction_change_N_per_m"], ".3g"), f"{r['edge_deviation_m']:.2e}",
                    _fmt(r["edge_deviation_order"], ".2f")) for r in rows])
    out += ["", f"Forward check of the {forward['mesh']} plan ({forward['source']}; `verify()` timed as in the "
            "targets):", ""]
    out += _table(["plan mesh", "forward model", "steps", "max edge tracking error [m]", "during the motion [m]",
                   "relative to the path", "wall [s]"],
                  [(forward["mesh"], forward["forward_model"], forward["forward_steps"],
                    f"{forward['tracking_error_m']:.2e}", _fmt(forward.get("tracking_during_motion_m"), ".2e"),
                    f"{forward['tracking_relative']:.2e}", f"{forward['wall_s']:.3f}")])
    return out


def md_discrete(routes, forward):
    out = ["The sequential BDF2 route on the servo-constrained DAE against the exact inverse (flat inverse of "
           "the crane, normal-form inverse of the carriage); *error*: max difference of the force F, relative "
           "to its maximum; *step condition*: the largest condition number of a BDF2 step matrix:", ""]
    out += _table(["example", "route", "index", "steps", "error", "order", "step condition"],
                  [(r["example"], r["route"], _fmt(r["index"], "d"), r["steps"],
                    _fmt(r["error"], ".2e") if not r["failed"] else f"failed: {_short(r['failed'], 60)}",
                    _fmt(r["error_order"], ".2f"), _fmt(r["step_condition"], ".1e")) for r in routes])
    out += ["", "Forward check of the exact inverse in other coordinates, driven by the planned actuation "
            "(linear between the time nodes):", ""]
    out += _table(["example", "steps", "model", "integrator", "tracking error [m]", "order"],
                  [(r["example"], r["steps"], r["model"], r["integrator"], f"{r['tracking_error_m']:.2e}",
                    _fmt(r["tracking_error_m_order"], ".2f")) for r in forward])
    return out


def md_march(rows, repeat):
    out = ["One linear solve of the first Newton step of the simultaneous solver (the Jacobian at the start), "
           f"median of {repeat} in the bench's process. The march reuses the block orderings it builds at its "
           "first factorisation, as every later Newton step does (*march, first*: that first solve); the sparse "
           "LU is SuperLU with COLAMD. *difference*: max |x_march - x_LU| / max |x_LU|.", ""]
    out += _table(["case", "mesh", "unknowns", "Jacobian nonzeros", "march [s]", "march, first [s]",
                   "sparse LU [s]", "LU factor nonzeros", "difference"],
                  [(r["case"], r["mesh"], r["unknowns"], r["jacobian_nonzeros"], f"{r['march_s']:.4f}",
                    f"{r['march_first_s']:.4f}", f"{r['lu_s']:.3f}", f"{r['lu_factor_nonzeros'] / 1e6:.1f} M",
                    f"{r['difference']:.1e}") for r in rows])
    return out


def md_accuracy(rows):
    out = ["Error of the applied force against the analytic solution (2.22), relative to its maximum, at the "
           "time nodes; meshes n_s x 4 n_s on [0, 4] s (c h_t / h_s = 1) and the thesis's mesh; *order*: "
           "log2 of the ratio of successive errors.", ""]
    out += _table(["trajectory", "mesh", "unknowns", "Newton its", "max error", "order", "RMS error", "RMS order"],
                  [(r["trajectory"], r["mesh"], r["unknowns"], r["newton_iterations"], f"{r['max_error']:.2e}",
                    _fmt(r["max_error_order"], ".2f"), f"{r['rms_error']:.2e}", _fmt(r["rms_error_order"], ".2f"))
                   for r in rows])
    return out


def md_courant(rows):
    limit = rows[0]["limit"] if rows else None
    out = ["The planner's estimate of the amplification of the fastest temporal modes from s = L to s = 0, "
           f"its mesh check (refuses above {_fmt(limit, 'g')}), and what the simultaneous solver "
           "(`solver.method = 'stfem'`) gives when the check is switched off (`checks.mesh = false`).", ""]
    out += _table(["case", "mesh", "min c h_t / h_s", "elements below 1/2", "estimated amplification",
                   "mesh check", "result"],
                  [(r["case"], r["mesh"], f"{r['min_courant']:.2f}", f"{r['below_half']} of {r['elements']}",
                    f"{r['amplification']:.2g}", r["check"], r["result"]) for r in rows])
    return out


def md_values(equilibria, counts):
    out = ["Static equilibrium (the initial state) and the wave travel time from s = L to s = 0 along it; "
           "*continuum*: the equilibrium length int v(N(s)) ds by Gauss-Legendre quadrature; *thesis*: the "
           "published value.", ""]
    out += _table(["example", "elements", "l(0) [m]", "l(0), continuum [m]", "l(0), thesis [m]",
                   "travel time [s]", "travel time, 16x the elements [s]"],
                  [(r["example"], r["elements"], f"{r['length_m']:.5f}", f"{r['continuum_length_m']:.5f}",
                    _fmt(r["thesis_length_m"], "g"), f"{r['travel_time_s']:.4f}", f"{r['travel_time_fine_s']:.4f}")
                   for r in equilibria])
    out += ["", "Unknowns of the space-time system (positions and velocities at every node after the first time "
            "line, and the actuation) against the counts the thesis gives:", ""]
    out += _table(["example", "mesh", "unknowns", "thesis", "the thesis's count"],
                  [(r["example"], r["mesh"], r["unknowns"], r["thesis"], r["convention"]) for r in counts])
    return out


# ----------------------------------------------------------------------------- plot

def _plot(rows, path):
    """One panel per case: every method's actuation error against the plan's wall time, and the
    Exudyn tracking error of the default method (dotted)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter
    cases = sorted({r["case"] for r in rows})
    cols = 2
    nrows = -(-len(cases) // cols)
    fig = Figure(figsize=(11, 4.2 * nrows))
    FigureCanvasAgg(fig)
    colours = {"stfem-recursive": "tab:blue", "stfem-march": "tab:orange", "stfem-direct": "tab:green",
               "moc": "tab:red", "sequential-dae": "tab:purple", "optimal-control": "tab:brown"}
    marks = {"stfem-recursive": "o-", "stfem-march": "s--", "stfem-direct": "d:", "moc": "v-.",
             "sequential-dae": "x--", "optimal-control": "P:"}
    for k, case in enumerate(cases):
        ax = fig.add_subplot(nrows, cols, k + 1)
        sel_case = [r for r in rows if r["case"] == case]
        for method in [m for m in colours if any(r["method"] == m for r in sel_case)]:
            sel = [r for r in sel_case if r["method"] == method]
            sel = [r for r in sel if np.isfinite(r["error"])]    # a run-away baseline has no error to draw
            if sel:
                ax.loglog([r["wall_s"] for r in sel], [max(r["error"], 1e-16) for r in sel], marks[method],
                          color=colours[method], label=method)
        tracked = [r for r in sel_case if r["tracking_error_m"] is not None]
        if tracked:
            ax.loglog([r["wall_s"] for r in tracked], [r["tracking_error_m"] for r in tracked], "^:", color="0.4",
                      label=f"{tracked[0]['method']}: tracking error [m] (Exudyn)")
        ax.set_title(f"{case} (error against the {sel_case[0]['error_kind']})", fontsize=10)
        ax.set_xlabel("wall time of the plan [s]")
        ax.set_ylabel("relative max error of u")
        ax.grid(True, which="both", alpha=0.3)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.legend(fontsize=7)
    fig.suptitle("ffcontrol work-precision: error against run time (median wall time, fresh processes)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


# ----------------------------------------------------------------------------- docs

def _markers(name):
    return f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"


def marker_problems(text, names):
    """Why ``text`` cannot take the sections ``names`` (one message per section), or an empty list."""
    problems = []
    for name in names:
        start, end = _markers(name)
        if text.count(start) != 1 or text.count(end) != 1:
            problems.append(f"needs exactly one {start} ... {end} pair")
        elif text.index(start) > text.index(end):
            problems.append(f"has {end} before {start}")
    return problems


def replace_blocks(text, blocks):
    """Replace the text between each section's markers by its block; the rest of ``text`` is kept.

    Parameters
    ----------
    text : str
        A document with one ``<!-- bench:NAME -->`` ... ``<!-- /bench:NAME -->`` pair per block.
    blocks : dict of str to str
        Section name -> markdown.

    Returns
    -------
    str
    """
    for name, body in blocks.items():
        start, end = _markers(name)
        i, j = text.index(start) + len(start), text.index(end)
        text = text[:i] + "\n" + body.strip("\n") + "\n" + text[j:]
    return text


def _sections_of(args):
    return list(TARGET_SECTIONS) if args.targets_only else list(SECTIONS)


def check_arguments(args):
    """Refuse bad options before anything is measured or created.

    Raises
    ------
    ffcontrol.errors.InputError
        ``--repeat`` below 1; ``--out`` an existing file, a foreign folder or an unwritable place;
        ``--docs`` with a partial run, or a file that cannot be written or lacks a section's markers.
    """
    from ffcontrol.errors import InputError
    from ffcontrol.output import check_destination, check_file_destination
    if args.repeat < 1:
        raise InputError(f"--repeat: the number of runs per case must be at least 1 (got {args.repeat})")
    check_destination(args.out, "--out")
    if args.docs is None:
        return
    if args.quick or args.targets_only:
        raise InputError("--docs: only a full run (without --quick and --targets-only) writes the docs")
    docs = Path(args.docs)
    if not docs.is_file():
        raise InputError(f"--docs: {docs} is not an existing file")
    check_file_destination(docs, "--docs")
    check_file_destination(docs.parent / "img" / PLOT, "--docs")
    problems = marker_problems(docs.read_text(), _sections_of(args))
    if problems:
        raise InputError(f"--docs: {docs} {problems[0]}" + (f" (and {len(problems) - 1} more sections)"
                                                            if len(problems) > 1 else ""))


def _write_csv(path, rows):
    if rows:
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]), extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)


def main(args):
    """Run the bench and write its folder (and, with ``--docs``, the docs' sections).

    Parameters
    ----------
    args : argparse.Namespace
        The options of ``ffcontrol bench``: ``repeat``, ``out``, ``targets_only``, ``quick``,
        ``methods``, ``docs``.

    Returns
    -------
    int
        0, whether or not every target was met: a missed target is a measurement, not an error.

    Raises
    ------
    ffcontrol.errors.InputError
        Bad options (see :func:`check_arguments`), before anything is measured or created.
    """
    from ffcontrol.output import atomic_directory, write_text_atomic
    check_arguments(args)
    t_run = time.perf_counter()
    names = _sections_of(args)
    baselines = args.methods == "all"
    study_repeat = max(1, min(args.repeat, 3))
    data = {"machine": machine(args)}
    quick = args.quick
    with tempfile.TemporaryDirectory() as work:
        def phase(label, call, *keys):
            t0 = time.perf_counter()
            print(label)
            out = call()
            for key, value in zip(keys, out if len(keys) > 1 else (out,)):
                data[key] = value
            print(f"  ({time.perf_counter() - t0:.1f} s)")

        phase(f"ffcontrol bench: targets ({args.repeat} runs per case)",
              lambda: run_targets(args.repeat, quick, work), "targets")
        if not args.targets_only:
            phase("work-precision study", lambda: run_study(study_repeat, work, QUICK_STUDY if quick else STUDY,
                                                            baselines=baselines), "study", "forward")
            phase("run time against mesh size",
                  lambda: run_scaling(study_repeat, QUICK_SCALING if quick else SCALING), "scaling")
            phase("stability suite", run_stability, "stability")
            phase("membrane", lambda: run_membrane(study_repeat, QUICK_MEMBRANE_LEVELS if quick else MEMBRANE_LEVELS,
                                                   data["targets"], work), "membrane", "membrane_forward")
            phase("discrete examples", lambda: run_discrete(QUICK_DISCRETE_STEPS if quick else DISCRETE_STEPS),
                  "discrete_routes", "discrete_forward")
            phase("linear solves", lambda: run_march(args.repeat, QUICK_MARCH if quick else MARCH), "march")
            phase("accuracy of the bar", lambda: run_accuracy(QUICK_ACCURACY_LEVELS if quick else ACCURACY_LEVELS),
                  "accuracy")
            phase("reverse Courant condition", lambda: run_courant(QUICK_COURANT if quick else COURANT), "courant")
            phase("other measured values", run_values, "equilibria", "unknown_counts")
        data["machine"]["run_s"] = time.perf_counter() - t_run

        def blocks(image):
            out = {"machine": md_machine(data["machine"]), "targets": md_targets(data["targets"], args.repeat)}
            if not args.targets_only:
                out.update({
                    "work-precision": md_study(data["study"], study_repeat, image, baselines),
                    "scaling": md_scaling(scaling(data["scaling"] or data["study"]), data["scaling"], study_repeat),
                    "stability": md_stability(data["stability"]),
                    "forward": md_forward(data["forward"], study_repeat),
                    "membrane": md_membrane(data["membrane"], data["membrane_forward"], study_repeat),
                    "discrete": md_discrete(data["discrete_routes"], data["discrete_forward"]),
                    "march": md_march(data["march"], args.repeat),
                    "accuracy": md_accuracy(data["accuracy"]),
                    "courant": md_courant(data["courant"]),
                    "values": md_values(data["equilibria"], data["unknown_counts"])})
            return {name: "\n".join(out[name]) for name in names}

        own = blocks(PLOT)
        with atomic_directory(args.out, "ffcontrol bench") as (tmp, written):
            (tmp / "bench.md").write_text("".join(f"## {SECTIONS[n]}\n\n{own[n]}\n\n" for n in names))
            (tmp / "bench.json").write_text(json.dumps(data, indent=1, default=str) + "\n")
            _write_csv(tmp / "targets.csv", data["targets"])
            if not args.targets_only:
                _write_csv(tmp / "bench.csv", data["study"])
                _write_csv(tmp / "forward.csv", data["forward"])
                _plot(data["study"], tmp / PLOT)
    print("\nwrote " + ", ".join(str(p) for p in written))
    if args.docs is not None:
        docs = Path(args.docs)
        image = docs.parent / "img" / PLOT
        image.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(Path(args.out) / PLOT, image.with_suffix(".tmp.png"))
        os.replace(image.with_suffix(".tmp.png"), image)
        write_text_atomic(docs, replace_blocks(docs.read_text(), blocks(f"img/{PLOT}")))
        print(f"wrote {len(names)} sections into {docs} and {image}")
    missed = [r["case"] for r in data["targets"] if not r["met"]]
    print(f"targets: {len(data['targets']) - len(missed)} of {len(data['targets'])} met"
          + (f"; missed: {', '.join(missed)}" if missed else ""))
    print(f"bench run time {data['machine']['run_s'] / 60:.1f} min")
    return 0


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        _worker(json.loads(sys.argv[2]))
    else:
        sys.exit("ffcontrol bench: run it as `ffcontrol bench` (this module's own entry is its timed worker)")
