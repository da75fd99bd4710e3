"""``ffcontrol simulate``: a scene simulated forward in Exudyn, without planning."""

from __future__ import annotations

import sys

from ffcontrol.cli import EXIT_PLAN
from ffcontrol.cli.plan import checked_out_dir


def simulate_command(args):
    """``ffcontrol simulate``: simulate a scene forward, write its files and summarise the run.

    Parameters
    ----------
    args : argparse.Namespace
        ``scene``, ``set`` and ``out``.

    Returns
    -------
    int
        0, or 3 if the simulation could not run (nothing written).
    """
    from ffcontrol.scene import load_scene
    from ffcontrol.simulate import simulate, write_simulation

    scene = load_scene(args.scene, args.set)
    out = checked_out_dir(args, scene)
    try:
        sim = simulate(scene)
    except RuntimeError as exc:
        print(f"ffcontrol: simulation failed: {exc}", file=sys.stderr)
        return EXIT_PLAN
    written = write_simulation(sim, out)
    sm = sim.summary()
    drift = sm["max_relative_energy_drift"]
    drift_text = (
        f"its largest relative drift {drift:.2e}"
        if drift is not None
        else f"its largest change {sm['max_energy_drift']:.2e} J"
    )
    slack = sm["slack"]
    slack_text = (
        f"the rope goes slack (stretch <= 1; the chain's law then pushes, a real rope would not) "
        f"first at t = {slack['first_t']:.4g} s and for {100 * slack['fraction_of_time']:.1f} % of the "
        "time"
        if slack["occurs"]
        else "the rope stays taut"
    )
    print(
        f"{scene['scene.name']}: body {sm['body_mass']:g} kg on a rope of {sm['elements']} segments "
        f"(equilibrium length {sm['equilibrium_length']:.4g} m), {sm['steps']} steps of {sm['time_step_s']:.3g} s "
        f"in {sm['runtime_s']:.3f} s; total energy at the start {sm['energy_start']:.4g} J above the "
        f"equilibrium, {drift_text}; rope stretch {sm['min_stretch']['value']:.4g} .. {sm['max_stretch']:.4g}, "
        f"{slack_text}; the body moves up to {sm['max_body_displacement']:.4g} m."
    )
    for f in written:
        print(f"  wrote {f}")
    return 0
