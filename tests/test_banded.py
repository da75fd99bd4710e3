"""The band LU of :mod:`flexible.banded`: its compiled code against LAPACK (through SciPy), and the
rope plan that then needs no SciPy at all."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import solve_banded

from flexible import banded
from flexible.models import native

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def compiled(tmp_path, monkeypatch):
    """The band LU's library, compiled into a fresh cache; the module forgets it afterwards."""
    if native.compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("FFCONTROL_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("FFCONTROL_COMPILE", "wait")
    banded._build.cache_clear()
    monkeypatch.setattr(banded, "_functions", None)
    assert banded._library() is not None
    yield
    banded._build.cache_clear()
    banded._functions = None


def _random_band(rng, n, kl, ku):
    """A band matrix in gbtrf storage whose pivoting matters (small diagonal), and its dense form."""
    A = np.zeros((n, n))
    for d in range(-kl, ku + 1):
        A += np.diag(rng.standard_normal(n - abs(d)), d)
    if kl:  # the largest entry of a column is rarely on the diagonal: the rows are swapped
        A[np.arange(n), np.arange(n)] *= 1e-3
    else:  # nothing to pivot: a well-conditioned triangle
        A[np.arange(n), np.arange(n)] = 3 + np.abs(A.diagonal())
    ab = np.zeros((2 * kl + ku + 1, n))
    for j in range(n):
        for i in range(max(0, j - ku), min(n, j + kl + 1)):
            ab[kl + ku + i - j, j] = A[i, j]
    return ab, A


@pytest.mark.parametrize("n, kl, ku", [(1, 0, 0), (7, 1, 1), (40, 3, 2), (60, 7, 7), (9, 0, 4)])
def test_compiled_band_lu_solves_as_lapack(compiled, n, kl, ku):
    rng = np.random.default_rng(n + 10 * kl + 100 * ku)
    ab, A = _random_band(rng, n, kl, ku)
    b = rng.standard_normal((n, 3))
    lu = banded.BandLU(ab, kl, ku)
    assert lu.compiled and not lu.singular
    x = lu.solve(b)
    ref = solve_banded((kl, ku), ab[kl:], b)
    assert np.abs(A @ x - b).max() < 1e-10 * max(1.0, np.abs(b).max() * np.abs(A).max())
    assert np.allclose(x, ref, rtol=1e-9, atol=1e-11)
    assert np.allclose(lu.solve(b[:, 0]), ref[:, 0], rtol=1e-9, atol=1e-11)  # one right-hand side


def test_the_storage_is_not_changed_and_a_zero_pivot_is_reported(compiled):
    ab, _ = _random_band(np.random.default_rng(1), 12, 2, 2)
    kept = ab.copy()
    banded.BandLU(ab, 2, 2)
    assert np.array_equal(ab, kept)
    ab[:, 5] = 0.0  # a zero column: singular
    assert banded.BandLU(ab, 2, 2).singular


def test_without_the_library_lapack_factors(monkeypatch):
    monkeypatch.setenv("FFCONTROL_COMPILE", "never")
    banded._build.cache_clear()
    monkeypatch.setattr(banded, "_functions", None)
    ab, A = _random_band(np.random.default_rng(2), 20, 2, 3)
    lu = banded.BandLU(ab, 2, 3)
    assert not lu.compiled
    b = np.arange(20.0)
    assert np.abs(A @ lu.solve(b) - b).max() < 1e-10 * np.abs(b).max() * np.abs(A).max()
    banded._build.cache_clear()


_PROBE = """
import json, sys
from ffcontrol.cli import main
code = main(sys.argv[1:])
print(json.dumps({"exit": code, "scipy": sorted(m for m in sys.modules if m.split(".")[0] == "scipy")}))
"""


def test_a_compiled_rope_plan_loads_no_scipy(tmp_path):
    """Once the model's libraries are compiled, a rope plan on the command line needs no SciPy."""
    if native.compiler() is None:
        pytest.skip("no C compiler")
    env = {
        **os.environ,
        "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
        "FFCONTROL_CACHE": str(tmp_path / "cache"),
        "FFCONTROL_COMPILE": "wait",
    }
    scene = str(ROOT / "examples" / "ex4_24_string_line.toml")
    sets = ["--set", "rope.elements=8", "--set", "time.elements=24"]
    runs = []
    for k in range(2):  # the first run compiles (and may use SciPy meanwhile), the second finds the libraries
        proc = subprocess.run(
            [sys.executable, "-c", _PROBE, "plan", scene, "--out", str(tmp_path / f"out{k}"), *sets],
            capture_output=True,
            text=True,
            env=env,
            cwd=tmp_path,
            timeout=300,
        )
        assert proc.returncode == 0, proc.stderr
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    assert runs[1]["exit"] == 0 and runs[1]["scipy"] == []
    first = np.load(tmp_path / "out0" / "result.npz")["u"]
    second = np.load(tmp_path / "out1" / "result.npz")["u"]
    assert np.allclose(first, second, rtol=1e-10, atol=1e-10 * np.abs(first).max())
