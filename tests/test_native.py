"""The compiled twins of the pointwise CasADi functions: same numbers, cache, fallbacks, modes."""

import pickle
import shutil
import subprocess
import sys
import time

import casadi as ca
import numpy as np
import pytest

from flexible.models import native
from flexible.models.beam3d import SpatialBeam
from flexible.models.pointwise import PointwiseFunction

needs_compiler = pytest.mark.skipif(shutil.which("gcc") is None, reason="no C compiler (gcc) on PATH")


def _beam():
    return SpatialBeam(200.0, (100.0, 80.0), (10.0, 8.0), 6.0, 1.0, (0.05, 0.04), 0.09, 1.0, gravity=(0, 0, -9.81))


def _points(n, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.5, 0.5, (n, 6))
    p = rng.uniform(-0.2, 0.2, (n, 6))
    p[:, 0] += 1.0
    return x, p


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FFCONTROL_CACHE", str(tmp_path))
    return tmp_path


def _energy_function():
    """The spatial beam's tangent as a fresh pointwise function (3000 instructions)."""
    model = _beam()
    x, p = ca.SX.sym("x", 6), ca.SX.sym("p", 6)
    w = model.energy(x, p)
    n = ca.gradient(w, p)
    return [x, p], [n, ca.jacobian(n, p), ca.jacobian(n, x)]


@needs_compiler
def test_compiled_tangent_computes_what_the_interpreter_computes(cache, monkeypatch):
    inputs, outputs = _energy_function()
    monkeypatch.setenv("FFCONTROL_COMPILE", "never")
    interpreted = PointwiseFunction("tangent", inputs, outputs)
    monkeypatch.setenv("FFCONTROL_COMPILE", "wait")
    compiled = PointwiseFunction("tangent", inputs, outputs)
    x, p = _points(333)  # a chunk, smaller maps and a padded rest
    expected = interpreted(x, p)
    got = compiled(x, p)
    assert compiled.compiled and not interpreted.compiled
    assert len(list(cache.glob("tangent-*.so"))) == 1
    for e, g in zip(expected, got):
        np.testing.assert_array_equal(g, e)  # contraction off: bit for bit


@needs_compiler
def test_the_cache_serves_a_later_function_without_compiling(cache, monkeypatch):
    inputs, outputs = _energy_function()
    monkeypatch.setenv("FFCONTROL_COMPILE", "wait")
    PointwiseFunction("tangent", inputs, outputs)
    started = []
    monkeypatch.setattr(native, "_start", lambda *a: started.append(a))
    again = PointwiseFunction("tangent", *_energy_function())
    again(*_points(20))
    assert again.compiled and not started
    # another parameter is another function: another library
    monkeypatch.setenv("FFCONTROL_COMPILE", "never")
    model = SpatialBeam(201.0, (100.0, 80.0), (10.0, 8.0), 6.0, 1.0, (0.05, 0.04), 0.09, 1.0)
    assert native.library_path(model._evaluator("tangent").function) != native.library_path(again.function)


@needs_compiler
def test_auto_mode_compiles_in_the_background_and_switches(cache, monkeypatch):
    monkeypatch.setenv("FFCONTROL_COMPILE", "auto")
    f = PointwiseFunction("tangent", *_energy_function())
    x, p = _points(50)
    first = f(x, p)
    assert not f.compiled  # the first call never waits for the compiler
    deadline = time.monotonic() + 60
    while not f.compiled and time.monotonic() < deadline:
        time.sleep(0.2)
        got = f(x, p)
    assert f.compiled
    for e, g in zip(first, got):
        np.testing.assert_array_equal(g, e)


@needs_compiler
def test_a_pickled_function_finds_its_library_in_the_cache(cache, monkeypatch):
    monkeypatch.setenv("FFCONTROL_COMPILE", "wait")
    f = PointwiseFunction("tangent", *_energy_function())
    x, p = _points(16)
    f(x, p)
    g = pickle.loads(pickle.dumps(f))
    np.testing.assert_array_equal(g(x, p)[1], f(x, p)[1])
    assert g.compiled


def test_without_a_compiler_the_interpreter_runs(cache, monkeypatch):
    monkeypatch.setenv("FFCONTROL_COMPILE", "wait")
    monkeypatch.setenv("CC", "no-such-compiler-here")
    f = PointwiseFunction("tangent", *_energy_function())
    x, p = _points(16)
    f(x, p)
    assert not f.compiled and not list(cache.iterdir())


def test_a_failing_compiler_is_remembered_and_not_retried(cache, monkeypatch, tmp_path_factory):
    failing = tmp_path_factory.mktemp("bin") / "cc"
    failing.write_text("#!/bin/sh\nexit 1\n")
    failing.chmod(0o755)
    monkeypatch.setenv("FFCONTROL_COMPILE", "wait")
    monkeypatch.setenv("CC", str(failing))
    f = PointwiseFunction("tangent", *_energy_function())
    x, p = _points(16)
    f(x, p)
    assert not f.compiled and len(list(cache.glob("*.failed"))) == 1
    started = []
    monkeypatch.setattr(native, "_start", lambda *a: started.append(a))
    PointwiseFunction("tangent", *_energy_function())(x, p)
    assert not started


def test_small_functions_and_never_mode_are_interpreted(cache, monkeypatch):
    monkeypatch.setenv("FFCONTROL_COMPILE", "wait")
    x = ca.SX.sym("x", 2)
    small = PointwiseFunction("small", [x], [x * x])
    np.testing.assert_array_equal(small(np.array([[1.0, 2.0]]))[0][:, :, 0], [[1.0, 4.0]])
    monkeypatch.setenv("FFCONTROL_COMPILE", "never")
    big = PointwiseFunction("tangent", *_energy_function())
    big(*_points(16))
    assert not small.compiled and not big.compiled and not list(cache.iterdir())


def test_an_unknown_compile_mode_is_one_line_and_exit_code_2(example, tmp_path, monkeypatch):
    env = {"FFCONTROL_COMPILE": "sometimes", "PATH": "/usr/bin:/bin"}
    run = subprocess.run(
        [sys.executable, "-m", "ffcontrol", "plan", str(example("ex4_23_bar")), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        "ffcontrol: invalid input: FFCONTROL_COMPILE must be one of auto, wait, never (got 'sometimes')"
    ]
    assert not (tmp_path / "o").exists()
    monkeypatch.setenv("FFCONTROL_COMPILE", "sometimes")
    with pytest.raises(native.CompileModeError, match="FFCONTROL_COMPILE"):
        native.mode()
