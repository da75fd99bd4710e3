"""``ffcontrol bench``: median wall time and peak memory of the target cases.

Every run is a fresh Python process, so peak memory (``ru_maxrss``) belongs to
one plan only and caches do not carry over between runs.  The wall time is
that of :func:`ffcontrol.planner.plan` (equilibrium, checks, assembly,
Newton), imports excluded; the baseline memory after the imports is printed
too, so the increment due to the plan can be read off.
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import time

# case -> (example stem, overrides, target wall time [s])
CASES = {
    "ex4_24_50x150": ("ex4_24_string_line", [], 1.0),
    "ex4_26_15x149": ("ex4_26_string_helix", [], 1.0),
    "bar_80x400": ("ex4_23_bar", ["rope.elements=80", "time.elements=400"], 2.0),
}
MEMORY_TARGET_MB = 1024


def _rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _worker(case):
    from ffcontrol.cli import examples_dir
    from ffcontrol.planner import plan
    from ffcontrol.scene import load_scene
    stem, overrides, _ = CASES[case]
    scene = load_scene(examples_dir() / f"{stem}.toml", overrides)
    base = _rss_mb()
    t0 = time.perf_counter()
    result = plan(scene)
    wall = time.perf_counter() - t0
    st = result.stats
    print(json.dumps({"wall_s": wall, "solve_s": st["solve_s"], "unknowns": st["unknowns"],
                      "iterations": st["newton"]["iterations"], "mesh": f"{st['mesh']['n_s']}x{st['mesh']['n_t']}",
                      "peak_rss_mb": _rss_mb(), "base_rss_mb": base}))


def run_case(case, repeat):
    runs = []
    for _ in range(repeat):
        proc = subprocess.run([sys.executable, "-m", "ffcontrol.bench", "--worker", case],
                              capture_output=True, text=True, check=True)
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    med = {k: statistics.median(r[k] for r in runs) for k in ("wall_s", "solve_s", "peak_rss_mb", "base_rss_mb")}
    return {**runs[0], **med, "runs": repeat, "walls": [r["wall_s"] for r in runs]}


def main(args):
    cases = args.case or list(CASES)
    for c in cases:
        if c not in CASES:
            print(f"ffcontrol: bench: unknown case {c!r} (choose from {', '.join(CASES)})", file=sys.stderr)
            return 2
    rows = []
    for c in cases:
        r = run_case(c, args.repeat)
        target = CASES[c][2]
        ok = r["wall_s"] < target and r["peak_rss_mb"] < MEMORY_TARGET_MB
        rows.append((c, r["mesh"], r["unknowns"], r["iterations"], r["wall_s"], r["solve_s"], r["peak_rss_mb"],
                     r["base_rss_mb"], target, "yes" if ok else "NO", r["runs"]))
    head = ("case", "mesh", "unknowns", "Newton its", "wall [s]", "Newton [s]", "peak RSS [MB]",
            "RSS after imports [MB]", "target [s]", "met", "runs")
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in rows:
            print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.3f} | {r[5]:.3f} | {r[6]:.0f} | {r[7]:.0f} | "
                  f"< {r[8]:g} | {r[9]} | {r[10]} |")
    else:
        print(f"{'case':16s} {'mesh':>8s} {'unknowns':>9s} {'its':>4s} {'wall[s]':>8s} {'newton[s]':>9s} "
              f"{'peakMB':>7s} {'baseMB':>7s} {'target':>7s} met")
        for r in rows:
            print(f"{r[0]:16s} {r[1]:>8s} {r[2]:9d} {r[3]:4d} {r[4]:8.3f} {r[5]:9.3f} {r[6]:7.0f} {r[7]:7.0f} "
                  f"{'<' + format(r[8], 'g'):>7s} {r[9]}")
        print(f"median of {args.repeat} runs per case, each in a fresh process; memory target {MEMORY_TARGET_MB} MB")
    return 0 if all(r[9] == "yes" for r in rows) else 1


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        _worker(sys.argv[2])
    else:
        from ffcontrol.cli import main as cli_main
        sys.exit(cli_main(["bench", *sys.argv[1:]]))
