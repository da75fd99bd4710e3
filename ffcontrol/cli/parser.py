"""The options of every ``ffcontrol`` command, and the argparse types that check them."""

from __future__ import annotations

import argparse
import re

from ffcontrol.cli import EXIT_INPUT
from ffcontrol.cli.baseline import baseline_command
from ffcontrol.cli.bench import bench_command
from ffcontrol.cli.diagnose import diagnose_command
from ffcontrol.cli.examples import examples_command
from ffcontrol.cli.fastest import fastest_command
from ffcontrol.cli.plan import check_command, plan_command
from ffcontrol.cli.simulate import simulate_command
from ffcontrol.cli.sweep import sweep_command

# diagnose: from 41 elements on the controllability matrices of the bar overflow double precision; 30 keeps a margin
MAX_DIAGNOSE_ELEMENTS = 30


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
    import numpy as np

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


def build_parser():
    """The parser of the ``ffcontrol`` command line.

    Returns
    -------
    argparse.ArgumentParser
        One subcommand per command; each sets ``func``, the command to call with the parsed
        arguments, which returns the exit code.  A refused option exits with code 2 and one line.
    """
    p = _Parser(prog="ffcontrol", description="Feedforward control of flexible systems by space-time finite elements.")
    sub = p.add_subparsers(dest="command", required=True)
    pp = sub.add_parser("plan", help="solve a scene and write results")
    pp.add_argument("scene")
    pp.add_argument("--out", help="result directory (default results/<scene name>)")
    pp.add_argument("--plots", action="store_true", help="write PNG plots")
    pp.add_argument(
        "--verify", action="store_true", help="prove the plan by an Exudyn forward simulation; writes verification.npz"
    )
    pp.add_argument("--animate", action="store_true", help="write animation.html (self-contained, offline)")
    pp.add_argument(
        "--perturb",
        action="append",
        default=[],
        metavar="KEY=FACTOR",
        help="with --verify: also drive a forward model whose parameter KEY is multiplied by FACTOR "
        "(repeatable; the plan stays nominal); its tracking error joins the summary",
    )
    pp.add_argument(
        "--keep-infeasible",
        action="store_true",
        help="write a plan that violates a limit of the scene's [limits] anyway (summary.json says "
        "limits.passed = false; the exit code is still 3)",
    )
    pp.add_argument(
        "--workers", type=_integer(1), help="parallel rope solves of a transport scene, >= 1 (solver.workers)"
    )
    pp.add_argument(
        "--executor",
        type=_executor_option,
        help="serial, process, dask://HOST:PORT or the path of a dask scheduler file (solver.executor)",
    )
    pp.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scene value by its dotted key (repeatable)",
    )
    pp.set_defaults(func=plan_command)
    pf = sub.add_parser(
        "fastest",
        help="the shortest motion duration at which every limit of [limits] holds (to 1 %%), and its plan",
    )
    pf.add_argument("scene")
    pf.add_argument("--out", help="result directory (default results/<scene name>)")
    pf.add_argument("--plots", action="store_true", help="write PNG plots of the plan found")
    pf.add_argument("--verify", action="store_true", help="prove the plan found by an Exudyn forward simulation")
    pf.add_argument("--animate", action="store_true", help="write animation.html of the plan found")
    pf.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a scene value (repeatable)"
    )
    pf.set_defaults(func=fastest_command)
    pw = sub.add_parser(
        "sweep",
        help="plan a grid of scene values in parallel; writes sweep.csv (one row per point) and sweep.png",
    )
    pw.add_argument("scene")
    pw.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="KEY=V1,V2,...",
        help="a scene key and its values (repeatable: the grid is every combination, the first varying slowest)",
    )
    pw.add_argument(
        "--perturb",
        action="append",
        default=[],
        metavar="KEY=F1,F2,...",
        help="with --verify: factors of a model parameter of the forward check only (repeatable, part of the grid)",
    )
    pw.add_argument("--verify", action="store_true", help="verify every point by an Exudyn forward simulation")
    pw.add_argument(
        "--executor",
        type=_executor_option,
        help="process (default: a pool of --workers processes), serial, dask://HOST:PORT or a dask scheduler file",
    )
    pw.add_argument("--workers", type=_integer(1), help="points at once in the process pool (default: the CPU count)")
    pw.add_argument("--out", help="result directory (default results/<scene name>_sweep)")
    pw.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a scene value (repeatable)"
    )
    pw.set_defaults(func=sweep_command)
    pc = sub.add_parser("check", help="validate a scene; print wave speeds, travel time, unknowns")
    pc.add_argument("scene")
    pc.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    pc.set_defaults(func=check_command)
    ps = sub.add_parser(
        "simulate", help="simulate a pendulum scene forward in Exudyn; writes simulation.npz and summary.json"
    )
    ps.add_argument("scene")
    ps.add_argument("--out", help="result directory (default results/<scene name>)")
    ps.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scene value by its dotted key (repeatable)",
    )
    ps.set_defaults(func=simulate_command)
    pe = sub.add_parser("examples", help="list (or copy) the example scenes")
    pe.add_argument("--copy", metavar="DIR", help="copy the example scenes into DIR")
    pe.set_defaults(func=examples_command)
    pd = sub.add_parser(
        "diagnose",
        help="why the sequential route fails: realisation class, index and internal "
        "dynamics of semi-discrete bars (thesis Ch. 3)",
    )
    pd.add_argument("--discretisation", default="all", choices=("all", "lumped", "consistent", "trigonometric"))
    pd.add_argument(
        "--elements",
        type=_integer(1, MAX_DIAGNOSE_ELEMENTS),
        default=6,
        help=f"largest number of elements / basis functions, 1..{MAX_DIAGNOSE_ELEMENTS}",
    )
    pd.add_argument("--json", help="also write the table as JSON")
    pd.add_argument("--crane", action="store_true", help="instead: the overhead crane of Ex. 3.17")
    pd.add_argument(
        "--carriage",
        type=_angle,
        metavar="ANGLE",
        help="instead: the oscillator on a carriage of Ex. 3.15 with the spring inclined by ANGLE [rad], 0..pi/2",
    )
    pd.set_defaults(func=diagnose_command)
    pl = sub.add_parser(
        "baseline",
        help="the sequential routes (semi-discrete DAE, optimal control) on a bar "
        "scene, against (2.22) and the space-time plan, or on a string scene, against the "
        "space-time plan",
    )
    pl.add_argument("scene")
    pl.add_argument("--ocp", action="store_true", help="also the optimal-control baseline (IPOPT; slow on fine meshes)")
    pl.add_argument(
        "--galerkin",
        action="store_true",
        help="also the Galerkin methods in time on the same semi-discrete DAE: continuous (Rem. 4.21) and "
        "discontinuous with the backward servo flux (Rem. 4.22)",
    )
    pl.add_argument(
        "--degree",
        type=_integer(1, 8),
        default=3,
        metavar="K",
        help="polynomial degree of the discontinuous Galerkin method (default 3, the DAE's index)",
    )
    pl.add_argument(
        "--verify",
        action="store_true",
        help="drive the Exudyn verifier with the space-time plan's and "
        "every baseline's actuation; print their tracking errors",
    )
    pl.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    pl.set_defaults(func=baseline_command)
    pb = sub.add_parser(
        "bench",
        help="measure every table of docs/performance.md: performance targets (reported "
        "as met or missed, exit code 0 either way), work-precision, accuracy and solver studies; "
        "writes bench.md, bench.json, targets.csv, bench.csv, forward.csv and error_vs_runtime.png",
    )
    pb.add_argument(
        "--repeat",
        type=_integer(1),
        default=5,
        help="runs per target case, >= 1 (median reported; the studies use at most 3)",
    )
    pb.add_argument("--out", default="bench", help="output folder, replaced as a whole (default ./bench)")
    pb.add_argument("--targets-only", action="store_true", help="only the target cases, no studies")
    pb.add_argument(
        "--quick",
        action="store_true",
        help="every study on coarse meshes, targets without the membrane (a first look, and the tests)",
    )
    pb.add_argument(
        "--methods",
        choices=("all", "ffcontrol"),
        default="all",
        help="all (default): the sequential baselines (semi-discrete DAE, optimal control) join the bar "
        "in the work-precision study; ffcontrol: only ffcontrol's solvers (shorter)",
    )
    pb.add_argument(
        "--docs",
        metavar="FILE",
        help="also replace the text between the <!-- bench:NAME --> and "
        "<!-- /bench:NAME --> markers of FILE (e.g. docs/performance.md) by this run's sections, and copy "
        "the plot to img/ beside FILE; a full run only",
    )
    pb.set_defaults(func=bench_command)
    return p
