"""One measurement in a fresh Python process (``python -m ffcontrol.bench --worker SPEC``), and the
median over several such processes.

A fresh process gives each run its own peak memory (``VmHWM``) and a first call that pays no earlier
run's warm-up; what the timed call needs is imported before the clock starts.
"""

from __future__ import annotations

import importlib
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from ffcontrol.bench.cases import BASELINES, METHODS, _load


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
    print(json.dumps(measure(spec)))


def measure(spec):
    """One measurement of a bench spec in this process.

    Parameters
    ----------
    spec : dict
        ``stem`` and ``overrides`` of the scene, and optionally ``method``, ``timed`` (``plan``,
        ``verify``, ``command`` or an executor) and ``save`` (where the actuation is saved).

    Returns
    -------
    dict
        The row's fields: ``wall_s`` (the timed call), ``peak_rss_mb`` and ``base_rss_mb`` (after the
        imports), and the kind's solver fields.  For ``timed = "command"`` the timed call is the whole
        ``ffcontrol plan`` process (see :func:`command`).
    """
    if spec.get("timed") == "command":
        return command(spec)
    if spec.get("compile"):  # in this process (the quick bench): for the functions built from here on
        os.environ["FFCONTROL_COMPILE"] = spec["compile"]
    # a study names its method; a target case may set solver.method in its own overrides
    scene = _load(spec["stem"], spec["overrides"] + (METHODS[spec["method"]][0] if spec.get("method") else []))
    timed = spec.get("timed", "plan")
    from ffcontrol import kinds

    _preload(kinds.get(scene["scene.kind"]), timed, spec.get("method"))
    base = _rss_mb()
    if spec.get("method") in BASELINES:
        return {**_baseline(scene, spec["method"]), "peak_rss_mb": _rss_mb(), "base_rss_mb": base}
    if timed == "repeat":
        return {**_repeat(scene, spec), "peak_rss_mb": _rss_mb(), "base_rss_mb": base}
    t0 = time.perf_counter()
    result, out = _plan_kind(scene, timed)
    wall = time.perf_counter() - t0
    if timed == "plan":
        from ffcontrol.bench.work import counted_work

        out.update(counted_work(result))
    if timed == "verify":
        from ffcontrol.verify import verify

        t0 = time.perf_counter()
        v = verify(result, scene)
        wall = time.perf_counter() - t0
        out.update(
            solve_s=None,
            tracking_error_m=v.max_error,
            tracking_relative=v.max_error / v.scale if v.scale > 0 else None,
            forward_model=v.settings.get("model"),
            forward_steps=v.settings.get("steps"),
            tracking_during_motion_m=v.settings.get("max_tracking_error_during_motion_m"),
        )
    if spec.get("save"):
        from ffcontrol import kinds

        field = kinds.get(scene["scene.kind"]).actuation_field
        np.savez(spec["save"], t=result.t, **{field: getattr(result, field)})
    return {**out, "wall_s": wall, "peak_rss_mb": _rss_mb(), "base_rss_mb": base}


def command(spec):
    """The whole ``python -m ffcontrol plan`` of a case, in a child process: start, imports, plan, files.

    Parameters
    ----------
    spec : dict
        ``stem`` and ``overrides`` of the scene (given to the command as ``--set``), optionally
        ``compile`` (the child's ``FFCONTROL_COMPILE``).

    Returns
    -------
    dict
        ``wall_s`` from starting the child to its exit (after one untimed run that leaves the byte-code of
        the modules written, as an installed package has it), ``peak_rss_mb`` its peak resident memory (its
        own ``ru_maxrss``), ``base_rss_mb`` None (the child has no "after the imports" here), and from
        its ``summary.json``: ``unknowns``, ``iterations``, ``mesh`` and ``solve_s`` (the solve inside it).

    Raises
    ------
    RuntimeError
        If the command fails.
    """
    import tempfile

    from ffcontrol.scene import examples_dir

    env = dict(os.environ)
    if spec.get("compile"):
        env["FFCONTROL_COMPILE"] = spec["compile"]
    sets = [a for o in spec["overrides"] for a in ("--set", o)]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        argv = [sys.executable, "-m", "ffcontrol", "plan", str(examples_dir() / f"{spec['stem']}.toml")]
        # an installed package has its byte-code: one untimed run writes it, whatever PYTHONDONTWRITEBYTECODE
        # says, so that the timed run does not compile every module from source (and finds warm file caches)
        warm = {k: v for k, v in env.items() if k != "PYTHONDONTWRITEBYTECODE"}
        subprocess.run([*argv, "--out", str(Path(tmp) / "warm"), *sets], capture_output=True, env=warm)
        with open(Path(tmp) / "log", "w+") as log:
            t0 = time.perf_counter()
            child = subprocess.Popen([*argv, "--out", str(out), *sets], stdout=log, stderr=log, env=env)
            # wait4 reaps this child alone and gives its own rusage (RUSAGE_CHILDREN is the peak of all)
            _, status, usage = os.wait4(child.pid, 0)
            wall = time.perf_counter() - t0
            child.returncode = os.waitstatus_to_exitcode(status)
            if child.returncode:
                log.seek(0)
                last = (log.read().strip().splitlines() or ["no message"])[-1]
                raise RuntimeError(f"ffcontrol plan failed for {spec}: {last}")
        summary = json.loads((out / "summary.json").read_text())
    parts = [p for p in summary.get("subsystems", {}).values() if isinstance(p, dict) and "mesh" in p]
    mesh = parts[0]["mesh"] if parts else None
    return {
        "wall_s": wall,
        "peak_rss_mb": usage.ru_maxrss / 1024,  # kB on Linux
        "base_rss_mb": None,
        "solve_s": parts[0].get("solve_s") if parts else None,
        "unknowns": summary.get("unknowns"),
        "iterations": summary.get("newton_iterations"),
        "mesh": f"{mesh['n_s']}x{mesh['n_t']}" if isinstance(mesh, dict) and "n_s" in mesh else "",
    }


def _repeat(scene, spec):
    """Two plans of a :class:`~ffcontrol.repeat.Planner`: the scene's path, then the path of ``spec["second"]``."""
    from ffcontrol import kinds, problem
    from ffcontrol.repeat import Planner

    other = problem.from_scene(_load(spec["stem"], spec["overrides"] + spec["second"])).path
    planner = Planner.from_scene(scene)
    t0 = time.perf_counter()
    first = planner.plan()
    t1 = time.perf_counter()
    second = planner.plan(path=other)
    t2 = time.perf_counter()
    fields = kinds.get(scene["scene.kind"]).bench_fields(second, scene)
    return {**fields, "first_s": t1 - t0, "wall_s": t2 - t1, "differs": float(abs(second.u - first.u).max())}


def _baseline(scene, method):
    """A sequential baseline on a bar scene: wall time and the error against (2.22)."""
    from ffcontrol.baselines import rope_problem, run

    problem = rope_problem(scene)
    t0 = time.perf_counter()
    u, exact, info = run(problem, method)
    wall = time.perf_counter() - t0
    ns, nt = scene["rope.elements"], scene["time.elements"]
    # a run that went away before the end of the window has no actuation there: no finite error
    error = float("inf") if info.get("failed") else float(np.max(np.abs(u - exact)) / np.abs(exact).max())
    return {
        "wall_s": wall,
        "solve_s": wall,
        "unknowns": info.get("variables", 2 * ns * (nt + 1)),
        "iterations": 0,
        "mesh": f"{ns}x{nt}",
        "error": error,
        "blew_up_at": info.get("blew_up_at"),
    }


_WARMED = set()


def _model_key(spec):
    """What decides the model's compiled functions: the scene without its mesh and solver choices."""
    kept = [o for o in spec["overrides"] if not o.split("=")[0].endswith(".elements") and not o.startswith("solver.")]
    return spec["stem"], tuple(kept), spec.get("method") in BASELINES


def _run_worker(spec, repeat, fresh=True):
    """Median over ``repeat`` fresh processes of one measurement.

    ``fresh=False`` (the quick bench) measures in this process instead: no process start per row, but
    warm caches and this process's peak memory.

    A spec's ``compile`` sets the workers' ``FFCONTROL_COMPILE`` (default: as in this process).  Unless
    it is ``never``, the first spec of a model runs once untimed with ``wait``, so that the timed runs
    find the compiled functions in the cache as every plan after a model's first does.
    """
    if not fresh:
        return _median([measure(spec) for _ in range(repeat)], repeat)
    env = dict(os.environ)
    if spec.get("compile"):
        env["FFCONTROL_COMPILE"] = spec["compile"]
    key = _model_key(spec)
    if env.get("FFCONTROL_COMPILE", "auto") != "never" and key not in _WARMED:
        _fresh_run(spec, {**env, "FFCONTROL_COMPILE": "wait"})
        _WARMED.add(key)
    return _median([_fresh_run(spec, env) for _ in range(repeat)], repeat)


def _fresh_run(spec, env):
    proc = subprocess.run(
        [sys.executable, "-m", "ffcontrol.bench", "--worker", json.dumps(spec)], capture_output=True, text=True, env=env
    )
    if proc.returncode:
        last = (proc.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"bench worker failed for {spec}: {last}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _median(runs, repeat):
    keys = ("wall_s", "peak_rss_mb", "base_rss_mb") + (("first_s",) if "first_s" in runs[0] else ())
    med = {k: None if runs[0][k] is None else statistics.median(r[k] for r in runs) for k in keys}
    med["solve_s"] = None if runs[0]["solve_s"] is None else statistics.median(r["solve_s"] for r in runs)
    return {**runs[0], **med, "runs": repeat}
