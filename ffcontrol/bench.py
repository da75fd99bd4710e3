"""``ffcontrol bench``: performance targets and the work-precision study.

* **Targets**: median wall time and peak memory of the cases named in the
  issues (each run a fresh Python process, so its peak memory, ``VmHWM``,
  belongs to one plan only).
* **Work-precision**: for the bar (error against the analytic solution
  (2.22)), Ex. 4.24 and Ex. 4.26 (error against a fine-mesh reference, and the
  tracking error of an accurate Exudyn forward simulation driven by the
  plan) the mesh is refined and wall time, Newton iterations, unknowns and
  peak memory are recorded per method.
* **Inverse against forward cost**: for each plan of Ex. 4.24/4.26, the
  cheapest Exudyn forward simulation of the same scene whose own error
  (against a fine forward simulation with the same input) does not exceed
  the plan's tracking error, and the ratio of the two run times.

Files written to ``--out``: ``bench.csv``, ``forward.csv``, ``error_vs_runtime.png``, ``bench.md``.
Later issues add their methods and cases to :data:`STUDY`.
"""

from __future__ import annotations

import csv
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# case -> (example stem, overrides, target wall time [s], what is timed)
CASES = {
    # the default solver (recursive space stepping) against the simultaneous Newton (issue 7)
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
    # the membrane of Ex. 4.31 at the thesis's mesh (issue 9) and its forward check
    "ex4_31_10x10x80": ("ex4_31_membrane", [], 30.0, "plan"),
    "ex4_31_verify": ("ex4_31_membrane", [], 30.0, "verify"),
    # the discrete examples of Ch. 3 (issue 8); the carriage's time is mostly importing python-control
    "ex3_17_crane": ("ex3_17_crane", [], 1.0, "plan"),
    "ex3_15_carriage": ("ex3_15_carriage", [], 2.0, "plan"),
}
MEMORY_TARGET_MB = 1024
MEMORY_TARGETS_MB = {"ex4_31_10x10x80": 4096, "ex4_31_verify": 4096}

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
# a small version of the study that exercises every step (for tests and a first look)
QUICK_STUDY = {
    "bar": dict(STUDY["bar"], levels=[(5, 20), (10, 40)]),
    "ex4_24": dict(STUDY["ex4_24"], levels=[(12, 36), (25, 75)], reference=(50, 150)),
    "ex4_26": dict(STUDY["ex4_26"], levels=[(8, 75), (15, 149)], reference=(30, 298)),
    "ex4_29": dict(STUDY["ex4_29"], levels=[(5, 25), (10, 50)], reference=(20, 100)),
}
# run time against nodes on larger meshes (16x and more the nodes), without the accuracy study
SCALING = {"bar": dict(stem="ex4_23_bar", levels=[(40, 160), (80, 320), (160, 640), (320, 1280)],
                       methods=("recursive", "march", "moc")),
           "ex4_24": dict(stem="ex4_24_string_line", levels=[(25, 75), (50, 150), (100, 300), (200, 600)],
                          methods=("recursive", "march", "moc"))}
QUICK_SCALING = {"bar": dict(SCALING["bar"], levels=[(10, 40), (20, 80)], methods=("recursive",))}
DIRECT_MAX_UNKNOWNS = 25_000     # the whole-matrix LU fills badly; beyond this it only costs time
# study method -> scene overrides and row label
METHODS = {"recursive": (["solver.method='stfem-recursive'"], "stfem-recursive"),
           "march": (["solver.method='stfem'", "solver.linear_solver='march'"], "stfem-march"),
           "direct": (["solver.method='stfem'", "solver.linear_solver='direct'"], "stfem-direct"),
           "moc": (["solver.method='moc'"], "moc"),
           # the sequential routes of docs/why_spacetime.md (bar only, `--methods all`)
           "sequential": ([], "sequential-dae"), "ocp": ([], "optimal-control")}
BASELINES = ("sequential", "ocp")
FORWARD_FACTORS = (1, 2, 4, 8, 16)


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
    from ffcontrol.cli import examples_dir
    from ffcontrol.scene import load_scene
    return load_scene(examples_dir() / f"{stem}.toml", overrides)


def _worker(spec):
    """Run one plan in this (fresh) process and print its measurements as JSON."""
    from ffcontrol.planner import plan
    # a study names its method; a target case may set solver.method in its own overrides
    scene = _load(spec["stem"], spec["overrides"] + (METHODS[spec["method"]][0] if spec.get("method") else []))
    base = _rss_mb()
    t0 = time.perf_counter()
    if spec.get("method") in BASELINES:
        print(json.dumps({**_baseline(scene, spec["method"]), "peak_rss_mb": _rss_mb(), "base_rss_mb": base}))
        return
    if scene["scene.kind"] == "transport":
        from ffcontrol.cascade import plan_transport
        timed = spec.get("timed")
        result = plan_transport(scene, workers=2, executor="serial" if timed == "verify" else timed)
        wall = time.perf_counter() - t0
        if timed == "verify":
            from ffcontrol.verify import verify
            t0 = time.perf_counter()
            verify(result, scene)
            wall = time.perf_counter() - t0
        sm = result.summary()
        print(json.dumps({"wall_s": wall, "solve_s": result.stats["ropes_s"], "unknowns": sm["unknowns"],
                          "iterations": sm["newton_iterations"],
                          "mesh": f"4x{scene['rope.elements']}x{scene['time.elements']}",
                          "peak_rss_mb": _rss_mb(), "base_rss_mb": base}))
        return
    if scene["scene.kind"] == "membrane":
        from ffcontrol.membrane import plan_membrane
        result = plan_membrane(scene)
        wall = time.perf_counter() - t0
        if spec.get("timed") == "verify":
            from ffcontrol.verify.membrane import verify_membrane
            t0 = time.perf_counter()
            verify_membrane(result, scene)
            wall = time.perf_counter() - t0
        st = result.stats
        print(json.dumps({"wall_s": wall, "solve_s": st["newton"]["time_s"], "unknowns": st["unknowns"],
                          "iterations": st["newton"]["iterations"],
                          "mesh": f"{st['mesh']['n1']}x{st['mesh']['n2']}x{st['mesh']['n_t']}",
                          "peak_rss_mb": _rss_mb(), "base_rss_mb": base}))
        return
    if scene["scene.kind"] in ("crane", "carriage"):
        from ffcontrol.discrete import plan_discrete
        result = plan_discrete(scene)
        print(json.dumps({"wall_s": time.perf_counter() - t0, "solve_s": None, "unknowns": result.u.size,
                          "iterations": 0, "mesh": f"{len(result.t) - 1} steps", "peak_rss_mb": _rss_mb(),
                          "base_rss_mb": base}))
        return
    if scene["scene.kind"] == "arm":
        # the whole cascade (clamp, beam, inverse kinematics, Pinocchio, and its import) is timed
        from ffcontrol.arm import plan_arm
        arm = plan_arm(scene)
        result = arm.beam
    else:
        arm = None
        result = plan(scene)
    wall = time.perf_counter() - t0
    if arm is not None and spec.get("timed") == "verify":
        from ffcontrol.verify import verify
        t0 = time.perf_counter()
        verify(arm, scene)
        wall = time.perf_counter() - t0
    elif spec.get("timed") == "verify":   # the forward verification at the scene's default settings
        from ffcontrol.verify import verify
        t0 = time.perf_counter()
        verify(result, scene)
        wall = time.perf_counter() - t0
    st = result.stats
    out = {"wall_s": wall, "solve_s": st["solve_s"], "unknowns": st["unknowns"],
           "iterations": st["newton"]["iterations"], "mesh": f"{st['mesh']['n_s']}x{st['mesh']['n_t']}",
           "peak_rss_mb": _rss_mb(), "base_rss_mb": base}
    if "analytic_relative_error_max" in st:
        out["error"] = st["analytic_relative_error_max"]
    if spec.get("save"):
        np.savez(spec["save"], t=result.t, u=result.u)
    print(json.dumps(out))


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
    runs = []
    for _ in range(repeat):
        proc = subprocess.run([sys.executable, "-m", "ffcontrol.bench", "--worker", json.dumps(spec)],
                              capture_output=True, text=True)
        if proc.returncode:
            raise RuntimeError(f"bench worker failed for {spec}: {proc.stderr.strip().splitlines()[-1]}")
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    med = {k: statistics.median(r[k] for r in runs) for k in ("wall_s", "peak_rss_mb", "base_rss_mb")}
    med["solve_s"] = None if runs[0]["solve_s"] is None else statistics.median(r["solve_s"] for r in runs)
    return {**runs[0], **med, "runs": repeat}


def run_targets(repeat):
    rows = []
    for case, (stem, overrides, target, timed) in CASES.items():
        r = _run_worker({"stem": stem, "overrides": overrides, "timed": timed}, repeat)
        if timed == "verify":
            r["solve_s"] = None   # no Newton loop of its own
        r.update(case=case, target_s=target,
                 met=bool(r["wall_s"] < target and r["peak_rss_mb"] < MEMORY_TARGETS_MB.get(case, MEMORY_TARGET_MB)))
        rows.append(r)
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
    "stiff free end EA/rhoA = 1e5": ("ex4_24_string_line", ["rope.EA=1e5", "rope.elements=10",
                                                             "time.elements=60"], None),
}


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
                   "finite": True, "min_stretch": None, "ratio": None, "reason": str(exc)[:110]}
        rows.append(row)
        log(f"  stability {name}: {row['result']}")
    return rows


def run_study(repeat, workdir, study=None, log=print, baselines=False):
    """Work-precision sweep and the inverse-against-forward comparison.

    With ``baselines`` the sequential routes (semi-discrete DAE, optimal control) join the bar, on its
    coarser levels (the optimal control takes minutes beyond 20 x 80).
    """
    from ffcontrol.planner import plan
    rows, forward_rows = [], []
    study = dict(study or STUDY)
    if baselines:
        study["bar"] = dict(study["bar"], methods=study["bar"]["methods"] + BASELINES)
    for case, cfg in study.items():
        ref = None
        if cfg["reference"] is not None:
            ns, nt = cfg["reference"]
            log(f"  {case}: reference {ns}x{nt}")
            kind = "beam" if "beam" in cfg["stem"] else "rope"
            ref_result = plan(_load(cfg["stem"], [f"{kind}.elements={ns}", f"time.elements={nt}"]))
            ref = (ref_result.t, ref_result.u)
        for ns, nt in cfg["levels"]:
            kind = "beam" if "beam" in cfg["stem"] else "rope"
            overrides = [f"{kind}.elements={ns}", f"time.elements={nt}"]
            scene = _load(cfg["stem"], overrides)
            for method in cfg["methods"]:
                unknowns = (ns + 1) * 2 * nt * scene.dim + nt * scene.dim
                if method == "direct" and unknowns > DIRECT_MAX_UNKNOWNS:
                    continue
                if method in BASELINES and ns > 20:
                    continue
                save = str(Path(workdir) / f"{case}_{ns}x{nt}.npz")
                r = _run_worker({"stem": cfg["stem"], "overrides": overrides, "method": method, "save": save},
                                repeat)
                row = {"case": case, "method": METHODS[method][1], "mesh": r["mesh"], "unknowns": r["unknowns"],
                       "newton_iterations": r["iterations"], "wall_s": r["wall_s"], "solve_s": r["solve_s"],
                       "nodes": _nodes(r["mesh"]), "peak_rss_mb": r["peak_rss_mb"],
                       "error_kind": cfg["error"], "error": r.get("error"), "tracking_error_m": None}
                if ref is not None:
                    with np.load(save) as z:
                        row["error"] = _actuation_error(z["t"], z["u"], *ref)
                if ref is not None and method == "recursive":
                    # tracking error with an accurate forward model, then the cheapest forward model
                    # whose own error is no larger (matching accuracy)
                    result = plan(scene)
                    nf, sf = 8 * ns, 16 * nt
                    _, v_ref = _forward(scene, result, nf, sf)
                    row["tracking_error_m"] = v_ref.max_error
                    trials = []
                    for m in FORWARD_FACTORS:
                        walls = []
                        for _ in range(repeat):
                            w, v = _forward(scene, result, m * ns, m * nt)
                            walls.append(w)
                        ref_pos = np.stack([np.interp(v.t, v_ref.t, v_ref.simulated[:, c])
                                            for c in range(v.simulated.shape[1])], axis=1)
                        own = float(np.max(np.linalg.norm(v.simulated - ref_pos, axis=1)))
                        trials.append((m, statistics.median(walls), own))
                        if own <= v_ref.max_error:
                            break
                    m, wall_f, own = trials[-1]
                    matched = own <= v_ref.max_error
                    # forward time at exactly the plan's error, interpolated log-log between the
                    # last trial above and the first below it
                    wall_i = wall_f
                    if matched and len(trials) > 1:
                        (_, w0, e0), (_, w1, e1) = trials[-2], trials[-1]
                        a = np.log(v_ref.max_error / e0) / np.log(e1 / e0)
                        wall_i = float(np.exp(np.log(w0) + a * (np.log(w1) - np.log(w0))))
                    forward_rows.append({"case": case, "plan_mesh": r["mesh"], "plan_wall_s": r["wall_s"],
                                         "tracking_error_m": v_ref.max_error, "forward_elements": m * ns,
                                         "forward_steps": m * nt, "forward_error_m": own,
                                         "forward_wall_s": wall_f, "ratio": r["wall_s"] / wall_f,
                                         "forward_wall_interpolated_s": wall_i,
                                         "ratio_interpolated": r["wall_s"] / wall_i, "matched": matched})
                rows.append(row)
                log(f"  {case} {row['method']} {row['mesh']}: {row['wall_s']:.3f} s, error {row['error']:.3e}")
    return rows, forward_rows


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


def _fmt(v, spec):
    return "—" if v is None else format(v, spec)


def markdown(targets, rows, forward_rows, repeat, scaling_rows=(), stability_rows=()):
    out = [f"Targets (median of {repeat} runs, each a fresh process; wall = plan(), verify() for the "
           "verification case, plan_transport() for Ex. 5.3 (Newton column: the rope solves), plan_arm() for the "
           "arm with the import of Pinocchio (Newton column: the beam's)):", "",
           "| case | mesh | unknowns | Newton its | wall [s] | Newton [s] | peak RSS [MB] | RSS after imports [MB] "
           "| target [s] | met |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in targets:
        out.append(f"| {r['case']} | {r['mesh']} | {r['unknowns']} | {r['iterations']} | {r['wall_s']:.3f} | "
                   f"{_fmt(r['solve_s'], '.3f')} | {r['peak_rss_mb']:.0f} | {r['base_rss_mb']:.0f} | "
                   f"< {r['target_s']:g} | {'yes' if r['met'] else 'NO'} |")
    if rows:
        out += ["", "Work-precision (error: relative max error of the applied actuation; tracking error: max "
                "|x(L,t) - gamma(t)| of an Exudyn simulation with 8x the elements and 16x the steps):", "",
                "| case | method | mesh | unknowns | Newton its | wall [s] | peak RSS [MB] | error | error against "
                "| tracking error [m] |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            out.append(f"| {r['case']} | {r['method']} | {r['mesh']} | {r['unknowns']} | {r['newton_iterations']} | "
                       f"{r['wall_s']:.3f} | {r['peak_rss_mb']:.0f} | {_fmt(r['error'], '.2e')} | {r['error_kind']} | "
                       f"{_fmt(r['tracking_error_m'], '.2e')} |")
    if rows:
        out += ["", "Growth of run time with the number of space-time nodes (log-log fit over the finest levels "
                "spanning at least 16x the nodes; *solve* is the Newton loop or the slab march alone):", "",
                "| case | method | meshes | node ratio | exponent, wall | exponent, solve | peak RSS finest [MB] |",
                "|---|---|---|---|---|---|---|"]
        for r in scaling(list(scaling_rows) or rows):
            out.append(f"| {r['case']} | {r['method']} | {r['from']} .. {r['to']} | {r['node_ratio']:.1f} | "
                       f"{r['exponent_wall']:.2f} | {r['exponent_solve']:.2f} | {r['peak_rss_mb_finest']:.0f} |")
    if scaling_rows:
        out += ["", "Run time and peak memory on growing meshes (the rows of the fit above):", "",
                "| case | method | mesh | unknowns | wall [s] | solve [s] | peak RSS [MB] | of it the plan [MB] |",
                "|---|---|---|---|---|---|---|---|"]
        for r in scaling_rows:
            out.append(f"| {r['case']} | {r['method']} | {r['mesh']} | {r['unknowns']} | {r['wall_s']:.3f} | "
                       f"{r['solve_s']:.3f} | {r['peak_rss_mb']:.0f} | {r['peak_rss_mb'] - r['base_rss_mb']:.0f} |")
    if stability_rows:
        out += ["", "Stability suite (each case plans or is refused with a reason; ratio: actuation change per "
                "path change, N/m):", "",
                "| case | result | Newton its per slab | wall [s] | least stretch | ratio | reason |",
                "|---|---|---|---|---|---|---|"]
        for r in stability_rows:
            out.append(f"| {r['case']} | {r['result']} | {_fmt(r['newton'], 'd')} | {r['wall_s']:.3f} | "
                       f"{_fmt(r['min_stretch'], '.5g')} | {_fmt(r['ratio'], '.3g')} | {r['reason']} |")
    if forward_rows:
        out += ["", "Inverse plan against forward simulation at matching accuracy (cheapest Exudyn chain with "
                "k x the plan's elements and steps whose own error is at most the plan's tracking error):", "",
                "| case | plan mesh | plan wall [s] | plan tracking error [m] | forward elements x steps | "
                "forward error [m] | forward wall [s] | ratio plan / forward | forward wall at the plan's error, "
                "interpolated [s] | ratio, interpolated |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in forward_rows:
            out.append(f"| {r['case']} | {r['plan_mesh']} | {r['plan_wall_s']:.3f} | {r['tracking_error_m']:.2e} | "
                       f"{r['forward_elements']} x {r['forward_steps']} | {r['forward_error_m']:.2e}"
                       f"{'' if r['matched'] else ' (not matched)'} | {r['forward_wall_s']:.3f} | {r['ratio']:.2f} | "
                       f"{r['forward_wall_interpolated_s']:.3f} | {r['ratio_interpolated']:.2f} |")
    return "\n".join(out)


def main(args):
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"ffcontrol bench: targets ({args.repeat} runs per case)")
    targets = run_targets(args.repeat)
    for r in targets:
        print(f"  {r['case']:16s} {r['mesh']:>8s} {r['unknowns']:7d} unknowns, {r['iterations']} Newton its, "
              f"{r['wall_s']:.3f} s (target < {r['target_s']:g}), peak {r['peak_rss_mb']:.0f} MB: "
              f"{'met' if r['met'] else 'NOT MET'}")
    rows, forward_rows = [], []
    if not args.targets_only:
        print("work-precision study")
        with tempfile.TemporaryDirectory() as work:
            rows, forward_rows = run_study(max(1, min(args.repeat, 3)), work,
                                           study=QUICK_STUDY if args.quick else STUDY,
                                           baselines=getattr(args, "methods", "ffcontrol") == "all")
        fields = list(rows[0])
        with open(out / "bench.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=fields)
            w.writeheader()
            w.writerows(rows)
        with open(out / "forward.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(forward_rows[0]))
            w.writeheader()
            w.writerows(forward_rows)
        _plot(rows, out / "error_vs_runtime.png")
        print("run time against mesh size")
        scaling_rows = run_scaling(max(1, min(args.repeat, 3)), QUICK_SCALING if args.quick else SCALING)
    else:
        scaling_rows = []
    print("stability suite")
    stability_rows = run_stability()
    md = markdown(targets, rows, forward_rows, args.repeat, scaling_rows, stability_rows)
    (out / "bench.md").write_text(md + "\n")
    print()
    print(md)
    print(f"\nwrote {', '.join(str(p) for p in sorted(out.iterdir()))}")
    return 0 if all(r["met"] for r in targets) else 1


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        _worker(json.loads(sys.argv[2]))
    else:
        from ffcontrol.cli import main as cli_main
        sys.exit(cli_main(["bench", *sys.argv[1:]]))
