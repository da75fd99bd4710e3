"""Richardson extrapolation of a plan (``solver.extrapolate``): order 4 on smooth paths against the
analytic bar (2.22) and in self-convergence on Ex. 4.26, little gain on the thesis's C^1 step, and a
forward check that the extrapolated actuation tracks better."""

import json

import numpy as np
import pytest

import ffcontrol
from ffcontrol.errors import PlanError, SceneError
from ffcontrol.scene import examples_dir, load_scene

SMOOTH = ["trajectory.profile='polynomial'", "trajectory.smoothness=5"]


def _rates(errors):
    return [float(np.log2(a / b)) for a, b in zip(errors[:-1], errors[1:])]


def _bar(elements, steps, *sets, extrapolate=True):
    sets = [
        f"rope.elements={elements}",
        f"time.elements={steps}",
        f"solver.extrapolate={str(extrapolate).lower()}",
        *sets,
    ]
    return ffcontrol.plan(load_scene(examples_dir() / "ex4_23_bar.toml", sets))


class TestAnalyticBar:
    rate = 3.5  # measured 4.2, 4.2 (plain: 2.3, 2.0)

    def test_order_four_on_a_smooth_path(self):
        meshes = ((10, 20), (20, 40), (40, 80))
        extrapolated = [_bar(n, m, *SMOOTH).stats.analytic_relative_error_max for n, m in meshes]
        plain = [_bar(n, m, *SMOOTH, extrapolate=False).stats.analytic_relative_error_max for n, m in meshes]
        assert min(_rates(extrapolated)) >= self.rate
        assert max(_rates(plain)) < 2.5 and extrapolated[-1] < 0.05 * plain[-1]

    def test_the_estimate_brackets_the_finer_plans_error(self):
        plan = _bar(20, 40, *SMOOTH)
        fine = _bar(40, 80, *SMOOTH, extrapolate=False).stats.analytic_relative_error_max
        # measured 2.2e-3 against 2.2e-3: the h^2 term dominates the finer plan's error
        assert 0.5 < plan.stats.extrapolation.fine_error_estimate / fine < 2.0

    def test_little_gain_on_the_thesis_step(self):
        """``smooth_step`` is only C^1: the plain plan converges at order 0.6-0.9 there and the extrapolation
        takes off only 9-23 % (measured 7.5e-2 -> 5.7e-2 at 10 x 50)."""
        plain = _bar(10, 50, extrapolate=False).stats.analytic_relative_error_max
        assert _bar(10, 50).stats.analytic_relative_error_max > 0.5 * plain

    def test_the_extrapolated_actuation_tracks_better(self):
        sets = [*SMOOTH, "rope.elements=10", "time.elements=50"]
        tracking = []
        for x in ("false", "true"):
            scene = load_scene(examples_dir() / "ex4_23_bar.toml", sets + [f"solver.extrapolate={x}"])
            ver = ffcontrol.plan(scene).verify(scene)
            assert ver.passed
            tracking.append(ver.max_error)
        assert tracking[1] < 0.5 * tracking[0]  # measured 3.8e-3 against 1.5e-2 m


def test_self_convergence_of_order_four_on_the_helix():
    """Ex. 4.26 on a smooth path (measured 4.1, 4.1 against the extrapolation of 32 x 300 / 64 x 600)."""
    stem, sets = "ex4_26_string_helix", SMOOTH
    plans = {}
    for n, m in ((8, 75), (16, 150), (32, 300)):
        scene = load_scene(
            examples_dir() / f"{stem}.toml",
            [f"rope.elements={n}", f"time.elements={m}", "solver.extrapolate=true", *sets],
        )
        plans[n] = ffcontrol.plan(scene)
    ref = plans[32].u
    errors = [np.abs(plans[n].u - ref[:: 32 // n]).max() / np.abs(ref).max() for n in (8, 16)]
    # the reference's own error is about 4e-7, 1/16 of the 16 x 150 plan's
    assert _rates(errors)[0] >= 3.5


def test_summary_and_refusals(tmp_path):
    from ffcontrol.cli import main

    out = tmp_path / "bar"
    code = main(
        [
            "plan",
            str(examples_dir() / "ex4_23_bar.toml"),
            "--set",
            "solver.extrapolate=true",
            "--set",
            "rope.elements=5",
            "--set",
            "time.elements=25",
            "--out",
            str(out),
        ]
    )
    summary = json.loads((out / "summary.json").read_text())
    assert code == 0 and summary["subsystems"]["bar"]["extrapolation"]["fine_mesh"] == [10, 50]
    with pytest.raises(PlanError, match="solver.extrapolate: .*method of characteristics"):
        ffcontrol.plan(
            load_scene(examples_dir() / "ex4_23_bar.toml", ["solver.extrapolate=true", "solver.method='moc'"])
        )
    with pytest.raises(SceneError, match="solver.extrapolate: does not apply"):
        load_scene(examples_dir() / "ex5_arm.toml", ["solver.extrapolate=true"])


def test_check_names_the_second_plan(capsys):
    from ffcontrol.cli import main

    scene = str(examples_dir() / "ex4_24_string_line.toml")
    assert (
        main(
            [
                "check",
                scene,
                "--set",
                "solver.extrapolate=true",
                "--set",
                "rope.elements=5",
                "--set",
                "time.elements=15",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "extrapolated: a second plan on 10 x 30 elements (1380 unknowns)" in out  # (n_s + 1) n_t d 2 + n_t d
