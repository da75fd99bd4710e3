"""The typed inverse problem: a rope or beam built in Python, without a scene file, is the same discrete
problem as the scene that describes it, and its solvers agree on it."""

import dataclasses

import numpy as np
import pytest

from ffcontrol import trajectories as tr
from ffcontrol.planner import plan, plan_problem
from ffcontrol.problem import ContinuumProblem, GivenPath, SolverOptions
from ffcontrol.scene import load_scene
from flexible.models.beam import PlanarBeam
from flexible.models.string import String


def _string_problem(n_s=12, n_t=36, **solver):
    """Ex. 4.24 (planar string, its end on a line) on a small mesh, written in Python."""
    line = tr.line([0.0, 0.0], [1.0, 1.0], profile="smooth_step", t0=2.0, tf=4.0)
    return ContinuumProblem(
        kind="rope",
        name="rope",
        scene_name="python",
        model=String(1.0, 1.0, 1.0, [0.0, -9.81]),
        elements=n_s,
        t_start=0.0,
        t_end=6.0,
        time_elements=n_t,
        path=GivenPath(line, relative=True),
        servo_components=(0, 1),
        actuated_components=(0, 1),
        equilibrium={"anchor": None, "direction": None},
        solver=SolverOptions(**solver),
    )


@pytest.mark.parametrize("case, stem", [("circle", "ex4_29_beam_circle"), ("line", "ex4_30_beam_line")])
def test_the_beams_of_the_examples_in_python_are_their_scenes_problems(example, case, stem):
    from problems import beam_problem

    from_file = plan(load_scene(example(stem), ["beam.elements=5", "time.elements=25"]))
    in_python = plan_problem(beam_problem(case, 5, 25))
    np.testing.assert_allclose(in_python.u, from_file.u, rtol=0, atol=1e-12 * np.abs(from_file.u).max())
    np.testing.assert_allclose(in_python.x, from_file.x, rtol=0, atol=1e-12)


def test_a_problem_in_python_is_the_scenes_problem(example):
    from_file = plan(load_scene(example("ex4_24_string_line"), ["rope.elements=12", "time.elements=36"]))
    in_python = plan_problem(_string_problem())
    np.testing.assert_allclose(in_python.u, from_file.u, rtol=0, atol=1e-12 * np.abs(from_file.u).max())
    np.testing.assert_allclose(in_python.x, from_file.x, rtol=0, atol=1e-12)
    assert in_python.u_names == from_file.u_names and in_python.scene_name == "python"


@pytest.mark.parametrize("method", ["stfem", "moc"])
def test_the_solvers_agree_on_a_problem_in_python(method):
    recursive = plan_problem(_string_problem(25, 75))
    other = plan_problem(_string_problem(25, 75, method=method))
    scale = np.abs(recursive.u).max()
    # the simultaneous Newton solves the same discrete equations; characteristics converge to the same
    # actuation at first order on this C1 motion
    limit = 1e-8 if method == "stfem" else 0.05
    assert np.abs(other.u - recursive.u).max() < limit * scale


def test_a_beam_problem_in_python_with_a_partial_servo(example):
    """Ex. 4.29's beam, its tip position prescribed and its orientation free (x, y servo; fx, fy actuated)."""
    arc = tr.arc([1.0, 0.0, 0.0], [0.0, 0.0], np.pi / 2, profile="composite_step", t0=2.0, tf=4.0)
    beam = PlanarBeam(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, gravity=(0.0, 0.0))
    prob = ContinuumProblem(
        kind="beam",
        name="beam",
        scene_name="python",
        model=beam,
        elements=10,
        t_start=0.0,
        t_end=6.0,
        time_elements=50,
        path=GivenPath(arc),
        start=(1.0, 0.0, 0.0),
        servo_components=(0, 1),
        actuated_components=(0, 1),
        equilibrium={"anchor": [0.0, 0.0, 0.0], "held": [0, 1]},
    )
    p = plan_problem(prob)
    from_file = plan(
        load_scene(example("ex4_29_beam_circle"), ["beam.servo=['x', 'y']", "beam.actuation=['fx', 'fy']"])
    )
    assert p.stats.method == "stfem" and p.stats.servo == ["x", "y"]  # partial servo: simultaneous
    np.testing.assert_allclose(p.u, from_file.u, rtol=0, atol=1e-10 * np.abs(from_file.u).max())
    assert np.abs(p.u[:, 2]).max() == 0.0  # no torque at s = 0
    moved = dataclasses.replace(prob, t_end=4.5)  # too short: refused
    with pytest.raises(Exception, match="time.end"):
        plan_problem(moved)
