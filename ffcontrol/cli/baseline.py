"""``ffcontrol baseline``: the sequential routes (semi-discrete DAE, optimal control) against the
analytic bar (2.22) or the space-time plan, and optionally through the Exudyn verifier."""

from __future__ import annotations


def _relative_error(u, ref):
    """Largest deviation of an actuation from the reference over the time nodes it reached, relative to
    the reference's largest force (NaN if it reached none)."""
    import numpy as np

    dev = np.abs(np.asarray(u, float) - ref)
    return float(np.nanmax(dev)) / np.abs(ref).max() if np.any(np.isfinite(dev)) else float("nan")


def baseline_command(args):
    """``ffcontrol baseline``: the sequential routes on a bar scene, against (2.22), or on a string scene,
    against the space-time plan (thesis Ch. 3); with ``--verify`` every actuation is driven through the
    Exudyn verifier.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``set``, ``ocp``, ``galerkin``, ``degree`` and ``verify``.

    Returns
    -------
    int
        0; a route that is refused or runs away is reported, not an error.

    Raises
    ------
    ffcontrol.errors.PlanError
        The space-time plan's own forward verification cannot run.
    """
    import time as _time
    import numpy as np
    from ffcontrol.baselines import bar_problem, is_bar, rope_problem, run, string_problem
    from ffcontrol.planner import plan_problem
    from ffcontrol.scene import load_scene
    from flexible.sequential.dae import SequentialError

    scene = load_scene(args.scene, args.set)
    rope = rope_problem(scene)
    bar = is_bar(rope)
    t0 = _time.perf_counter()
    if bar:
        _, t, _, reference = bar_problem(rope)
        ref = plan_problem(rope)
        problem = None
        print(
            f"{scene['scene.name']}: bar of {scene['rope.elements']} elements, {len(t) - 1} time steps; error "
            f"against (2.22), relative to its largest force"
        )
        print(
            f"  space-time FEM ({ref.stats.method}): "
            f"{_relative_error(ref.u[:, 0], reference):.3e} in {_time.perf_counter() - t0:.3f} s"
        )
        kinds = ("consistent", "trigonometric", "lumped")
    else:
        problem = string_problem(rope)
        ref = problem[1]
        reference = ref.u
        print(
            f"{scene['scene.name']}: string (d = {scene.dim}, {scene['rope.law']}) of {scene['rope.elements']} "
            f"elements, {len(ref.t) - 1} time steps; error against the space-time plan "
            f"({ref.stats.method}, {_time.perf_counter() - t0:.3f} s) on the same mesh, relative to its "
            f"largest force"
        )
        kinds = ("consistent",)
    runs = []  # (label, actuation or None, info)
    for kind in kinds:
        label = f"sequential DAE, {kind} {'basis' if kind == 'trigonometric' else 'mass'}"
        try:
            u, _, info = run(rope, "sequential", kind, prepared=problem)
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
        print(
            f"  {label}: " + ("no actuation" if np.isnan(err) else f"{err:.3e}") + f" in {info['runtime_s']:.3f} s{how}"
        )
        runs.append((label, u, info))
    if args.galerkin:
        from flexible.sequential.galerkin_routes import ROUTES

        for method in ("cg", "dg"):
            u, _, info = run(rope, method, prepared=problem, degree=args.degree)
            label = ROUTES[method] + (f", degree {info['degree']}" if method == "dg" else "") + ", consistent mass"
            if info["failed"] is not None:
                print(f"  {label}: failed: {info['failed']} ({info['runtime_s']:.3f} s)")
            else:
                print(f"  {label}: {_relative_error(u, reference):.3e} in {info['runtime_s']:.3f} s")
            runs.append((label, None if info["failed"] else u, info))
    if args.ocp:
        u, _, info = run(rope, "ocp", prepared=problem)
        label = "optimal control (IPOPT, consistent mass)"
        print(
            f"  {label}: {_relative_error(u, reference):.3e} in {info['runtime_s']:.3f} s, tracking error "
            f"{info['tracking_error']:.2e} m ({info['status']})"
        )
        runs.append((label, u, info))
    if args.verify:
        _verify_baselines(scene, ref, runs)
    return 0


def _verify_baselines(scene, ref, runs):
    """Drive the Exudyn verifier with the space-time plan's actuation and with every baseline's."""
    import dataclasses
    import numpy as np
    from ffcontrol.planner import PlanError
    from ffcontrol.verify import verify_rope
    from ffcontrol.verify.options import VerifyOptions

    try:
        ver = verify_rope(ref, VerifyOptions.from_scene(scene))
    except RuntimeError as exc:
        raise PlanError(f"verification failed: {exc}") from None
    print(
        f"verification (Exudyn, {ver.settings['elements']} segments, {ver.settings['steps']} steps): max "
        f"tracking error of s = L"
    )
    print(f"  space-time FEM: {ver.max_error:.3e} m")
    for label, u, info in runs:
        if u is None:
            print(f"  {label}: not verifiable: {'failed' if info.get('failed') else 'refused'}")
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
            v = verify_rope(dataclasses.replace(ref, u=u, verification=None), VerifyOptions.from_scene(scene))
        except RuntimeError as exc:  # the forward simulation itself diverged
            print(f"  {label}: the forward simulation failed: {exc}")
            continue
        print(f"  {label}: {v.max_error:.3e} m")
