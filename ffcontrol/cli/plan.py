"""``ffcontrol plan`` and ``ffcontrol check``, and what a planning command does with its results:
the results folder, the verification, the written files and the verdict's exit code.

Both commands ask the scene's kind (:mod:`ffcontrol.kinds`) what to refuse, how to plan and what to
report; nothing here depends on which kind a scene is.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ffcontrol.cli import EXIT_PLAN, EXIT_VERIFY


def _out_dir(args, scene):
    return Path(args.out) if args.out else Path("results") / scene["scene.name"]


def checked_out_dir(args, scene):
    """The results folder, refused before any work if it cannot take the results whole.

    Parameters
    ----------
    args : argparse.Namespace
        The command's options; ``args.out`` is the folder asked for, or None for
        ``results/<scene name>``.
    scene : ffcontrol.scene.Scene

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ffcontrol.errors.InputError
        The folder is a file, lies under a file, holds files ffcontrol did not write, or cannot be
        written.
    """
    from ffcontrol.output import check_destination

    out = _out_dir(args, scene)
    check_destination(out, "--out" if args.out else "results folder")
    return out


def _perturbed_scene(args, scene):
    """The scene of ``--perturb`` (None without it), refused with one line if it cannot be made."""
    perturb = getattr(args, "perturb", None)
    if not perturb:
        return None
    from ffcontrol.errors import InputError
    from ffcontrol.perturb import parse_factor, perturbed_scene

    if not (args.verify or scene["output.verify"]):
        raise InputError("--perturb: a perturbation acts on the forward check only; add --verify")
    factors = dict(parse_factor(p) for p in perturb)
    return factors, perturbed_scene(args.scene, args.set, factors)


def _verify_and_write(result, scene, args, perturbed=None):
    """Verify the plan if asked (by the flag or the scene), then write its files; returns their paths.

    A forward simulation that cannot run to the end is a failed verification, not a failed plan:
    the plan is written with ``passed: false`` and the reason.  ``perturbed`` (factors and scene of
    ``--perturb``) adds the forward check on the perturbed model.
    """
    from ffcontrol.results import write_results

    if args.verify or scene["output.verify"]:
        from ffcontrol.verify import Verification, tolerance, verify

        try:
            result.verification = verify(result, scene)
        except RuntimeError as exc:
            result.verification = Verification.failed(exc).judge(tolerance(result.kind, scene))
        if perturbed is not None:
            from ffcontrol import kinds
            from ffcontrol.perturb import Perturbation, perturbed_verification

            factors, pscene = perturbed
            kind = kinds.of(result)
            values = {k: pscene[k] for k in factors}
            result.perturbed = Perturbation(factors, values, perturbed_verification(kind, result, scene, pscene))
    return write_results(
        result,
        _out_dir(args, scene),
        plots=args.plots or scene["output.plots"],
        snapshots=scene.get("output.snapshots") or 9,
        animate=args.animate or bool(scene.get("output.animate")),
    )


def _verification_line(ver):
    """The verdict printed after the tracking errors: passed, or why not."""
    if ver.failure is not None:
        return f"  verification FAILED: the forward simulation could not finish: {ver.failure}"
    state = "passed" if ver.passed else "FAILED"
    size = (
        f"{100 * ver.max_error / ver.scale:.3g} % of the {ver.scale:.4g} m {ver.relative_to}"
        if ver.scale > 0
        else f"{ver.max_error:.3e} m"
    )
    return f"  verification {state}: max tracking error {size} (tolerance {100 * ver.tolerance:.3g} %)" + (
        "" if ver.stopped_at is None else f"; diverged, stopped at t = {ver.stopped_at:.4g} s"
    )


def _finish(result, written):
    """Print the written files and the verdict; the exit code (4 if the verification failed)."""
    ver = result.verification
    if ver is not None:
        print(_verification_line(ver))
    for f in written:
        print(f"  wrote {f}")
    if ver is not None and ver.passed is False:
        folder = written[0].parent if written else "the result folder"
        print(
            f"ffcontrol: verification failed: {ver.verdict()}; the results in {folder} say passed = false",
            file=sys.stderr,
        )
        return EXIT_VERIFY
    return 0


def plan_command(args):
    """``ffcontrol plan``: plan a scene, verify it if asked, write its results and report.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``set``, ``out``, ``plots``, ``verify``, ``animate``, ``workers``, ``executor``.

    Returns
    -------
    int
        0; 4 if the forward verification failed (the results are written all the same); 3 if the
        plan violates a limit of the scene (raised before anything is written, or returned after
        writing with ``--keep-infeasible``).
    """
    from ffcontrol import kinds
    from ffcontrol.memory import require_fits
    from ffcontrol.scene import load_scene

    scene = load_scene(args.scene, args.set)
    kind = kinds.get(scene["scene.kind"])
    kind.refuse_plan(scene)
    perturbed = _perturbed_scene(args, scene)  # refused before anything is planned, as the folder is
    # a destination that cannot take the results is refused before anything is planned
    checked_out_dir(args, scene)
    require_fits(scene, out=sys.stdout, workers=args.workers, executor=args.executor)  # before anything is built
    if args.animate or scene.get("output.animate"):
        kind.refuse_animation()
    result = kind.plan(scene, workers=args.workers, executor=args.executor)
    from ffcontrol.limits import LimitError, judge

    result.limits = judge(kind, result, scene)
    infeasible = result.limits is not None and not result.limits.passed
    if infeasible and not args.keep_infeasible:
        for line in result.limits.lines():
            print(line)
        raise LimitError(f"{result.limits.violation()}; nothing written (--keep-infeasible writes the plan)")
    written = _verify_and_write(result, scene, args, perturbed)
    for line in kind.report(result, scene):
        print(line)
    if result.limits is not None:
        for line in result.limits.lines():
            print(line)
    ver = result.verification
    if ver is not None and ver.failure is None:
        for line in kind.verification_report(result, ver):
            print(line)
    if result.perturbed is not None:
        print(result.perturbed.line())
    code = _finish(result, written)
    if infeasible:
        print(
            f"ffcontrol: cannot plan within the limits: {result.limits.violation()}; written all the same",
            file=sys.stderr,
        )
        return EXIT_PLAN
    return code


def check_command(args):
    """``ffcontrol check``: validate a scene and print what its kind reports before planning.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene`` and ``set``.

    Returns
    -------
    int
        0.
    """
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
