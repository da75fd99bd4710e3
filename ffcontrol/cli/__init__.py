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

Each command lives in a module of this package named after it; :func:`build_parser`
(:mod:`ffcontrol.cli.parser`) ties them to their options.  A command imports what it needs
when it runs, so that a command that computes nothing loads no numerics.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ffcontrol.scene import examples_dir

EXIT_INTERNAL, EXIT_INPUT, EXIT_PLAN, EXIT_VERIFY = 1, 2, 3, 4

# the commands' modules import the exit codes from this package, so the parser comes after them
from ffcontrol.cli.parser import build_parser  # noqa: E402

__all__ = ["EXIT_INPUT", "EXIT_INTERNAL", "EXIT_PLAN", "EXIT_VERIFY", "build_parser", "examples_dir", "main"]


def main(argv=None):
    """Run one command.

    Parameters
    ----------
    argv : list of str, optional
        The command line without the program name; ``sys.argv[1:]`` if left out.

    Returns
    -------
    int
        The exit code (see the module docstring).
    """
    # the error classes come from ffcontrol.errors: the planner and the transport load when a command needs them
    from ffcontrol.errors import InputError, PlanError, SceneError, TransportError

    args = build_parser().parse_args(argv)
    if os.environ.get("FFCONTROL_COMPILE"):  # checked before any work (and only when set: it loads numerics)
        from flexible.models.native import CompileModeError, mode

        try:
            mode()
        except CompileModeError as exc:
            print(f"ffcontrol: invalid input: {exc}", file=sys.stderr)
            return EXIT_INPUT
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
    except BrokenPipeError:  # the reader went away (`ffcontrol examples | head`): nothing to report
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("ffcontrol: interrupted; nothing written", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug of ffcontrol, not the user's input
        import traceback

        where = traceback.extract_tb(exc.__traceback__)[-1]
        print(
            f"ffcontrol: internal error: {type(exc).__name__}: {exc} (at {Path(where.filename).name}:"
            f"{where.lineno}); this is a bug, please report it with the scene and the command; "
            f"FFCONTROL_DEBUG=1 shows the traceback",
            file=sys.stderr,
        )
        if os.environ.get("FFCONTROL_DEBUG"):
            traceback.print_exc()
        return EXIT_INTERNAL
