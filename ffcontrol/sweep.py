"""Sweeps: one plan per point of a grid of scene values, in parallel on one machine or a cluster.

A sweep varies scene keys (``--vary rope.EA=5,10,20``) and, for the forward check only, model
parameters (``--perturb rope.EA=0.9,1.1``, see :mod:`ffcontrol.perturb`); every combination is a
point, planned as ``ffcontrol plan`` plans it.  A point that cannot be planned is a row with its
reason, never the end of the sweep.  Each row holds what an engineer compares across the grid: the
peak of every actuation column, the least rope tension, the tracking error when verified, the
limits' verdict when the scene sets limits.
"""

from __future__ import annotations

import csv
import itertools
import math
import sys
import time
from dataclasses import dataclass, field

from ffcontrol.errors import InputError, PlanError, SceneError, TransportError

#: the columns of sweep.csv before the varied keys' and the actuation's
STATUS = ("status", "reason", "runtime_s")
#: a grid larger than this is refused (a typo in a list of values, not a study)
MAX_POINTS = 10000


def split_values(text):
    """The values of ``KEY=V1,V2,...``: split at the commas outside brackets and quotes.

    Parameters
    ----------
    text : str

    Returns
    -------
    key : str
    values : list of str
        Each as a ``--set`` value.

    Raises
    ------
    InputError
        Not ``KEY=VALUES``, or an empty value.
    """
    key, eq, rest = text.partition("=")
    key = key.strip()
    if not eq or not key:
        raise InputError(f"--vary: expected KEY=V1,V2,... (got {text!r})")
    values, depth, quote, start = [], 0, None, 0
    for i, ch in enumerate(rest):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth -= 1
        elif ch == "," and depth == 0:
            values.append(rest[start:i].strip())
            start = i + 1
    values.append(rest[start:].strip())
    if any(not v for v in values):
        raise InputError(f"--vary {key}: a value is empty (got {text!r})")
    return key, values


@dataclass
class Grid:
    """The points of a sweep.

    Attributes
    ----------
    vary : list of (str, list of str)
        Scene keys and their values, the first varying slowest.
    perturb : list of (str, list of str)
        Model keys and the factors of the forward model (with ``verify``).
    """

    vary: list = field(default_factory=list)
    perturb: list = field(default_factory=list)

    @property
    def columns(self):
        """The varied columns of sweep.csv: the keys, and ``perturb.<key>`` for the factors."""
        return [k for k, _ in self.vary] + [f"perturb.{k}" for k, _ in self.perturb]

    def points(self):
        """Every point: ``(values by column, --set items, perturbation factors)``."""
        axes = [v for _, v in self.vary] + [v for _, v in self.perturb]
        n_vary = len(self.vary)
        for combo in itertools.product(*axes):
            sets = [f"{k}={v}" for (k, _), v in zip(self.vary, combo[:n_vary])]
            factors = {k: float(v) for (k, _), v in zip(self.perturb, combo[n_vary:])}
            yield dict(zip(self.columns, combo)), sets, factors

    def size(self):
        """The number of points."""
        return math.prod(len(v) for _, v in self.vary + self.perturb)


@dataclass
class PointJob:
    """One point, as a worker process or a cluster receives it (plain data only).

    Attributes
    ----------
    scene_path : str
    sets : list of str
        The user's ``--set`` items, then the point's.
    verify : bool
    perturb : dict
        Factor per model key for the forward model (needs ``verify``).
    """

    scene_path: str
    sets: list
    verify: bool = False
    perturb: dict = field(default_factory=dict)


def run_point(job):
    """Plan one point (and verify it, if asked): its row of sweep.csv without the varied columns.

    Never raises for the point's own trouble: a plan refused as posed is ``status = "refused"``,
    anything else ``"failed"``, each with its one-line reason.

    Parameters
    ----------
    job : PointJob

    Returns
    -------
    dict
    """
    from ffcontrol import api, kinds
    from ffcontrol.scene import load_scene

    t0 = time.perf_counter()
    try:
        scene = load_scene(job.scene_path, job.sets)
        kind = kinds.get(scene["scene.kind"])
        # the sweep is the parallel part: a point's own independent solves (a transport's ropes) run serially
        plan = api.plan(scene, workers=1, executor="serial")
        runtime = time.perf_counter() - t0
        row = {"status": "ok", "reason": "", "runtime_s": runtime}
        row.update(point_columns(kind, plan))
        if job.verify:
            from ffcontrol.verify import verify

            ver = verify(plan, scene)
            row["tracking_error_m"] = ver.max_error
            row["verification_passed"] = ver.passed
            if job.perturb:
                from ffcontrol.perturb import perturbed_scene, perturbed_verification

                pscene = perturbed_scene(job.scene_path, job.sets, job.perturb)
                pver = perturbed_verification(kind, plan, scene, pscene)
                row["tracking_error_perturbed_m"] = pver.max_error if pver.failure is None else float("nan")
                # how much of it is the start: the perturbed model's equilibrium against the planned one
                row["initial_offset_perturbed_m"] = pver.settings.get("initial_offset", float("nan"))
                if pver.failure is not None:
                    row["perturbed_failure"] = str(pver.failure)
    except (PlanError, TransportError, SceneError) as exc:
        row = {"status": "refused", "reason": str(exc), "runtime_s": time.perf_counter() - t0}
    except Exception as exc:  # one failing point never stops the sweep: it is a row with its reason
        row = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}", "runtime_s": time.perf_counter() - t0}
    return row


def point_columns(kind, plan):
    """The measured columns of a plan's row: actuation peaks, least tension, the limits' verdict.

    Parameters
    ----------
    kind : ffcontrol.kinds.Kind
    plan : Plan

    Returns
    -------
    dict
        ``peak_abs_<name>`` per actuation column, ``min_tension_N`` where the plan has ropes,
        ``limits_passed`` and ``limits_binding`` where the scene sets limits.
    """
    import numpy as np

    out = {f"peak_abs_{name}": float(np.abs(plan.u[:, j]).max()) for j, name in enumerate(plan.u_names)}
    tensions = [m for m in kind.limit_measures(plan) if m.key == "limits.tension_min"]
    if tensions:
        out["min_tension_N"] = float(min(np.min(m.values) for m in tensions))
    if plan.limits is not None:
        out["limits_passed"] = plan.limits.passed
        out["limits_binding"] = plan.limits.binding()
    return out


def validate(scene_path, user_sets, grid, verify):
    """Refuse a sweep whose points cannot all be read, before any plan.

    Parameters
    ----------
    scene_path : str
    user_sets : list of str
    grid : Grid
    verify : bool

    Returns
    -------
    ffcontrol.scene.Scene
        The scene at the first point.

    Raises
    ------
    InputError
        A repeated key, no point, too many points, a perturbation without ``--verify``, a value
        the scene refuses (naming the key and the point), or a perturbation the kind cannot apply.
    """
    from ffcontrol import kinds
    from ffcontrol.scene import load_scene

    keys = [k for k, _ in grid.vary]
    if len(set(keys)) != len(keys):
        raise InputError(f"--vary: a key is varied twice ({', '.join(keys)})")
    if not grid.vary and not grid.perturb:
        raise InputError("sweep: nothing to vary; give --vary KEY=V1,V2,... (or --perturb)")
    if grid.perturb and not verify:
        raise InputError("--perturb: a perturbation acts on the forward check only; add --verify")
    if grid.size() > MAX_POINTS:
        raise InputError(f"--vary: {grid.size()} points is more than {MAX_POINTS}; split the sweep")
    load_scene(scene_path, list(user_sets))  # the file and the user's own overrides, before any point
    first = None
    for values, sets, factors in grid.points():
        try:
            scene = load_scene(scene_path, list(user_sets) + sets)
        except SceneError as exc:
            point = ", ".join(f"{k}={v}" for k, v in values.items())
            raise SceneError(f"{exc} (at the point {point})") from None
        if factors:
            from ffcontrol.perturb import perturbed_scene

            perturbed_scene(scene_path, list(user_sets) + sets, factors)  # refuses unknown keys and factors
        if first is None:
            first = scene
            kinds.get(scene["scene.kind"]).refuse_plan(scene)
    return first


def run(grid, scene_path, user_sets=(), verify=False, pool=None, progress=None):
    """Every point of the grid, in order: its varied values and its measured row.

    Parameters
    ----------
    grid : Grid
    scene_path : str
    user_sets : list of str, optional
    verify : bool, optional
    pool : concurrent.futures.Executor, optional
        Where the points run (None: in this process, one after the other).
    progress : callable, optional
        ``progress(done, total, row)`` after each finished point.

    Returns
    -------
    list of dict
    """
    import concurrent.futures as cf

    points = list(grid.points())
    jobs = [PointJob(str(scene_path), list(user_sets) + sets, verify, factors) for _, sets, factors in points]
    rows = [None] * len(jobs)
    if pool is None:
        for i, job in enumerate(jobs):
            rows[i] = run_point(job)
            if progress:
                progress(i + 1, len(jobs), rows[i])
    else:
        futures = {pool.submit(run_point, job): i for i, job in enumerate(jobs)}
        for done, fut in enumerate(cf.as_completed(futures), 1):
            i = futures[fut]
            try:
                rows[i] = fut.result()
            except Exception as exc:  # a worker that died: the point failed, the sweep goes on
                rows[i] = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}", "runtime_s": float("nan")}
            if progress:
                progress(done, len(jobs), rows[i])
    return [{**values, **row} for (values, _, _), row in zip(points, rows)]


def write_csv(rows, columns, path):
    """Write sweep.csv: the varied columns, the status, then every measured column any row has.

    Parameters
    ----------
    rows : list of dict
    columns : list of str
        The varied columns, first.
    path : pathlib.Path
    """
    measured = []
    for row in rows:
        for k in row:
            if k not in columns and k not in STATUS and k not in measured:
                measured.append(k)
    header = list(columns) + list(STATUS) + measured
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header, restval="")
        w.writeheader()
        for row in rows:
            w.writerow({k: _cell(row.get(k, "")) for k in header})


def _cell(value):
    if isinstance(value, float):
        return "" if not math.isfinite(value) else repr(value)
    return value


def read_csv(path):
    """The rows of a sweep.csv, as strings.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    list of dict
    """
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def plot(rows, grid, path):
    """sweep.png: each actuation peak against the first varied column, one line per value of the second.

    Parameters
    ----------
    rows : list of dict
    grid : Grid
    path : pathlib.Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = grid.columns
    first, second = cols[0], (cols[1] if len(cols) > 1 else None)
    peaks = [k for k in dict.fromkeys(k for r in rows for k in r) if k.startswith("peak_abs_")]
    n = max(1, len(peaks))
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.2 * nrow), squeeze=False)
    xs = list(dict.fromkeys(r[first] for r in rows))
    numeric = all(_number(x) is not None for x in xs)
    position = {x: (_number(x) if numeric else i) for i, x in enumerate(xs)}
    groups = list(dict.fromkeys(r[second] for r in rows)) if second else [None]
    for ax, name in zip(axes.flat, peaks):
        for g in groups:
            sel = [r for r in rows if (second is None or r[second] == g) and r.get("status") == "ok"]
            pts = sorted((position[r[first]], r[name]) for r in sel)
            if pts:
                ax.plot(*zip(*pts), "o-", label=f"{second} = {g}" if second else None)
        ax.set_title(name.removeprefix("peak_abs_"), fontsize=9)
        ax.set_xlabel(first)
        if not numeric:
            ax.set_xticks(range(len(xs)), [str(x) for x in xs])
        ax.grid(alpha=0.3)
        if second:
            ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(peaks) :]:
        ax.set_visible(False)
    fig.suptitle("peak |actuation| of each point (refused points left out)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


class ProgressBar:
    """A one-line bar on a terminal, one line per point elsewhere (a log file, a CI job).

    Parameters
    ----------
    stream : file, optional
        Default ``sys.stdout``.
    """

    def __init__(self, stream=None):
        self.stream = stream or sys.stdout
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.failed = 0

    def __call__(self, done, total, row):
        """Report one finished point (``row`` its result)."""
        self.failed += row.get("status") != "ok"
        if self.tty:
            width = 30
            fill = round(width * done / total)
            self.stream.write(f"\r  [{'#' * fill}{'.' * (width - fill)}] {done}/{total} points, {self.failed} not ok")
            if done == total:
                self.stream.write("\n")
        else:
            self.stream.write(f"  point {done}/{total}: {row.get('status')} {row.get('reason', '')}".rstrip() + "\n")
        self.stream.flush()
