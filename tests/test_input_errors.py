"""Every input refused clearly, nothing hangs: one line naming the key or option, exit 2, nothing written.

The executor of a transport scene (``solver.executor``, ``--executor``), the command-line numbers
(``--workers``, ``--elements``, ``--carriage``, ``--repeat``) and the scene values that the layers below the
scene would otherwise refuse with a NumPy warning, a traceback or not at all.
"""

import json
import socket
import subprocess
import sys
import time
import warnings

import pytest

from ffcontrol.cli import main
from ffcontrol.scene import SceneError, load_scene

TRANSPORT = "ex5_3_cooperative"
# a transport small enough to plan in a second
SMALL = ["rope.elements=4", "time.elements=40"]


def run(capfd, *args):
    """Exit code, stderr and the Python warnings of one command (argparse's exit counts as its code)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:
            code = exc.code
    _, err = capfd.readouterr()
    return code, err, [str(w.message) for w in caught]


def refused(capfd, tmp_path, example, stem, overrides, key, code=2, command="plan"):
    """Run ``command`` with ``--set`` overrides; assert one line naming ``key``, the code, nothing written."""
    out = tmp_path / "out"
    args = [command, example(stem)] + (["--out", out] if command == "plan" else [])
    for o in overrides:
        args += ["--set", o]
    got, err, caught = run(capfd, *args)
    assert got == code, err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert f": {key}: " in err, err
    assert not caught, caught
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == []
    return err


def closed_port():
    """A local TCP port nothing listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# ---- solver.executor ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "value",
    [
        '"bogus"',
        '""',
        '"Process"',
        '"dask://"',
        '"dask://host"',
        '"dask://host:0"',
        '"dask://host:65536"',
        '"dask://host:80x"',
        '"dask://bad_host:8786"',
        '"dask://300.1.1.1:8786"',
        '"dask://[::zz]:8786"',
        '"tcp://127.0.0.1:8786"',
        "3",
    ],
)
def test_executor_is_refused_at_load(capfd, tmp_path, example, value):
    err = refused(capfd, tmp_path, example, TRANSPORT, [f"solver.executor={value}"], "solver.executor")
    assert "solver.executor: " in err


def test_executor_bogus_does_not_hang(tmp_path, example):
    """A scheduler file called 'bogus' that does not exist is refused at once, not waited for."""
    t = time.perf_counter()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ffcontrol",
            "plan",
            str(example(TRANSPORT)),
            "--out",
            str(tmp_path / "o"),
            "--set",
            'solver.executor="bogus"',
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "solver.executor: " in proc.stderr
    assert time.perf_counter() - t < 60 and not (tmp_path / "o").exists()


def test_executor_accepts_what_it_documents(tmp_path, example):
    sched = tmp_path / "scheduler.json"
    sched.write_text(json.dumps({"address": "tcp://127.0.0.1:8786"}))
    for value in (
        "serial",
        "process",
        "dask://localhost:8786",
        "dask://10.0.0.7:1",
        "dask://[::1]:65535",
        "dask://node-3.cluster.example.org:8786",
        str(sched),
    ):
        assert load_scene(example(TRANSPORT), [f'solver.executor="{value}"'])["solver.executor"] == value


@pytest.mark.parametrize(
    "content, why",
    [("{", "cannot read it as JSON"), ('{"port": 1}', 'no "address"'), ('["tcp://127.0.0.1:1"]', 'no "address"')],
)
def test_executor_scheduler_file_must_hold_an_address(capfd, tmp_path, example, content, why):
    sched = tmp_path.parent / f"{tmp_path.name}-scheduler.json"
    sched.write_text(content)
    err = refused(capfd, tmp_path, example, TRANSPORT, [f'solver.executor="{sched}"'], "solver.executor")
    assert why in err


def test_executor_option_goes_through_the_same_check(capfd, tmp_path, example):
    code, err, _ = run(capfd, "plan", example(TRANSPORT), "--out", tmp_path / "o", "--executor", "bogus")
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("ffcontrol: invalid input: --executor: must be serial, process, dask://HOST:PORT")
    assert not (tmp_path / "o").exists()


def test_dask_scheduler_that_does_not_answer_is_refused_quickly(capfd, tmp_path, example):
    pytest.importorskip("distributed")
    port = closed_port()
    sched = tmp_path.parent / f"{tmp_path.name}-scheduler.json"
    sched.write_text(json.dumps({"address": f"tcp://127.0.0.1:{port}"}))
    for how in (
        ["--set", f'solver.executor="dask://127.0.0.1:{port}"'],
        ["--executor", f"dask://127.0.0.1:{port}"],
        ["--set", f'solver.executor="{sched}"'],
    ):
        t = time.perf_counter()
        code, err, _ = run(
            capfd,
            "plan",
            example(TRANSPORT),
            "--out",
            tmp_path / "o",
            *how,
            "--set",
            "solver.executor_timeout=0.3",
            *sum((["--set", s] for s in SMALL), []),
        )
        assert code == 2, err
        assert err.count("\n") == 1 and f"no dask scheduler answers at tcp://127.0.0.1:{port} within 0.3 s" in err
        assert ("--executor: " if how[0] == "--executor" else "solver.executor: ") in err
        assert time.perf_counter() - t < 8  # the timeout, the dask import and a little
        assert not (tmp_path / "o").exists()


def test_dask_scheduler_file_reaches_the_cluster(example, tmp_path):
    distributed = pytest.importorskip("distributed")
    from ffcontrol.executors import open_pool
    from ffcontrol.transport_problem import ExecutorOptions

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cl:
        sched = tmp_path / "scheduler.json"
        sched.write_text(json.dumps({"address": cl.scheduler_address}))
        scene = load_scene(example(TRANSPORT), [f'solver.executor="{sched}"'])
        pool, how, close = open_pool(ExecutorOptions.from_scene(scene), jobs=4)
        try:
            assert list(pool.map(abs, [-1, -2, 3])) == [1, 2, 3] and how == f"dask ({sched})"
        finally:
            close()


def test_executor_timeout_is_a_positive_number(capfd, tmp_path, example):
    refused(capfd, tmp_path, example, TRANSPORT, ["solver.executor_timeout=0"], "solver.executor_timeout")
    refused(capfd, tmp_path, example, TRANSPORT, ["solver.executor_timeout=1e9"], "solver.executor_timeout")


def test_api_refuses_bad_workers_and_executor(example):
    from ffcontrol import plan
    from ffcontrol.transport_problem import from_scene

    scene = load_scene(example(TRANSPORT), SMALL)
    for entry in (from_scene, plan):
        with pytest.raises(SceneError, match=r"^--workers: must be an integer >= 1 \(got 0\)$"):
            entry(scene, workers=0)
        with pytest.raises(SceneError, match=r"^--executor: must be serial, process"):
            entry(scene, executor="bogus")


# ---- command-line numbers ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, line",
    [
        (["plan", "SCENE", "--workers", "0"], "--workers: must be >= 1 (got 0)"),
        (["plan", "SCENE", "--workers", "two"], "--workers: must be an integer (got 'two')"),
        (["diagnose", "--elements", "-3"], "--elements: must be >= 1 (got -3)"),
        (["diagnose", "--elements", "41"], "--elements: must be <= 30 (got 41)"),
        (["diagnose", "--carriage", "nan"], "--carriage: must be an angle in [0, pi/2] rad (got nan)"),
        (["diagnose", "--carriage", "inf"], "--carriage: must be an angle in [0, pi/2] rad (got inf)"),
        (["bench", "--repeat", "0"], "--repeat: must be >= 1 (got 0)"),
        (
            ["diagnose", "--discretisation", "cubic"],
            "--discretisation: invalid choice: 'cubic' (choose from 'all', 'lumped', 'consistent', 'trigonometric')",
        ),
        (["plan"], "the following arguments are required: scene"),
    ],
)
def test_bad_option_is_one_line_naming_it(capfd, tmp_path, example, args, line):
    args = [str(example(TRANSPORT)) if a == "SCENE" else a for a in args]
    code, err, _ = run(capfd, *args, *(["--out", tmp_path / "o"] if args[0] == "plan" else []))
    assert code == 2
    assert err == f"ffcontrol: invalid input: {line}\n"  # no usage line before it
    assert list(tmp_path.iterdir()) == []


def test_console_entry_point_option_error(tmp_path, example):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ffcontrol",
            "plan",
            str(example(TRANSPORT)),
            "--workers",
            "0",
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and proc.stderr == "ffcontrol: invalid input: --workers: must be >= 1 (got 0)\n"


# ---- scene values the layers below would refuse late, with a warning, or not at all -----------------

BAD = [
    ("ex4_28_helix_noise", ["trajectory.noise.seed=-1"], "trajectory.noise.seed", "must be >= 0"),
    ("ex4_24_string_line", ["rope.direction=[0.0, 0.0]"], "rope.direction", "must not be zero"),
    ("ex4_24_string_line", ["rope.direction=[1e-200, 0.0]"], "rope.direction", "must not be zero"),
    ("ex5_arm", ["arm.link1.com=0.7"], "arm.link1.com", "must lie on the link, in [0, arm.link1.length = 0.6]"),
    ("ex5_arm", ["arm.link1.com=-0.01"], "arm.link1.com", "must lie on the link"),
    ("ex5_arm", ["arm.link2.com=0.61"], "arm.link2.com", "must lie on the link"),
    ("ex5_arm", ["arm.link2.com=-1.0"], "arm.link2.com", "must lie on the link"),
    ("ex4_29_beam_circle", ["trajectory.tf=2.0"], "trajectory.tf", "must be greater than trajectory.t0"),
    ("ex5_arm", ["trajectory.center=[2.0, 0.0]"], "trajectory.center", "must differ from the start point"),
    (
        "ex4_28_helix_noise",
        ["trajectory.noise.spacing=0.01"],
        "trajectory.noise.spacing",
        "must be at least the time step",
    ),
    ("ex4_28_helix_noise", ["trajectory.noise.spacing=1e-300"], "trajectory.noise.spacing", "at least 1e-12"),
    (
        "ex4_28_helix_noise",
        ["trajectory.t0=-1225662387.26"],
        "trajectory.noise.amplitude",
        "must lie in the time window [0, 10] s",
    ),
    ("ex3_17_crane", ["time.end=5e-324"], "time.elements", "too short to compute with"),
    ("ex5_3_cooperative_optimal", ["time.elements=2"], "time.elements", "at least 3 time elements"),
    ("ex4_31_membrane", ["membrane.size=[1e-300, 0.5]"], "membrane.size", "two positive lengths"),
    ("ex4_26_string_helix", ["trajectory.axis=[0.0, 0.0, 0.0]"], "trajectory.axis", "must not be zero"),
    (TRANSPORT, ["pose.axis=[0.0, 0.0, 0.0]"], "pose.axis", "must not be zero"),
    (TRANSPORT, ["gravity=[0.0, 0.0, 0.0]"], "gravity", "needs gravity"),
    (TRANSPORT, ["body.box=[2.0, 0.0, 2.0]"], "body.box", "three positive numbers"),
    (TRANSPORT, ["body.box=[2.0, -2.0, 2.0]"], "body.box", "three positive numbers"),
    ("ex5_2_pendulum", ["body.box=[2.0, 1e-300, 2.0]"], "body.box", "three positive numbers"),
    ("ex4_24_string_line", ["rope.EA=1e300"], "rope.EA", "at most 1e+12 in magnitude"),
    ("ex4_24_string_line", ["rope.L=1e-300"], "rope.L", "must be at least 1e-12"),
    ("ex4_29_beam_circle", ["trajectory.sweep=1e300"], "trajectory.sweep", "at most 1e+12"),
    ("ex3_17_crane", ["crane.pulley_radius=1e-300"], "crane.pulley_radius", "must be at least 1e-12"),
    ("ex3_17_crane", ["crane.pulley_inertia=1e300"], "crane.pulley_inertia", "at most 1e+12"),
    ("ex3_15_carriage", ["carriage.mass=1e300"], "carriage.mass", "at most 1e+12"),
    (
        "ex4_24_string_line",
        ['trajectory.profile="polynomial"', "trajectory.smoothness=1000000"],
        "trajectory.smoothness",
        "must be <= 20",
    ),
    ("ex4_24_string_line", ["solver.time_quadrature=100000000"], "solver.time_quadrature", "must be <= 10"),
    ("ex4_24_string_line", ["solver.max_iterations=1000000000"], "solver.max_iterations", "must be <= 1000"),
    ("ex4_24_string_line", ["output.snapshots=1000000000"], "output.snapshots", "must be <= 100"),
]


@pytest.mark.parametrize("stem, overrides, key, text", BAD, ids=[" ".join(b[1]) for b in BAD])
def test_scene_value_is_refused_at_load(capfd, tmp_path, example, stem, overrides, key, text):
    command = "check" if stem == "ex5_2_pendulum" else "plan"
    err = refused(capfd, tmp_path, example, stem, overrides, key, command=command)
    assert text in err


def test_inertia_of_no_body_is_refused(capfd, tmp_path, example):
    """Principal moments that break the triangle inequality belong to no body."""
    scene = example("ex5_2_pendulum").read_text().replace("box = [2.0, 2.0, 2.0]", "inertia = [1.0, 1.0, 3.0]")
    path = tmp_path.parent / f"{tmp_path.name}-pendulum.toml"
    path.write_text(scene)
    code, err, caught = run(capfd, "check", path)
    assert code == 2 and err.count("\n") == 1 and "body.inertia: the principal moments" in err and not caught


def test_infeasible_stress_margin_is_refused_before_the_qp(capfd, tmp_path, example):
    """Four pulls of 1.5 MN cannot add up to the 9.8 N the motion leaves: refused at once, not by OSQP's
    100000 iterations (which took minutes)."""
    t = time.perf_counter()
    err = refused(
        capfd,
        tmp_path,
        example,
        "ex5_3_cooperative_optimal",
        ["stress.margin=1.5e6"],
        "stress.margin",
        code=3,
        command="check",
    )
    assert "misses it by" in err and time.perf_counter() - t < 20


def test_carriage_time_step_too_long_for_its_internal_dynamics(capfd, tmp_path, example):
    """A diverging RK4 on the internal dynamics is refused, never written as NaN actuation with exit 0."""
    err = refused(
        capfd, tmp_path, example, "ex3_15_carriage", ["time.end=1000.0", "time.elements=40"], "time.elements", code=3
    )
    assert "too long for the carriage's internal dynamics" in err
