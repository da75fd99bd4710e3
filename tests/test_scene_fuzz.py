"""Property-based test of the scene loader: no mutation of an example scene ends in a traceback.

Every example scene in ``examples/`` is mutated at random (keys deleted, wrong types, extreme and
non-finite numbers, wrong vector lengths, negative, zero and huge integers, other choices) and fed to
``ffcontrol check`` in this process; a share of the cheap ones, with the mesh clamped small, goes
through ``ffcontrol plan --out DIR``.  The properties (DESIGN.md, section 6):

* the exit code is 0 (valid), 2 (bad input) or 3 (cannot plan): never an uncaught exception, never 1;
* a refusal is exactly one line on stderr, starting ``ffcontrol:``; a refusal of the input (exit 2)
  names the key (or option, or file) first; nothing else reaches stderr and no Python warning is
  issued, not even on success;
* a refused plan writes nothing: the result folder does not exist and no temporary folder is left
  beside it; a plan that succeeds writes only finite arrays to ``result.npz`` and a ``summary.json``
  without NaN or infinity.

Hypothesis runs derandomized (the same examples every run), so the test cannot flake.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import math
import re
import signal
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, Phase, event, given, settings, strategies as st  # noqa: E402

from ffcontrol.cli import examples_dir, main  # noqa: E402
from ffcontrol.scene import KEYS, TABLES, load_scene  # noqa: E402

EXAMPLES = sorted(examples_dir().glob("*.toml"))
# the memory estimate of `check`/`plan` refuses meshes too large to solve; until it is there, huge mesh
# sizes would just run out of memory, so only moderate ones are tried
MEMORY_ESTIMATE = importlib.util.find_spec("ffcontrol.memory") is not None
# mesh sizes: the plan share clamps them small, the check share keeps them moderate or huge
MESH_KEYS = {"time.elements", "rope.elements", "beam.elements", "membrane.elements", "verify.elements", "verify.steps"}
HUGE = [10**8, 10**12, 2**63 - 1]
MAX_MUTATIONS = 3
# `check` on these two can take minutes for some valid values (reported, not a loader matter): the vertical arm's
# static equilibrium for a stiff or soft beam (Newton's line search in flexible/semidiscrete.py), the optimal
# stress's QP when no stress keeps the ropes taut (OSQP runs to its iteration limit); their loader paths are
# those of ex5_arm_horizontal and ex5_3_cooperative
CHECK_EXAMPLES = [p for p in EXAMPLES if p.stem not in ("ex5_arm", "ex5_3_cooperative_optimal")]
# one command that runs longer than this is a hang
HANG_S = 60
# cheap to plan once the mesh is clamped
PLAN_EXAMPLES = [
    p
    for p in EXAMPLES
    if p.stem
    in (
        "ex4_23_bar",
        "ex4_24_string_line",
        "ex4_25_string_mass",
        "ex4_26_string_helix",
        "ex4_28_helix_noise",
        "ex4_29_beam_circle",
        "ex4_30_beam_line",
        "ex3_15_carriage",
        "ex3_17_crane",
        "ex4_31_membrane",
        "ex5_arm_horizontal",
        "ex5_3_cooperative",
    )
]


def flatten(table, prefix=""):
    out = {}
    for name, value in table.items():
        if isinstance(value, dict) and value:
            out.update(flatten(value, f"{prefix}{name}."))
        else:
            out[f"{prefix}{name}"] = value
    return out


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)  # repr gives inf, -inf, 1e+308, 5e-324
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def dump(flat):
    """A flat scene as TOML dotted keys at the root (valid TOML in any order)."""
    return "".join(f"{k} = {toml_value(v)}\n" for k, v in flat.items())


# ---- values -----------------------------------------------------------------------------------------

FLOATS = [
    0.0,
    -0.0,
    -1.0,
    1.0,
    1e-300,
    5e-324,
    -5e-324,
    1e300,
    -1e300,
    1.7976931348623157e308,
    1e-9,
    1e9,
    math.inf,
    -math.inf,
    math.nan,
]
INTS = [0, -1, 1, 2, 3, -(2**63)]
WRONG = ["", "abc", "process", True, False, [], {"x": 1.0}, [[1.0, 2.0]]]


def numbers(huge):
    ints = INTS + (HUGE if huge else [12, 60])
    return st.one_of(
        st.sampled_from(FLOATS + ints),
        st.floats(-1e6, 1e6),
        st.integers(-100, 100),
        # any order of magnitude the loader accepts, either sign
        st.tuples(st.floats(-12, 12), st.sampled_from([1.0, -1.0])).map(lambda e: e[1] * 10 ** e[0]),
    )


def vectors(huge):
    return st.one_of(
        st.lists(numbers(huge), min_size=0, max_size=4),
        st.integers(0, 7).map(lambda n: [0.0] * n),
        st.sampled_from([[1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]]),
    )


def value_for(key, current, huge):
    """A strategy of replacement values for ``key`` (``current`` its value, or None).

    Mostly values of the right type (extreme, non-finite, scaled, other choices), which get past the
    type checks into the model set-up; now and then a value of a wrong type.
    """
    k = KEYS.get(key)
    kind = k.kind if k else None
    typed = []
    if kind in ("float", "int") or isinstance(current, (int, float)) and not isinstance(current, bool):
        big = huge or (kind == "int" and key not in MESH_KEYS)
        typed.append(numbers(big))
        if isinstance(current, (int, float)) and not isinstance(current, bool):
            typed.append(
                st.sampled_from([-1, 0, 1e-6, 1e-3, 0.5, 2, 10, 1e3, 1e6]).map(
                    lambda f, c=current: c * f if isinstance(c, float) else int(c * f)
                )
            )
    if kind in ("vector", "vector2", "vector6", "points", "int2", "names") or isinstance(current, list):
        typed.append(vectors(huge))
        if isinstance(current, list) and current and all(isinstance(x, float) for x in current):
            typed.append(
                st.tuples(st.integers(0, len(current) - 1), st.sampled_from(FLOATS)).map(
                    lambda iv, c=current: [iv[1] if i == iv[0] else x for i, x in enumerate(c)]
                )
            )
        if kind == "int2":
            typed.append(st.lists(st.sampled_from([-1, 0, 1, 2, 3] + (HUGE if huge else [])), min_size=0, max_size=3))
        if kind == "points":
            typed.append(
                st.lists(
                    st.lists(st.sampled_from([0.0, 1.0, -1.0, 0.5, math.nan, 1e300]), min_size=3, max_size=3),
                    min_size=3,
                    max_size=5,
                )
            )
        if kind == "names":
            typed.append(st.lists(st.sampled_from(list(k.choices) + ["q"]), min_size=0, max_size=4))
    if kind == "choice":
        typed.append(st.sampled_from(list(k.choices) + ["bogus"]))
    if kind == "bool":
        typed.append(st.booleans())
    if kind == "str":
        typed.append(st.text(max_size=8))
    return st.one_of(*typed * 3, st.sampled_from(WRONG))


def shape(value):
    """``"number"``, the length of a list of numbers, or None."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return "number"
    if isinstance(value, list) and value and all(isinstance(x, (int, float)) for x in value):
        return len(value)
    return None


@functools.cache
def applicable(path):
    """The keys that apply to an example scene but that it leaves at their defaults."""
    given = flatten(tomllib.loads(path.read_text()))
    return sorted(k for k in load_scene(path) if k not in given and k != "scene.name") or ["scene.description"]


@st.composite
def mutated(draw, paths, huge=False):
    """(path of the example, its flat keys mutated, the list of mutations)."""
    path = draw(st.sampled_from(paths))
    flat = flatten(tomllib.loads(path.read_text()))
    done = []
    for _ in range(draw(st.integers(1, MAX_MUTATIONS))):
        op = draw(st.sampled_from(["delete", "change", "change", "change", "add", "copy", "unknown"]))
        if op == "delete" and flat:
            key = draw(st.sampled_from(sorted(flat)))
            del flat[key]
            done.append(f"del {key}")
        elif op == "change" and flat:
            key = draw(st.sampled_from(sorted(flat)))
            flat[key] = draw(value_for(key, flat[key], huge))
            done.append(f"{key} = {flat[key]!r}")
        elif op == "add":
            # mostly a key that applies to the example but is left at its default, now and then any key
            key = draw(st.sampled_from(applicable(path)) | st.sampled_from(sorted(KEYS)))
            if any(key.startswith(f"{f}.") or f.startswith(f"{key}.") for f in flat):
                continue  # a key that is a table of another (or holds one) is not valid TOML
            flat[key] = draw(value_for(key, flat.get(key, KEYS[key].default), huge))
            done.append(f"{key} = {flat[key]!r}")
        elif op == "copy":
            # one value equal to another of the same shape: tf = t0, centre = start, end = t0 ...
            pairs = [
                (a, b)
                for a in sorted(flat)
                for b in sorted(flat)
                if a != b and shape(flat[a]) == shape(flat[b]) and shape(flat[a]) is not None
            ]
            if pairs:
                a, b = draw(st.sampled_from(pairs))
                flat[a] = flat[b]
                done.append(f"{a} = {b} = {flat[b]!r}")
        elif op == "unknown":
            key = draw(st.sampled_from(["rope.ea", "time.end_", "trajectory.kind2", "solver.threads", "verbose"]))
            flat[key] = 1.0
            done.append(f"{key} = 1.0")
    return path, flat, done


# ---- the properties ---------------------------------------------------------------------------------


class Hang(BaseException):
    """Raised by the alarm; a BaseException, so that ``main`` does not report it as an internal error."""


def _alarm(signum, frame):
    raise Hang()


def run(capfd, argv):
    """Exit code, stderr and the Python warnings of ``main(argv)``; fails on a command that hangs."""
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_S)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse
                code = exc.code
    except Hang:
        pytest.fail(f"{argv[0]} ran longer than {HANG_S} s on {Path(argv[1]).read_text()}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    _, err = capfd.readouterr()
    event(f"{argv[0]}: exit {code}")  # the statistics show how many got how far
    return code, err, [str(w.message) for w in caught]


NAMED = re.compile(r"^ffcontrol: [a-z ]+: (\S+?):? ")


def assert_refusal_is_one_line(code, err, scene_file, mutations):
    assert code in (0, 2, 3), f"exit {code} after {mutations}:\n{err}"
    if code == 0:
        assert err == "", f"stderr on success after {mutations}:\n{err}"
        return
    lines = err.splitlines()
    assert len(lines) == 1 and err.endswith("\n") and lines[0].startswith("ffcontrol: "), (
        f"exit {code} after {mutations}, stderr not one line:\n{err}"
    )
    if code == 2:
        m = NAMED.match(lines[0])
        assert m, f"refusal does not name a key after {mutations}: {lines[0]}"
        named = m.group(1)
        # a key of the schema, a table, the unknown key the mutation put in, or the file itself
        assert (
            named in KEYS
            or named in TABLES
            or named == str(scene_file)
            or any(named == mu.split(" ")[0] for mu in mutations)
        ), f"refusal names {named!r}, not a key, after {mutations}: {lines[0]}"


def no_nan(text):
    def refuse(c):
        raise ValueError(f"summary.json holds {c}")

    json.loads(text, parse_constant=refuse)


# derandomized: the same examples every run; no shrinking: a failing example is small already (one to three
# mutations), and shrinking a hang would rerun it again and again
CHECK_SETTINGS = settings(
    max_examples=400,
    deadline=None,
    derandomize=True,
    database=None,
    phases=(Phase.explicit, Phase.generate),
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@CHECK_SETTINGS
@given(case=mutated(CHECK_EXAMPLES, huge=MEMORY_ESTIMATE))
def test_check_refuses_every_mutation_clearly(capfd, tmp_path, case):
    path, flat, mutations = case
    # the discrete examples are planned by `check` itself: keep that quick; the others keep moderate meshes
    # (or huge ones, refused by the memory estimate)
    if path.stem in ("ex3_15_carriage", "ex3_17_crane"):
        _clamp(flat, time_max=60, keep_huge=MEMORY_ESTIMATE)
    else:
        _clamp(flat, space_max=60, time_max=200, keep_huge=MEMORY_ESTIMATE, outputs=False)
    scene_file = tmp_path / path.name
    scene_file.write_text(dump(flat))
    code, err, caught = run(capfd, ["check", str(scene_file)])
    assert_refusal_is_one_line(code, err, scene_file, mutations)
    assert not caught, f"warnings after {mutations}: {caught}"


def _clamp(flat, space_max=10, time_max=40, keep_huge=False, outputs=True):
    """Keep valid mesh sizes small (invalid ones stay as they are: they must be refused)."""

    def small(v, most):
        if isinstance(v, int) and not isinstance(v, bool) and v > 0 and not (keep_huge and v in HUGE):
            return min(v, most)
        return v

    for key, value in list(flat.items()):
        if key in MESH_KEYS:
            flat[key] = small(value, time_max if key in ("time.elements", "verify.steps") else space_max)
        elif key == "membrane.elements" and isinstance(value, list):
            flat[key] = [small(v, min(space_max, 3)) for v in value]
        elif outputs and key.startswith("output.") and value is True:
            flat[key] = False  # no plots, animation or verification here: they are slow
    return flat


PLAN_SETTINGS = settings(
    max_examples=180,
    deadline=None,
    derandomize=True,
    database=None,
    phases=(Phase.explicit, Phase.generate),
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@PLAN_SETTINGS
@given(case=mutated(PLAN_EXAMPLES))
def test_plan_writes_finite_results_or_nothing(capfd, tmp_path_factory, case):
    path, flat, mutations = case
    _clamp(flat)
    where = tmp_path_factory.mktemp("plan")
    scene_file = where / path.name
    scene_file.write_text(dump(flat))
    out = where / "out"
    # --executor only matters to a transport scene: solve its ropes in this process
    code, err, caught = run(capfd, ["plan", str(scene_file), "--out", str(out), "--executor", "serial"])
    assert_refusal_is_one_line(code, err, scene_file, mutations)
    assert not caught, f"warnings after {mutations}: {caught}"
    left = sorted(p.name for p in where.iterdir() if p != scene_file)
    if code != 0:
        assert left == [], f"exit {code} after {mutations} left {left}"
        return
    assert left == ["out"], f"beside the result folder after {mutations}: {left}"
    with np.load(out / "result.npz") as res:
        for name in res.files:
            a = res[name]
            if a.dtype.kind in "fc":
                assert np.all(np.isfinite(a)), f"{name} is not finite after {mutations}"
    no_nan((out / "summary.json").read_text())
