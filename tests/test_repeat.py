"""Repeated plans of one problem (ffcontrol.repeat.Planner): the same plans, without the repeated work."""

import dataclasses

import numpy as np
import pytest

import ffcontrol
from ffcontrol import planner as planner_module
from ffcontrol import problem
from ffcontrol.errors import PlanError
from ffcontrol.repeat import Planner
from ffcontrol.scene import load_scene

COARSE = ["rope.elements=12", "time.elements=36"]


def _scene(example, *extra, stem="ex4_24_string_line"):
    return load_scene(example(stem), COARSE + list(extra))


def _count_equilibria(monkeypatch):
    calls = []
    real = planner_module.static_equilibrium

    def counted(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(planner_module, "static_equilibrium", counted)
    return calls


def test_other_paths_plan_as_fresh_problems_and_share_the_equilibrium(example, monkeypatch):
    calls = _count_equilibria(monkeypatch)
    planner = Planner.from_scene(_scene(example))
    first = planner.plan()
    results = []
    for displacement in ("[0.5, 1.0]", "[1.0, 0.2]", "[-0.5, 0.5]"):
        other = _scene(example, f"trajectory.displacement={displacement}")
        repeat = planner.plan(path=problem.TablePath.from_scene(other))
        fresh = ffcontrol.plan(other)  # its own model, equilibrium and functions
        scale = np.abs(fresh.u).max()
        np.testing.assert_allclose(repeat.u, fresh.u, rtol=0, atol=1e-12 * scale)
        results.append(repeat.u)
    assert not np.allclose(results[0], results[1])  # the paths did change the plans
    np.testing.assert_allclose(planner.plan().u, first.u, rtol=0, atol=0)
    # one equilibrium for the planner's five plans, one for each of the three fresh ones
    assert len(calls) == 1 + 3


def test_a_trajectory_given_in_python_is_a_path(example):
    scene = _scene(example)
    planner = Planner.from_scene(scene)
    traj = ffcontrol.trajectories.line([0.0, 0.0], [1.0, 1.0], "smooth_step", 2.0, 4.0)
    via_planner = planner.plan(trajectory=traj, relative=True)
    direct = ffcontrol.plan(scene, trajectory=traj)
    np.testing.assert_allclose(via_planner.u, direct.u, rtol=0, atol=1e-12 * np.abs(direct.u).max())


def test_a_new_mesh_or_window_is_prepared_anew(example, monkeypatch):
    calls = _count_equilibria(monkeypatch)
    planner = Planner.from_scene(_scene(example))
    planner.plan()
    finer = planner.plan(changes={"time_elements": 48})
    assert len(calls) == 2
    fresh = ffcontrol.plan(_scene(example, "time.elements=48"))
    np.testing.assert_allclose(finer.u, fresh.u, rtol=0, atol=1e-12 * np.abs(fresh.u).max())
    # the path-dependent check still runs on every plan: a window too short for this motion
    with pytest.raises(PlanError, match="time.end"):
        planner.plan(changes={"t_end": 4.1})


def test_a_planner_needs_a_continuum_problem_and_one_path(example):
    with pytest.raises(TypeError, match="ContinuumProblem"):
        Planner(_scene(example))
    planner = Planner.from_scene(_scene(example))
    traj = ffcontrol.trajectories.line([0.0, 0.0], [1.0, 1.0], "smooth_step", 2.0, 4.0)
    with pytest.raises(ValueError, match="not both"):
        planner.plan(path=planner.problem.path, trajectory=traj)


def test_replacing_the_model_starts_from_scratch(example, monkeypatch):
    calls = _count_equilibria(monkeypatch)
    planner = Planner.from_scene(_scene(example))
    planner.plan()
    stiffer = problem.from_scene(_scene(example, "rope.EA=2.0")).model
    plan = planner.plan(changes={"model": stiffer})
    assert len(calls) == 2
    fresh = ffcontrol.plan(_scene(example, "rope.EA=2.0"))
    np.testing.assert_allclose(plan.u, fresh.u, rtol=0, atol=1e-12 * np.abs(fresh.u).max())
    assert dataclasses.replace(planner.problem).model is not stiffer  # the planner's own problem is unchanged
