"""The ``ffcontrol`` command line: plan, check, simulate, examples, bench, diagnose, baseline.

Exit codes:

* 0 — done;
* 1 — internal error, a bug of ffcontrol (please report it);
* 2 — invalid input: a scene value, an option or an output path (nothing written);
* 3 — the problem cannot be planned as posed: causality, slack rope, Newton failure,
  memory, or a forward simulation that cannot run (nothing written);
* 4 — planned, but the forward verification missed its tolerance or diverged (the
  results are written as evidence, with ``"passed": false``).

Errors are one line on stderr.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys

from pathlib import Path

import numpy as np

from ffcontrol.scene import examples_dir

EXIT_INTERNAL, EXIT_INPUT, EXIT_PLAN, EXIT_VERIFY = 1, 2, 3, 4


def _out_dir(args, scene):
    return Path(args.out) if args.out else Path("results") / scene["scene.name"]


def _checked_out_dir(args, scene):
    """The results folder, refused before any work if it cannot take the results whole."""
    from ffcontrol.output import check_destination
    out = _out_dir(args, scene)
    check_destination(out, "--out" if args.out else "results folder")
    return out


def _verify_and_write(result, scene, args):
    """Verify the plan if asked (by the flag or the scene), then write its files; returns their paths.

    A forward simulation that cannot run to the end is a failed verification, not a failed plan:
    the plan is written with ``passed: false`` and the reason.
    """
    from ffcontrol.results import write_results
    if args.verify or scene["output.verify"]:
        from ffcontrol.verify import Verification, tolerance, verify
        try:
            result.verification = verify(result, scene)
        except RuntimeError as exc:
            result.verification = Verification.failed(exc).judge(tolerance(result.kind, scene))
    return write_results(result, _out_dir(args, scene), plots=args.plots or scene["output.plots"],
                         snapshots=scene.get("output.snapshots") or 9,
                         animate=args.animate or bool(scene.get("output.animate")))


def _verification_line(ver):
    """The verdict printed after the tracking errors: passed, or why not."""
    if ver.failure is not None:
        return f"  verification FAILED: the forward simulation could not finish: {ver.failure}"
    state = "passed" if ver.passed else "FAILED"
    size = (f"{100 * ver.max_error / ver.scale:.3g} % of the {ver.scale:.4g} m {ver.relative_to}" if ver.scale > 0
            else f"{ver.max_error:.3e} m")
    return (f"  verification {state}: max tracking error {size} (tolerance {100 * ver.tolerance:.3g} %)"
            + ("" if ver.stopped_at is None else f"; diverged, stopped at t = {ver.stopped_at:.4g} s"))


def _finish(result, written):
    """Print the written files and the verdict; the exit code (4 if the verification failed)."""
    ver = result.verification
    if ver is not None:
        print(_verification_line(ver))
    for f in written:
        print(f"  wrote {f}")
    if ver is not None and ver.passed is False:
        folder = written[0].parent if written else "the result folder"
        print(f"ffcontrol: verification failed: {ver.verdict()}; the results in {folder} say passed = false",
              file=sys.stderr)
        return EXIT_VERIFY
    return 0


def _cmd_plan(args):
    from ffcontrol import kinds
    from ffcontrol.memory import require_fits
    from ffcontrol.scene import load_scene
    scene = load_scene(args.scene, args.set)
    kind = kinds.get(scene["scene.kind"])
    kind.refuse_plan(scene)
    # a destination that cannot take the results is refused before anything is planned
    _checked_out_dir(args, scene)
    require_fits(scene, out=sys.stdout, workers=args.workers, executor=args.executor)   # before anything is built
    if args.animate or scene.get("output.animate"):
        kind.refuse_animation()
    result = kind.plan(scene, workers=args.workers, executor=args.executor)
    written = _verify_and_write(result, scene, args)
    for line in kind.report(result, scene):
        print(line)
    ver = result.verification
    if ver is not None and ver.failure is None:
        for line in kind.verification_report(result, ver):
            print(line)
    return _finish(result, written)


def _cmd_check(args):
    from ffcontrol import kinds
    from ffcontrol.memory import require_fits
    from ffcontrol.scene import load_scene
    scene = load_scene(args.scene, args.set)
    kind = kinds.get(scene["scene.kind"])
    kind.refuse_plan(scene)
    # memory from the mesh sizes alone: what cannot fit is refused before anything is built
    est = require_fits(scene, out=sys.stdout)
    for line in kind.check(scene, est):
        print(line)
    return 0


def _cmd_simulate(args):
    from ffcontrol.scene import load_scene
    from ffcontrol.simulate import simulate, write_simulation
    scene = load_scene(args.scene, args.set)
    out = _checked_out_dir(args, scene)
    try:
        sim = simulate(scene)
    except RuntimeError as exc:
        print(f"ffcontrol: simulation failed: {exc}", file=sys.stderr)
        return EXIT_PLAN
    written = write_simulation(sim, out)
    sm = sim.summary()
    drift = sm["max_relative_energy_drift"]
    drift_text = (f"its largest relative drift {drift:.2e}" if drift is not None
                  else f"its largest change {sm['max_energy_drift']:.2e} J")
    slack = sm["slack"]
    slack_text = (f"the rope goes slack (stretch <= 1; the chain's law then pushes, a real rope would not) "
                  f"first at t = {slack['first_t']:.4g} s and for {100 * slack['fraction_of_time']:.1f} % of the "
                  "time" if slack["occurs"] else "the rope stays taut")
    print(f"{scene['scene.name']}: body {sm['body_mass']:g} kg on a rope of {sm['elements']} segments "
          f"(equilibrium length {sm['equilibrium_length']:.4g} m), {sm['steps']} steps of {sm['time_step_s']:.3g} s "
          f"in {sm['runtime_s']:.3f} s; total energy at the start {sm['energy_start']:.4g} J above the "
          f"equilibrium, {drift_text}; rope stretch {sm['min_stretch']['value']:.4g} .. {sm['max_stretch']:.4g}, "
          f"{slack_text}; the body moves up to {sm['max_body_displacement']:.4g} m.")
    for f in written:
        print(f"  wrote {f}")
    return 0


def _cmd_examples(args):
    folder = examples_dir()
    files = sorted(folder.glob("*.toml"))
    if args.copy:
        dest = Path(args.copy)
        dest.mkdir(parents=True, exist_ok=True)
        for f in files:
            shutil.copy(f, dest / f.name)
        print(f"copied {len(files)} example scenes to {dest}")
        return 0
    import tomllib
    for f in files:
        desc = tomllib.loads(f.read_text()).get("scene", {}).get("description", "")
        print(f"{f}\n    {desc}")
    return 0


def _cmd_diagnose(args):
    """Tab. 3.1 class, index, zeros and internal dynamics of the semi-discrete bar (thesis Ch. 3)."""
    import json
    from ffcontrol.output import check_file_destination, write_text_atomic
    from flexible.sequential.diagnostics import DISCRETISATIONS, diagnose_bar
    if args.json:
        check_file_destination(args.json, "--json")
    if args.carriage is not None:
        from flexible.sequential.diagnostics import diagnose
        from multibody.carriage import carriage_matrices
        d = diagnose(*carriage_matrices(args.carriage)).summary()
        zeros = ", ".join(f"{z.real:.4g}{z.imag:+.4g}j" for z in d["zeros"]) or "none"
        print(f"oscillator on a carriage (Ex. 3.15), spring inclined by {args.carriage:g} rad: |H M^-1 B^T| = "
              f"{d['norm_P']:.4g}, {d['realisation']}, index {d['index']}, internal dynamics "
              f"{d['internal_dynamics']} (zeros: {zeros})")
        return 0
    if args.crane:
        from multibody.crane import flat_inverse, realisation
        order = flat_inverse()[1]
        for coords in ("redundant", "generalised"):
            rank, kind = realisation(coords)
            print(f"overhead crane (Ex. 3.17), {coords} coordinates: rank(H M^-1 B^T) = {rank} of 2, {kind}, "
                  f"index {order + 1} (its flat inverse uses the load path's derivatives up to order {order})"
                  + ("; 3 after the minimal extension of Ex. 3.22" if coords == "redundant" else ""))
        return 0
    kinds = DISCRETISATIONS if args.discretisation == "all" else (args.discretisation,)
    rows = []
    print("semi-discrete linear bar (EA = rhoA = L = 1), force at s = 0, displacement at s = L prescribed")
    print(f"{'discretisation':>14s} {'p':>3s} {'|H M^-1 B^T|':>13s} {'realisation':>11s} {'index':>5s} "
          f"{'internal dynamics':>17s}  largest real part of a zero")
    for kind in kinds:
        for p in range(2 if kind == "trigonometric" else 1, args.elements + 1):
            d = diagnose_bar(p, kind).summary()
            rows.append({"discretisation": kind, "p": p, **{k: v for k, v in d.items() if k != "zeros"},
                         "zeros": [[z.real, z.imag] for z in d["zeros"]]})
            mz = "-" if d["max_real_zero"] is None else f"{d['max_real_zero']:.4g}"
            print(f"{kind:>14s} {p:3d} {d['norm_P']:13.3e} {d['realisation']:>11s} {d['index']:5d} "
                  f"{d['internal_dynamics']:>17s}  {mz}")
    if args.json:
        write_text_atomic(args.json, json.dumps(rows, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


def _relative_error(u, ref):
    """Largest deviation of an actuation from the reference over the time nodes it reached, relative to
    the reference's largest force (NaN if it reached none)."""
    dev = np.abs(np.asarray(u, float) - ref)
    return float(np.nanmax(dev)) / np.abs(ref).max() if np.any(np.isfinite(dev)) else float("nan")


def _cmd_baseline(args):
    """The sequential routes on a bar scene, against (2.22), or on a string scene, against the space-time
    plan (thesis Ch. 3); with --verify every actuation is driven through the Exudyn verifier."""
    import time as _time
    from ffcontrol.baselines import bar_problem, is_bar, run, string_problem
    from ffcontrol.planner import plan
    from ffcontrol.scene import load_scene
    from flexible.sequential.dae import SequentialError
    scene = load_scene(args.scene, args.set)
    bar = is_bar(scene)
    t0 = _time.perf_counter()
    if bar:
        _, t, _, reference = bar_problem(scene)
        ref = plan(scene)
        problem = None
        print(f"{scene['scene.name']}: bar of {scene['rope.elements']} elements, {len(t) - 1} time steps; error "
              f"against (2.22), relative to its largest force")
        print(f"  space-time FEM ({ref.stats['method']}): "
              f"{_relative_error(ref.u[:, 0], reference):.3e} in {_time.perf_counter() - t0:.3f} s")
        kinds = ("consistent", "trigonometric", "lumped")
    else:
        problem = string_problem(scene)
        ref = problem[1]
        reference = ref.u
        print(f"{scene['scene.name']}: string (d = {scene.dim}, {scene['rope.law']}) of {scene['rope.elements']} "
              f"elements, {len(ref.t) - 1} time steps; error against the space-time plan "
              f"({ref.stats['method']}, {_time.perf_counter() - t0:.3f} s) on the same mesh, relative to its "
              f"largest force")
        kinds = ("consistent",)
    runs = []       # (label, actuation or None, info)
    for kind in kinds:
        label = f"sequential DAE, {kind} {'basis' if kind == 'trigonometric' else 'mass'}"
        try:
            u, _, info = run(scene, "sequential", kind, problem=problem)
        except SequentialError as exc:
            print(f"  {label}: refused: {exc}")
            runs.append((label, None, {"refused": str(exc)}))
            continue
        if info["blew_up_at"] is not None:
            how = f", runs away at t = {info['blew_up_at']:.3g} s"
        elif info.get("failed"):
            how = f", {info['integrator']}"
        else:
            how = ""
        err = _relative_error(u, reference)
        print(f"  {label}: " + ("no actuation" if np.isnan(err) else f"{err:.3e}") +
              f" in {info['runtime_s']:.3f} s{how}")
        runs.append((label, u, info))
    if args.ocp:
        u, _, info = run(scene, "ocp", problem=problem)
        label = "optimal control (IPOPT, consistent mass)"
        print(f"  {label}: {_relative_error(u, reference):.3e} in {info['runtime_s']:.3f} s, tracking error "
              f"{info['tracking_error']:.2e} m ({info['status']})")
        runs.append((label, u, info))
    if args.verify:
        _verify_baselines(scene, ref, runs)
    return 0


def _verify_baselines(scene, ref, runs):
    """Drive the Exudyn verifier with the space-time plan's actuation and with every baseline's."""
    import dataclasses
    from ffcontrol.planner import PlanError
    from ffcontrol.verify import verify_rope
    try:
        ver = verify_rope(ref, scene)
    except RuntimeError as exc:
        raise PlanError(f"verification failed: {exc}") from None
    print(f"verification (Exudyn, {ver.settings['elements']} segments, {ver.settings['steps']} steps): max "
          f"tracking error of s = L")
    print(f"  space-time FEM: {ver.max_error:.3e} m")
    for label, u, info in runs:
        if u is None:
            print(f"  {label}: not verifiable: refused")
            continue
        u = np.asarray(u, float).reshape(ref.u.shape)
        if not np.all(np.isfinite(u)):
            if info.get("blew_up_at") is not None:
                why = f"ran away at t = {info['blew_up_at']:.3g} s"
            else:
                why = f"no actuation to the end of the window ({info.get('integrator', 'not finite')})"
            print(f"  {label}: not verifiable: {why}")
            continue
        try:
            v = verify_rope(dataclasses.replace(ref, u=u, verification=None), scene)
        except RuntimeError as exc:      # the forward simulation itself diverged
            print(f"  {label}: the forward simulation failed: {exc}")
            continue
        print(f"  {label}: {v.max_error:.3e} m")


def _cmd_bench(args):
    from ffcontrol.bench import main as bench_main
    return bench_main(args)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose refusals are one line, ``ffcontrol: invalid input: OPTION: why``, exit 2.

    (argparse prints its usage before the error; the subcommands' parsers are of this class too.)
    """

    def error(self, message):
        message = re.sub(r"^argument ([^:/ ]+)(?:/[^: ]+)*: ", r"\1: ", message)
        self.exit(EXIT_INPUT, f"ffcontrol: invalid input: {message}\n")


def _integer(minimum, maximum=None):
    """argparse type: an integer in [minimum, maximum]; the parser names the option."""
    def integer(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer (got {text!r})") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum} (got {value})")
        if maximum is not None and value > maximum:
            raise argparse.ArgumentTypeError(f"must be <= {maximum} (got {value})")
        return value
    return integer


def _angle(text):
    """argparse type of ``diagnose --carriage``: the range of ``carriage.angle``, [0, pi/2]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number (got {text!r})") from None
    if not 0 <= value <= np.pi / 2:
        raise argparse.ArgumentTypeError(f"must be an angle in [0, pi/2] rad (got {text})")
    return value


def _executor_option(text):
    """argparse type of ``--executor``: what ``solver.executor`` accepts, checked the same way."""
    from ffcontrol.executors import executor_problem
    problem = executor_problem(text)
    if problem is not None:
        raise argparse.ArgumentTypeError(problem)
    return text


# diagnose: from 41 elements on the controllability matrices of the bar overflow double precision; 30 keeps a margin
MAX_DIAGNOSE_ELEMENTS = 30


def build_parser():
    p = _Parser(prog="ffcontrol", description="Feedforward control of flexible systems by "
                "space-time finite elements.")
    sub = p.add_subparsers(dest="command", required=True)
    pp = sub.add_parser("plan", help="solve a scene and write results")
    pp.add_argument("scene")
    pp.add_argument("--out", help="result directory (default results/<scene name>)")
    pp.add_argument("--plots", action="store_true", help="write PNG plots")
    pp.add_argument("--verify", action="store_true",
                    help="prove the plan by an Exudyn forward simulation; writes verification.npz")
    pp.add_argument("--animate", action="store_true", help="write animation.html (self-contained, offline)")
    pp.add_argument("--workers", type=_integer(1), help="parallel rope solves of a transport scene, >= 1 "
                    "(solver.workers)")
    pp.add_argument("--executor", type=_executor_option, help="serial, process, dask://HOST:PORT or the path of a "
                    "dask scheduler file (solver.executor)")
    pp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scene value by its dotted key (repeatable)")
    pp.set_defaults(func=_cmd_plan)
    pc = sub.add_parser("check", help="validate a scene; print wave speeds, travel time, unknowns")
    pc.add_argument("scene")
    pc.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    pc.set_defaults(func=_cmd_check)
    ps = sub.add_parser("simulate", help="simulate a pendulum scene forward in Exudyn; writes simulation.npz "
                        "and summary.json")
    ps.add_argument("scene")
    ps.add_argument("--out", help="result directory (default results/<scene name>)")
    ps.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scene value by its dotted key (repeatable)")
    ps.set_defaults(func=_cmd_simulate)
    pe = sub.add_parser("examples", help="list (or copy) the example scenes")
    pe.add_argument("--copy", metavar="DIR", help="copy the example scenes into DIR")
    pe.set_defaults(func=_cmd_examples)
    pd = sub.add_parser("diagnose", help="why the sequential route fails: realisation class, index and internal "
                        "dynamics of semi-discrete bars (thesis Ch. 3)")
    pd.add_argument("--discretisation", default="all", choices=("all", "lumped", "consistent", "trigonometric"))
    pd.add_argument("--elements", type=_integer(1, MAX_DIAGNOSE_ELEMENTS), default=6,
                    help=f"largest number of elements / basis functions, 1..{MAX_DIAGNOSE_ELEMENTS}")
    pd.add_argument("--json", help="also write the table as JSON")
    pd.add_argument("--crane", action="store_true", help="instead: the overhead crane of Ex. 3.17")
    pd.add_argument("--carriage", type=_angle, metavar="ANGLE",
                    help="instead: the oscillator on a carriage of Ex. 3.15 with the spring inclined by ANGLE [rad], "
                    "0..pi/2")
    pd.set_defaults(func=_cmd_diagnose)
    pl = sub.add_parser("baseline", help="the sequential routes (semi-discrete DAE, optimal control) on a bar "
                        "scene, against (2.22) and the space-time plan, or on a string scene, against the "
                        "space-time plan")
    pl.add_argument("scene")
    pl.add_argument("--ocp", action="store_true", help="also the optimal-control baseline (IPOPT; slow on fine meshes)")
    pl.add_argument("--verify", action="store_true", help="drive the Exudyn verifier with the space-time plan's and "
                    "every baseline's actuation; print their tracking errors")
    pl.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    pl.set_defaults(func=_cmd_baseline)
    pb = sub.add_parser("bench", help="measure every table of docs/performance.md: performance targets (reported "
                        "as met or missed, exit code 0 either way), work-precision, accuracy and solver studies; "
                        "writes bench.md, bench.json, targets.csv, bench.csv, forward.csv and error_vs_runtime.png")
    pb.add_argument("--repeat", type=_integer(1), default=5, help="runs per target case, >= 1 (median reported; the "
                    "studies use at most 3)")
    pb.add_argument("--out", default="bench", help="output folder, replaced as a whole (default ./bench)")
    pb.add_argument("--targets-only", action="store_true", help="only the target cases, no studies")
    pb.add_argument("--quick", action="store_true", help="every study on coarse meshes, targets without the membrane "
                    "(a first look, and the tests)")
    pb.add_argument("--methods", choices=("all", "ffcontrol"), default="all",
                    help="all (default): the sequential baselines (semi-discrete DAE, optimal control) join the bar "
                    "in the work-precision study; ffcontrol: only ffcontrol's solvers (shorter)")
    pb.add_argument("--docs", metavar="FILE", help="also replace the text between the <!-- bench:NAME --> and "
                    "<!-- /bench:NAME --> markers of FILE (e.g. docs/performance.md) by this run's sections, and copy "
                    "the plot to img/ beside FILE; a full run only")
    pb.set_defaults(func=_cmd_bench)
    return p


def main(argv=None):
    """Run one command; returns its exit code (see the module docstring)."""
    from ffcontrol.errors import InputError
    from ffcontrol.errors import SceneError
    from ffcontrol.planner import PlanError
    from ffcontrol.cascade import TransportError
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except SceneError as exc:
        print(f"ffcontrol: scene error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except InputError as exc:
        print(f"ffcontrol: invalid input: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except (PlanError, TransportError) as exc:
        print(f"ffcontrol: cannot plan: {exc}", file=sys.stderr)
        return EXIT_PLAN
    except BrokenPipeError:        # the reader went away (`ffcontrol examples | head`): nothing to report
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("ffcontrol: interrupted; nothing written", file=sys.stderr)
        return 130
    except Exception as exc:       # a bug of ffcontrol, not the user's input
        import traceback
        where = traceback.extract_tb(exc.__traceback__)[-1]
        print(f"ffcontrol: internal error: {type(exc).__name__}: {exc} (at {Path(where.filename).name}:"
              f"{where.lineno}); this is a bug, please report it with the scene and the command; "
              f"FFCONTROL_DEBUG=1 shows the traceback", file=sys.stderr)
        if os.environ.get("FFCONTROL_DEBUG"):
            traceback.print_exc()
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
