"""``ffcontrol fastest``: the shortest motion duration of a scene at which every limit holds, and its plan."""

from __future__ import annotations

import sys

from ffcontrol.cli.plan import _finish, _verify_and_write, checked_out_dir


def fastest_command(args):
    """``ffcontrol fastest``: search the shortest admissible duration, write its plan and report.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``set``, ``out``, ``plots``, ``verify``, ``animate``.

    Returns
    -------
    int
        0; 4 if the forward verification of the plan found failed.
    """
    from ffcontrol import api, kinds
    from ffcontrol.errors import InputError
    from ffcontrol.fastest import fastest
    from ffcontrol.memory import require_fits
    from ffcontrol.scene import load_scene

    scene = load_scene(args.scene, args.set)
    kind = kinds.get(scene["scene.kind"])
    kind.refuse_plan(scene)
    t0_key, tf_key = kind.motion_keys
    if not (kind.takes(t0_key) and kind.takes(tf_key)) or scene.get(t0_key) is None or scene.get(tf_key) is None:
        raise InputError(
            f"fastest: a {kind.name} scene without {t0_key} and {tf_key} has no motion duration to shorten"
        )
    from ffcontrol.limits import limits_of
    from ffcontrol.scene import SCHEMA

    if not any(kind.takes(k.path) for k in SCHEMA if k.path.startswith("limits.")):
        raise InputError(f"fastest: a {kind.name} scene takes no limits to search against (docs/usage.md)")
    if not limits_of(scene):
        raise InputError("fastest: the scene sets no limit; add a [limits] table (docs/usage.md)")
    checked_out_dir(args, scene)
    require_fits(scene, out=sys.stdout)
    if args.animate or scene.get("output.animate"):
        kind.refuse_animation()

    def plan_at(overrides):
        return api.plan(load_scene(args.scene, list(args.set) + overrides))

    print(f"{scene['scene.name']}: the shortest {tf_key} - {t0_key} within the limits, to 1 %")
    found = fastest(plan_at, scene, kind, log=print)
    result = found.plan
    result.fastest = found
    written = _verify_and_write(result, load_scene(args.scene, list(args.set)), args)
    print(
        f"  fastest: duration {found.duration:.4g} s (the scene's {scene[tf_key] - scene[t0_key]:.4g} s), "
        f"binding {found.binding}, {len(found.trials)} plans"
    )
    for line in result.limits.lines():
        print(line)
    return _finish(result, written)
