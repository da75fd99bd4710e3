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
call of the same kind.  A target timed as ``command`` is the exception: its
clock spans a whole ``python -m ffcontrol plan`` process, the interpreter's
start and every import included.

``--out`` receives ``bench.md`` (every section under its heading),
``bench.json`` (every row of every section), ``targets.csv``, ``bench.csv``,
``forward.csv`` and ``error_vs_runtime.png``; the folder is replaced as a
whole at the end.  With ``--docs FILE`` the text between the markers
``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->`` of FILE is replaced by
section NAME, and the plot is copied to ``img/`` beside FILE.

What is measured is defined in :mod:`ffcontrol.bench.cases`, measured by
:mod:`ffcontrol.bench.studies` (the plans' runs, in fresh processes through
:mod:`ffcontrol.bench.worker`) and :mod:`ffcontrol.bench.method_studies` (the
methods), tabulated by :mod:`ffcontrol.bench.tables` and
:mod:`ffcontrol.bench.method_tables`, and written by
:mod:`ffcontrol.bench.report`; :func:`main` runs them in order.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path

from ffcontrol.bench.cases import (
    ACCURACY_LEVELS,
    CASES,
    COURANT,
    DEGREE_LEVELS,
    DEGREES,
    DISCRETE_STEPS,
    MARCH,
    MEMBRANE_LEVELS,
    PLOT,
    REPEAT,
    QUICK_ACCURACY_LEVELS,
    QUICK_COURANT,
    QUICK_DEGREE_LEVELS,
    QUICK_DEGREES,
    QUICK_DISCRETE_STEPS,
    QUICK_MARCH,
    QUICK_MEMBRANE_LEVELS,
    QUICK_REPEAT,
    QUICK_SCALING,
    QUICK_SKIP,
    QUICK_STUDY,
    SCALING,
    SECTIONS,
    STUDY,
    TARGET_SECTIONS,
)
from ffcontrol.bench.method_studies import (
    run_accuracy,
    run_courant,
    run_degree,
    run_discrete,
    run_march,
    run_repeat,
    run_values,
)
from ffcontrol.bench.method_tables import (
    md_accuracy,
    md_courant,
    md_degree,
    md_discrete,
    md_march,
    md_repeat,
    md_values,
)
from ffcontrol.bench.report import _plot, _write_csv, marker_problems, replace_blocks
from ffcontrol.bench.studies import (
    machine,
    run_membrane,
    run_scaling,
    run_stability,
    run_study,
    run_targets,
    scaling,
)
from ffcontrol.bench.tables import (
    md_forward,
    md_hardware,
    md_machine,
    md_membrane,
    md_scaling,
    md_stability,
    md_study,
    md_targets,
)

__all__ = [
    "CASES",
    "QUICK_SKIP",
    "QUICK_STUDY",
    "SECTIONS",
    "check_arguments",
    "main",
    "marker_problems",
    "replace_blocks",
]


def _sections_of(args):
    return list(TARGET_SECTIONS) if args.targets_only else list(SECTIONS)


def check_arguments(args):
    """Refuse bad options before anything is measured or created.

    Parameters
    ----------
    args : argparse.Namespace
        The options of ``ffcontrol bench`` (see :func:`main`); ``repeat``, ``out``, ``docs``, ``quick`` and
        ``targets_only`` are checked.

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
        raise InputError(
            f"--docs: {docs} {problems[0]}" + (f" (and {len(problems) - 1} more sections)" if len(problems) > 1 else "")
        )


# a quick run measures the study's rows in its own process, so its caption's "fresh processes" is untrue there
QUICK_STUDY_NOTE = (
    "*Quick run: these rows were measured one after another in the bench's own process (warm imports "
    "and caches), not each in fresh processes as in a full run.*"
)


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

        phase(
            f"ffcontrol bench: targets ({args.repeat} runs per case)",
            lambda: run_targets(args.repeat, quick, work),
            "targets",
        )
        if not args.targets_only:
            phase(
                "work-precision study",
                lambda: run_study(
                    study_repeat, work, QUICK_STUDY if quick else STUDY, baselines=baselines, fresh=not quick
                ),
                "study",
                "forward",
            )
            phase(
                "run time against mesh size",
                lambda: run_scaling(study_repeat, QUICK_SCALING if quick else SCALING),
                "scaling",
            )
            phase("stability suite", run_stability, "stability")
            phase(
                "membrane",
                lambda: run_membrane(
                    study_repeat, QUICK_MEMBRANE_LEVELS if quick else MEMBRANE_LEVELS, data["targets"], work
                ),
                "membrane",
                "membrane_forward",
            )
            phase(
                "discrete examples",
                lambda: run_discrete(QUICK_DISCRETE_STEPS if quick else DISCRETE_STEPS),
                "discrete_routes",
                "discrete_forward",
            )
            phase("linear solves", lambda: run_march(args.repeat, QUICK_MARCH if quick else MARCH), "march")
            phase(
                "repeat plans",
                lambda: run_repeat(1 if quick else study_repeat, QUICK_REPEAT if quick else REPEAT, fresh=not quick),
                "repeat",
            )
            phase(
                "accuracy of the bar",
                lambda: run_accuracy(QUICK_ACCURACY_LEVELS if quick else ACCURACY_LEVELS),
                "accuracy",
            )
            phase("reverse Courant condition", lambda: run_courant(QUICK_COURANT if quick else COURANT), "courant")
            phase(
                "elements of higher degree",
                lambda: run_degree(*((QUICK_DEGREES, QUICK_DEGREE_LEVELS) if quick else (DEGREES, DEGREE_LEVELS))),
                "degree",
            )
            phase("other measured values", run_values, "equilibria", "unknown_counts")
        data["machine"]["run_s"] = time.perf_counter() - t_run

        def blocks(image):
            out = {
                "machine": md_machine(data["machine"]),
                "targets": md_targets(data["targets"], args.repeat),
                "hardware": md_hardware(data["targets"], data["machine"]),
            }
            if not args.targets_only:
                out.update(
                    {
                        "work-precision": ([QUICK_STUDY_NOTE, ""] if quick else [])
                        + md_study(data["study"], study_repeat, image, baselines),
                        "scaling": md_scaling(scaling(data["scaling"] or data["study"]), data["scaling"], study_repeat),
                        "stability": md_stability(data["stability"]),
                        "forward": md_forward(data["forward"], study_repeat),
                        "membrane-solve": md_membrane(data["membrane"], data["membrane_forward"], study_repeat),
                        "discrete": md_discrete(data["discrete_routes"], data["discrete_forward"]),
                        "march": md_march(data["march"], args.repeat),
                        "repeat": md_repeat(data["repeat"], 1 if quick else study_repeat),
                        "accuracy": md_accuracy(data["accuracy"]),
                        "courant": md_courant(data["courant"]),
                        "degree": md_degree(data["degree"]),
                        "values": md_values(data["equilibria"], data["unknown_counts"]),
                    }
                )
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
    print(
        f"targets: {len(data['targets']) - len(missed)} of {len(data['targets'])} met"
        + (f"; missed: {', '.join(missed)}" if missed else "")
    )
    print(f"bench run time {data['machine']['run_s'] / 60:.1f} min")
    return 0
