"""What a plan on the command line loads: a rope plan without ``--plots`` or ``--verify`` leaves the
figures, the forward checks, the other kinds' numerics and the optional heavy packages unimported.

Each test runs one small ``ffcontrol plan`` in a fresh interpreter and reads its ``sys.modules``.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

# never needed by a rope plan that draws nothing and checks nothing
NOT_FOR_A_PLAN = (
    "matplotlib",
    "exudyn",
    "pinocchio",
    "meshcat",
    "control",
    "distributed",
    "ffcontrol.viz",
    "ffcontrol.verify",
    "ffcontrol.bench",
    "ffcontrol.cascade",
    "ffcontrol.transport_problem",
    "ffcontrol.membrane",
    "ffcontrol.arm",
    "ffcontrol.discrete",
    "multibody",
    "flexible.characteristics",
    "flexible.spacetime.product",
    "flexible.sequential",
    "scipy.sparse",  # the simultaneous solvers' sparse LU; the space stepping works on bands
)
# no rope plan needs them; the method of characteristics interpolates its known line itself
NOT_FOR_MOC = ("scipy.interpolate", "scipy.optimize", "scipy.special", "scipy.spatial")

_PROBE = """
import json, sys
from ffcontrol.cli import main
code = main(sys.argv[1:])
from flexible.models import laws
print(json.dumps({"exit": code, "modules": sorted(sys.modules), "law_scans": laws._plugins.cache_info().misses}))
"""


def _plan_modules(tmp_path, stem, *overrides):
    """Exit code, loaded modules and law-plugin scans of ``ffcontrol plan`` in a fresh interpreter."""
    sets = [a for o in overrides for a in ("--set", o)]
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, "plan", str(EXAMPLES / f"{stem}.toml"), "--out", str(tmp_path / "out"), *sets],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["exit"] == 0 and (tmp_path / "out" / "result.npz").is_file()
    return out


def _loaded(modules, names):
    return sorted(m for m in modules for name in names if m == name or m.startswith(name + "."))


@pytest.mark.parametrize("method", ["stfem-recursive", "moc"])
def test_a_rope_plan_loads_only_what_it_uses(tmp_path, method):
    out = _plan_modules(
        tmp_path, "ex4_24_string_line", "rope.elements=12", "time.elements=36", f"solver.method='{method}'"
    )
    modules = set(out["modules"])
    assert {"ffcontrol.planner", "casadi", "flexible.spacetime.recursive"} <= modules
    unwanted = NOT_FOR_A_PLAN if method != "moc" else tuple(n for n in NOT_FOR_A_PLAN if "characteristics" not in n)
    assert _loaded(modules, unwanted) == []
    assert _loaded(modules, NOT_FOR_MOC) == []
    if method == "moc":
        assert "flexible.characteristics" in modules  # the plan did take the method of characteristics
    # the built-in hyperelastic law is known without reading every installed package's entry points
    assert out["law_scans"] == 0
