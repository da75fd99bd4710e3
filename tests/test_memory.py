"""The memory check (ffcontrol.memory): closed-form counts, estimates against what the solvers allocate,
and the refusal of meshes that cannot fit, before anything is built."""

import io
import json
import re
import subprocess
import sys
import textwrap
import tracemalloc

import numpy as np
import pytest

from ffcontrol import memory
from ffcontrol.cli import main
from ffcontrol.footprint import product_counts, spacetime_counts
from ffcontrol.memory import MemoryWarning, available_bytes, current_bytes, estimate, require_fits
from ffcontrol.planner import PlanError
from ffcontrol.scene import Scene, load_scene

ROPES = [  # (example, elements key, n_s, n_t, overrides)
    ("ex4_24_string_line", "rope.elements", 3, 7, []),  # planar string
    ("ex4_26_string_helix", "rope.elements", 4, 5, []),  # 3-D string
    ("ex4_23_bar", "rope.elements", 2, 9, []),  # d = 1
    ("ex4_30_beam_line", "beam.elements", 3, 4, []),  # planar beam
    ("ex4_30_beam_line", "beam.elements", 2, 3, ['beam.servo=["x", "y"]', 'beam.actuation=["fx", "fy"]']),
    ("ex4_24_string_line", "rope.elements", 1, 1, []),
]


def _scene(example, stem, key, n_s, n_t, extra=()):
    return load_scene(
        example(stem), [f"{key}={n_s}", f"time.elements={n_t}", "checks.mesh=false", "checks.causality=false", *extra]
    )


def _system(scene):
    from ffcontrol import planner
    from flexible.spacetime import SpaceTimeSystem

    prep = planner.prepare(scene)
    return SpaceTimeSystem(
        prep["model"],
        prep["mesh"],
        prep["X0"],
        0 * prep["X0"],
        prep["f0"],
        prep["servo"].position,
        servo_components=prep["servo_components"],
        actuated_components=prep["actuated_components"],
    )


@pytest.mark.parametrize("stem, key, n_s, n_t, extra", ROPES, ids=[f"{r[0]}-{r[2]}x{r[3]}-{len(r[4])}" for r in ROPES])
def test_spacetime_counts_are_the_assembled_ones(example, stem, key, n_s, n_t, extra):
    from flexible.spacetime import BlockForwardSubstitution

    system = _system(_scene(example, stem, key, n_s, n_t, extra))
    counts = spacetime_counts(n_s, n_t, system.m, len(system.servo_components))
    J, _ = system.jacobian(system.initial_guess())
    assert counts["unknowns"] == system.size
    assert counts["nonzeros"] == system.nnz
    assert counts["kept"] == J.nnz
    # the natural (line-major) ordering never exceeds the bandwidth of the band-LU bound
    coo = J.tocoo()
    assert np.abs(coo.row - coo.col).max() <= 4 * n_t * system.m + 2 * system.m - 1
    if system.complete:
        march = BlockForwardSubstitution(system.block_ranges()).factor(J)
        assert sum(len(b["diag_pos"]) for b in march._blocks) == counts["diagonal"]


@pytest.mark.parametrize("stem, key, n_s, n_t", [r[:4] for r in ROPES if not r[4]])
def test_time_major_bandwidth(example, stem, key, n_s, n_t):
    """The band-LU bound's ordering: per time node the actuation, then positions and velocities line by line."""
    system = _system(_scene(example, stem, key, n_s, n_t))
    m = system.m
    B = m + 2 * m * (n_s + 1)
    rows, cols = np.full(system.size, -1), np.full(system.size, -1)
    I, Jt, C = np.meshgrid(np.arange(n_s + 1), np.arange(1, n_t + 1), np.arange(m), indexing="ij")
    cols[system._q(I, Jt, C)] = (Jt - 1) * B + m + 2 * m * I + C
    cols[system._v(I, Jt, C)] = (Jt - 1) * B + 2 * m + 2 * m * I + C
    rows[system._mom(I, Jt, C)] = (Jt - 1) * B + 2 * m * I + C
    rows[system._kin(I, Jt, C)] = (Jt - 1) * B + 2 * m * I + m + C
    j, c = np.meshgrid(np.arange(1, n_t + 1), np.arange(m), indexing="ij")
    cols[system._f(j, c)] = (j - 1) * B + c
    rows[system._servo(j, c)] = (j - 1) * B + 2 * m * (n_s + 1) + c
    assert (np.sort(rows) == np.arange(system.size)).all() and (np.sort(cols) == np.arange(system.size)).all()
    coo = system.jacobian(system.initial_guess())[0].tocoo()
    width = np.abs(rows[coo.row] - cols[coo.col]).max()
    assert width <= m * (2 * n_s + 7)
    if n_t >= 2:
        assert width == m * (2 * n_s + 7)


def _product_system(example, n1, n2, nt, p):
    from ffcontrol import membrane
    from ffcontrol.membrane_problem import from_scene
    from flexible.spacetime.product import ProductSystem

    scene = load_scene(
        example("ex4_31_membrane"),
        [
            f"membrane.elements=[{n1},{n2}]",
            f"time.elements={nt}",
            f"membrane.traction_elements={p}",
            "checks.mesh=false",
            "checks.causality=false",
        ],
    )
    prep = membrane.prepare_membrane(from_scene(scene))
    mesh, traj = prep["mesh"], prep["trajectory"]
    basis = membrane.traction_basis(mesh.nodes[mesh.boundaries["left"], 1], prep["knots"])
    return ProductSystem(
        prep["model"],
        mesh,
        prep["t"],
        mesh.nodes.copy(),
        0 * mesh.nodes,
        np.zeros((p + 1, 2)),
        "left",
        "right",
        lambda s, t: s[None] + traj.position(t)[:, None],
        basis=basis,
    )


@pytest.mark.parametrize("n1, n2, nt, p", [(2, 3, 4, 1), (3, 4, 5, 2), (4, 4, 6, 4), (5, 3, 7, 3)])
def test_product_counts_are_the_assembled_ones(example, n1, n2, nt, p):
    system = _product_system(example, n1, n2, nt, p)
    counts = product_counts(n1, n2, nt, p)
    assert counts["unknowns"] == system.size
    assert counts["nonzeros"] == system.nnz
    assert counts["constant"] == system.J_const.nnz
    assert counts["tangent"] == system._tan_keep.sum()
    # time-major ordering, positions and velocities of each node interleaved, the traction after the nodes
    n_n, m, nf, N = system.n_n, system.m, system.n_modes, system.size
    B = 2 * m * n_n + nf * m
    idx = np.arange(N)
    pos = np.empty(N, dtype=np.int64)
    q, v = idx < system.n_field, (idx >= system.n_field) & (idx < 2 * system.n_field)
    f = idx >= 2 * system.n_field
    iq, iv, jf = idx[q], idx[v] - system.n_field, idx[f] - 2 * system.n_field
    pos[q] = iq // (n_n * m) * B + 2 * m * (iq % (n_n * m) // m) + iq % m
    pos[v] = iv // (n_n * m) * B + 2 * m * (iv % (n_n * m) // m) + m + iv % m
    pos[f] = jf // (nf * m) * B + 2 * m * n_n + jf % (nf * m)
    assert (np.sort(pos) == idx).all()
    coo = system.jacobian(system.initial_guess())[0].tocoo()
    width = np.abs(pos[coo.row] - pos[coo.col]).max()
    assert width <= counts["bandwidth"]
    if p == 1:  # both hats reach the first node of the edge: the bound is the bandwidth
        assert width == counts["bandwidth"]


def _warm_then_trace(scene, plan):
    """Bytes the plan allocates at its peak (tracemalloc), after a plan of a tiny mesh paid the imports."""
    warm = Scene(scene)
    for key in ("rope.elements", "beam.elements"):
        if key in warm:
            warm[key] = 2
    if "membrane.elements" in warm:
        warm["membrane.elements"] = [2, 2]
        warm["membrane.traction_elements"] = min(warm["membrane.traction_elements"], 2)  # the same solver
    warm["time.elements"] = 8
    warm["checks.mesh"] = False
    plan(warm)
    tracemalloc.start()
    try:
        plan(scene)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


TRACED = [  # (example, overrides); solvers whose every mesh-sized array is a numpy array
    ("ex4_24_string_line", ["rope.elements=60", "time.elements=180"]),  # recursive
    ("ex4_24_string_line", ["rope.elements=30", "time.elements=90", "solver.method=stfem"]),  # march
    ("ex4_24_string_line", ["rope.elements=60", "time.elements=180", "solver.method=moc"]),
    ("ex4_23_bar", ["rope.elements=40", "time.elements=200", "solver.method=moc"]),  # Riemann invariants
    ("ex4_30_beam_line", ["beam.elements=20", "time.elements=100", "solver.method=stfem"]),
    ("ex4_26_string_helix", ["rope.elements=30", "time.elements=150"]),
    # the membrane's space march (a nodal traction on a strip)
    (
        "ex4_31_membrane",
        ["membrane.elements=[6,6]", "membrane.traction_elements=6", "membrane.size=[0.1,0.5]", "time.elements=40"],
    ),
]


@pytest.mark.parametrize("stem, sets", TRACED, ids=["-".join(t[1]) for t in TRACED])
def test_estimate_is_what_the_solver_allocates(example, stem, sets):
    """Against the exact, deterministic peak of the bytes the plan allocates (tracemalloc sees every numpy
    array): the estimate counts those arrays, so it must come within 10 % below (the small objects of a plan,
    some 100 kB, are not counted) and at most twice above (where it counts generously, e.g. temporaries
    that numpy's temporary elision saves)."""
    from ffcontrol import kinds

    scene = load_scene(example(stem), sets)
    est = estimate(scene)
    traced = _warm_then_trace(scene, kinds.get(scene["scene.kind"]).plan)
    assert 0.9 * traced <= est.total <= 2.0 * traced, (est.total, traced, est.items)


_RSS_SCRIPT = textwrap.dedent("""
    import json, resource, sys
    from ffcontrol.scene import Scene, load_scene
    from ffcontrol import kinds
    from ffcontrol.memory import current_bytes, estimate
    scene = load_scene(sys.argv[1], sys.argv[2:])
    run = kinds.get(scene["scene.kind"]).plan
    warm = Scene(scene)
    for key in ("rope.elements", "beam.elements"):
        if key in warm:
            warm[key] = 2
    if "membrane.elements" in warm:
        warm["membrane.elements"] = [2, 2]
    warm["time.elements"] = 8
    warm["checks.mesh"] = False
    run(warm)
    est = estimate(scene)

    def hwm():
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    try:       # reset the peak to the current resident size (Linux >= 4.0)
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        before = current_bytes()
    except OSError:
        before, hwm = max(current_bytes(), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024), None
    run(scene)
    peak = hwm() if hwm else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(json.dumps({"increment": peak - before, "total": est.total, "lower": est.lower}))
""")


@pytest.mark.parametrize(
    "stem, sets",
    [
        ("ex4_24_string_line", ["rope.elements=100", "time.elements=300"]),
        ("ex4_31_membrane", ["membrane.elements=[4,4]", "time.elements=32"]),
    ],
)
def test_estimate_bounds_the_resident_memory(example, stem, sets):
    """A fresh process: the peak resident memory a plan adds (after a tiny plan paid the libraries' first use).

    RSS also holds what glibc keeps of freed blocks below its dynamic mmap threshold (up to 15 % more than
    the arrays in the measurements of the report), and for the membrane SuperLU's factors, which only the
    bounds know: the estimate must be within a factor of 2 of what was used, and the sparse LU's lower
    bound below it.
    """
    out = subprocess.run(
        [sys.executable, "-c", _RSS_SCRIPT, str(example(stem)), *sets], capture_output=True, text=True, check=True
    )
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert 0.5 * got["increment"] <= got["total"] <= 2 * got["increment"], got
    if got["lower"] < got["total"]:  # a sparse LU: its lower bound is certainly used
        assert got["lower"] <= got["increment"], got


HUGE = [
    ("ex4_24_string_line", "rope.elements=100000000", "rope.elements"),
    ("ex4_24_string_line", "time.elements=100000000", "time.elements"),
    ("ex4_31_membrane", "membrane.elements=[3000,3000]", "membrane.elements"),
    ("ex4_30_beam_line", "beam.elements=100000000", "beam.elements"),
    ("ex5_3_cooperative", "rope.elements=100000000", "rope.elements"),
    ("ex5_arm", "time.elements=100000000", "time.elements"),
]


@pytest.fixture
def nothing_built(monkeypatch):
    """Fail if anything sized by the mesh is started: the equilibrium, the membrane's mesh, the body's QP."""
    import ffcontrol.cascade
    import ffcontrol.planner
    import flexible.spacetime.elements

    def boom(*args, **kwargs):
        raise AssertionError("built something before the memory check")

    monkeypatch.setattr(ffcontrol.planner, "static_equilibrium", boom)
    monkeypatch.setattr(flexible.spacetime.elements, "rectangle_mesh", boom)
    monkeypatch.setattr(ffcontrol.cascade, "prepare_transport", boom)


@pytest.mark.parametrize("command", ["check", "plan"])
@pytest.mark.parametrize("stem, override, key", HUGE, ids=[h[1] for h in HUGE])
def test_huge_meshes_are_refused_before_anything_is_built(
    capsys, tmp_path, example, nothing_built, command, stem, override, key
):
    out = tmp_path / "out"
    args = [command, str(example(stem)), "--set", override] + (["--out", str(out)] if command == "plan" else [])
    code = main(args)
    stdout, err = capsys.readouterr()
    assert code == 3
    assert err.count("\n") == 1 and err.startswith(f"ffcontrol: cannot plan: {key}: the plan needs"), err
    assert "available; use fewer elements" in err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_api_entry_points_refuse_before_building(example, nothing_built):
    import ffcontrol
    from ffcontrol.arm import plan_arm
    from ffcontrol.arm_problem import from_scene as arm_problem
    from ffcontrol.cascade import plan_transport
    from ffcontrol.planner import plan
    from ffcontrol.transport_problem import from_scene as transport_problem

    cases = [
        (plan, "ex4_24_string_line", "rope.elements=100000000"),
        (lambda scene: plan_transport(transport_problem(scene)), "ex5_3_cooperative", "time.elements=100000000"),
        (lambda scene: plan_arm(arm_problem(scene)), "ex5_arm", "beam.elements=100000000"),
        (ffcontrol.plan, "ex4_31_membrane", "membrane.elements=[3000,3000]"),
    ]
    for entry, stem, override in cases:
        with pytest.raises(PlanError, match=f"^{override.split('=')[0]}: the plan needs"):
            entry(load_scene(example(stem), [override]))
    # a membrane's problem holds nothing of the mesh's size, and its kind's planner refuses it as well
    from ffcontrol import kinds
    from ffcontrol.membrane_problem import from_scene

    huge = load_scene(example("ex4_31_membrane"), ["membrane.elements=[3000,3000]"])
    assert from_scene(huge).elements == (3000, 3000)
    with pytest.raises(PlanError, match="^membrane.elements: the plan needs"):
        kinds.get("membrane").plan(huge)


@pytest.mark.parametrize("sets", [[], ["rope.elements=40000"], ['solver.method="stfem"', "solver.workers=1"]])
def test_a_transport_problem_is_estimated_as_its_scene(example, sets):
    """The problem's own estimate (what plan_transport checks) is the scene's: the same figures, the same
    dominant key, the same refusal; the ropes' solver.method is what both count."""
    from ffcontrol.cascade import require_fits as problem_fits
    from ffcontrol.transport_problem import from_scene

    scene = load_scene(example("ex5_3_cooperative"), sets)
    est, problem = estimate(scene), from_scene(scene)
    mine = problem_fits(problem, available=est.total + 1)
    fields = ("total", "lower", "items", "key", "solver", "how", "unknowns", "nonzeros")
    assert [getattr(mine, f) for f in fields] == [getattr(est, f) for f in fields]
    assert est.key == ("rope.elements" if "rope.elements=40000" in sets else "time.elements")
    simultaneous = 'solver.method="stfem"' in sets  # with one worker
    assert ("simultaneous Newton" in est.how) == simultaneous
    assert est.dominant.startswith("1 rope solve at once" if simultaneous else "2 rope solves at once")
    with pytest.raises(PlanError) as scene_says:
        require_fits(scene, available=est.lower - 1)
    with pytest.raises(PlanError) as problem_says:
        problem_fits(problem, available=est.lower - 1)
    assert str(problem_says.value) == str(scene_says.value)


def test_an_arm_problem_is_estimated_as_its_scene(example):
    """plan_arm refuses from the problem's own mesh sizes and solver: the estimate of its scene, key and all."""
    from ffcontrol.arm import require_fits as arm_fits
    from ffcontrol.arm_problem import from_scene

    plenty = 10**15
    simultaneous = ["beam.elements=200", "solver.method='stfem'"]
    for sets, override in (([], None), (simultaneous, None), (simultaneous, "direct")):
        scene = load_scene(example("ex5_arm"), sets + ([f"solver.linear_solver='{override}'"] if override else []))
        of_problem = arm_fits(from_scene(load_scene(example("ex5_arm"), sets), linear_solver=override), plenty)
        of_scene = estimate(scene)
        assert of_problem.total == of_scene.total > 0 and of_problem.items == of_scene.items
        assert (of_problem.key, of_problem.solver, of_problem.lower) == (of_scene.key, of_scene.solver, of_scene.lower)
    # the direct solver's LU has only bounds; the default mesh is led by its time elements, this one by the beam's
    assert of_problem.lower < of_problem.total and of_problem.key == "beam.elements"
    with pytest.raises(PlanError, match="^beam.elements: the plan needs at least"):
        arm_fits(from_scene(scene), of_problem.lower - 1)


def test_require_fits_against_the_available_memory(example):
    scene = load_scene(example("ex4_24_string_line"))
    est = require_fits(scene, available=10 * 1024**3)
    assert est.total == est.lower > 0 and est.solver == "stfem-recursive"
    with pytest.raises(PlanError) as info:
        require_fits(scene, available=est.total - 1)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"{est.key}: the plan needs an estimated")
    assert memory.fmt(est.total) in msg and "are available; use fewer elements" in msg


def test_sparse_lu_is_refused_on_its_lower_bound_and_warned_on_its_upper(example, monkeypatch):
    scene = load_scene(example("ex4_31_membrane"), ["membrane.elements=[6,6]", "time.elements=48"])
    est = estimate(scene)
    assert est.lower < est.total
    assert est.lower >= 12 * est.nonzeros  # the factors hold at least the Jacobian's entries
    with pytest.raises(PlanError, match="membrane.elements: the plan needs at least"):
        require_fits(scene, available=est.lower - 1)
    buf = io.StringIO()
    require_fits(scene, available=(est.lower + est.total) // 2, out=buf)
    assert buf.getvalue().startswith("warning: membrane.elements: the plan may need up to")
    monkeypatch.setattr(memory, "_WARNED", set())  # a warning is given once per process
    with pytest.warns(MemoryWarning):
        require_fits(scene, available=(est.lower + est.total) // 2)


def test_dominant_key(example):
    def key(stem, *sets):
        return estimate(load_scene(example(stem), list(sets))).key

    assert key("ex4_24_string_line", "rope.elements=100000") == "rope.elements"
    assert key("ex4_24_string_line", "time.elements=100000") == "time.elements"
    assert key("ex4_30_beam_line", "beam.elements=100000") == "beam.elements"
    assert key("ex4_31_membrane") == "membrane.elements"  # the LU grows with the square of the nodes


def test_check_prints_the_computed_estimate(capsys, example):
    for stem in ("ex4_24_string_line", "ex4_31_membrane", "ex5_3_cooperative"):
        assert main(["check", str(example(stem))]) == 0
        out = capsys.readouterr().out
        assert "memory: the plan needs" in out and "this process holds now" in out and "available" in out
        for canned in ("130 bytes", "70 MB", "885 MB"):
            # a whole figure, not the tail of another ("370 MB" is what the process may hold)
            assert not re.search(rf"(?<![\d.]){canned}", out), canned
    main(["check", str(example("ex4_31_membrane"))])
    assert "at least" in capsys.readouterr().out


def test_machine_numbers():
    assert available_bytes() > 0 and current_bytes() > 10 * 1024**2
