"""The slab's Newton iteration in compiled code against the Python loop it replaces."""

import dataclasses
import shutil

import numpy as np
import pytest

from ffcontrol.planner import plan_problem
from ffcontrol.problem import SolverOptions
from ffcontrol.scene import load_scene
from ffcontrol import problem as P
from ffcontrol.errors import PlanError

needs_compiler = pytest.mark.skipif(shutil.which("gcc") is None, reason="no C compiler (gcc) on PATH")

CASES = [
    ("ex4_25_string_mass", ["rope.elements=8", "time.elements=40"]),  # string with an end mass
    ("ex4_29_beam_circle", ["beam.elements=5", "time.elements=25"]),  # planar beam
    ("beam3d_spatial", ["beam.elements=4", "time.elements=40"]),  # inertia that depends on the state
]


def _plans(example, stem, overrides, monkeypatch, **solver):
    out = {}
    for mode in ("never", "wait"):
        monkeypatch.setenv("FFCONTROL_COMPILE", mode)
        prob = P.from_scene(load_scene(example(stem), overrides))
        if solver:
            prob = dataclasses.replace(prob, solver=SolverOptions(**solver))
        out[mode] = plan_problem(prob)
    return out


@needs_compiler
@pytest.mark.parametrize("stem, overrides", CASES, ids=[c[0] for c in CASES])
def test_the_compiled_loop_makes_the_python_loops_plan(stem, overrides, example, tmp_path, monkeypatch):
    monkeypatch.setenv("FFCONTROL_CACHE", str(tmp_path))
    plans = _plans(example, stem, overrides, monkeypatch)
    assert list(tmp_path.glob("slab_newton-*.so"))
    python, compiled = plans["never"], plans["wait"]
    # the same decisions: as many Newton steps in every slab
    assert compiled.stats.newton.per_slab == python.stats.newton.per_slab
    scale = np.abs(python.u).max()
    np.testing.assert_allclose(compiled.u, python.u, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(compiled.x, python.x, rtol=0, atol=1e-12 * (1 + np.abs(python.x).max()))
    assert compiled.stats.newton.residual < 1e-10  # the whole system's residual, not the slabs'


@needs_compiler
def test_a_model_with_a_compiled_loop_goes_to_another_process(example, tmp_path, monkeypatch):
    import pickle

    monkeypatch.setenv("FFCONTROL_CACHE", str(tmp_path))
    monkeypatch.setenv("FFCONTROL_COMPILE", "wait")
    prob = P.from_scene(load_scene(example("ex4_24_string_line"), ["rope.elements=8", "time.elements=24"]))
    first = plan_problem(prob)
    # what a process pool or a cluster does with the problem of a rope: the library is not pickled
    again = pickle.loads(pickle.dumps(prob))
    second = plan_problem(again)
    kernel = next(iter(again.model._slab_kernels.values()))
    assert kernel._compiled.ready
    np.testing.assert_array_equal(second.u, first.u)


@needs_compiler
def test_the_compiled_loop_fails_as_the_python_loop_does(example, tmp_path, monkeypatch):
    monkeypatch.setenv("FFCONTROL_CACHE", str(tmp_path))
    messages = {}
    for mode in ("never", "wait"):
        monkeypatch.setenv("FFCONTROL_COMPILE", mode)
        prob = P.from_scene(load_scene(example("ex4_24_string_line"), ["rope.elements=8", "time.elements=24"]))
        prob = dataclasses.replace(prob, solver=SolverOptions(max_iterations=1))
        with pytest.raises(PlanError) as failure:
            plan_problem(prob)
        messages[mode] = str(failure.value)
    assert messages["wait"] == messages["never"]
    assert "did not converge in slab" in messages["wait"]
