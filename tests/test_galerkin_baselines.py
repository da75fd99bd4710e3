"""The Galerkin methods in time on the semi-discrete bar and string of ``ffcontrol baseline``.

The continuous method (Rem. 4.21) is the space-time method on a tensor-product mesh: on the string it
reproduces the space-time plan, and on the bar it shares its reverse-Courant limit.  The
discontinuous method (Rem. 4.22) marches the semi-discrete DAE's unstable zero dynamics forward in
time and diverges, backward flux or not."""

import numpy as np
import pytest

from ffcontrol.baselines import rope_problem, run
from ffcontrol.scene import examples_dir, load_scene


def _rope(stem, *sets):
    return rope_problem(load_scene(examples_dir() / f"{stem}.toml", list(sets)))


def test_continuous_galerkin_on_the_string_is_the_space_time_plan():
    """Measured 4.6e-7 at 12 x 36: the methods differ only in the time quadrature of the stress (2 Gauss
    points in the plan, 3 here, the servo term's rule)."""
    u, ref, info = run(_rope("ex4_24_string_line", "rope.elements=12", "time.elements=36"), "cg")
    assert info["failed"] is None and np.abs(u - ref).max() < 1e-5 * np.abs(ref).max()


@pytest.mark.parametrize("steps, bounded", [(40, True), (160, False)])
def test_continuous_galerkin_on_the_bar_has_the_reverse_courant_limit(steps, bounded):
    """10 elements: at 40 steps (Courant number 1) it is the plan's error against (2.22), 5.1e-2; at 160
    (0.25, which the mesh check refuses) the unstable zeros of the semi-discrete bar take over (error
    measured 270 times the actuation)."""
    rope = _rope("ex4_23_bar", "rope.elements=10", f"time.elements={steps}", "checks.mesh=false")
    u, exact, info = run(rope, "cg")
    error = np.abs(u - exact).max() / np.abs(exact).max()
    assert (error < 0.06) if bounded else (error > 10)


@pytest.mark.parametrize("flux", [True, False])
def test_discontinuous_galerkin_diverges_on_the_semi_discrete_bar(flux):
    rope = _rope("ex4_23_bar", "rope.elements=10", "time.elements=40")
    u, exact, info = run(rope, "dg", degree=3, backward_flux=flux)
    assert "diverges" in info["failed"] and np.all(np.isnan(u))


def test_baseline_command_prints_the_galerkin_routes(capsys):
    from ffcontrol.cli import main

    code = main(
        [
            "baseline",
            str(examples_dir() / "ex4_23_bar.toml"),
            "--set",
            "rope.elements=4",
            "--set",
            "time.elements=16",
            "--galerkin",
            "--degree",
            "2",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    assert "continuous Galerkin in time (Rem. 4.21), consistent mass: " in out
    assert "discontinuous Galerkin in time (Rem. 4.22), degree 2, consistent mass: failed" in out
