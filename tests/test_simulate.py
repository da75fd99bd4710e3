"""Forward simulation of the pendulum of Ex. 5.2 (a cube on one rope, top fixed): the total energy is
conserved to second order in the time step, the static equilibrium it starts from is exact, and the
``simulate`` command writes its files or refuses a bad scene in one line."""

import json

import numpy as np
import pytest

from ffcontrol import load_scene
from ffcontrol.cli import main
from ffcontrol.output import MARKER
from ffcontrol.scene import SceneError, scene_from_dict
from ffcontrol.pendulum_problem import PendulumProblem
from ffcontrol.simulate import hanging_rotation, simulate, simulate_pendulum
from ffcontrol.verify.options import VerifyOptions
from flexible.models.base import EndCondition
from flexible.models.string import String

STEM = "ex5_2_pendulum"


def ex5_2(law="hyperelastic"):
    """Ex. 5.2 written in Python: the cube (a = 2 m, 0.1 kg) on the rope EA = rhoA = L = 1, 20 segments,
    released with (2, -5, 0) m/s."""
    rope = String(1.0, 1.0, 1.0, np.array([0.0, 0.0, -9.81]), law=law, end=EndCondition("mass", mass=0.1))
    J = 0.1 / 12 * 8.0
    return PendulumProblem(rope, 20, (0.0, 0.0, 0.0), 0.1, (J, J, J), (0.0, 0.0, 1.0), (2.0, -5.0, 0.0), 0.0, 5.0)


def test_a_problem_in_python_is_the_examples_problem(example):
    scene = load_scene(example(STEM), ["verify.steps=200"])
    ours, theirs = ex5_2(), PendulumProblem.from_scene(scene)
    for field in ("elements", "top", "mass", "attachment", "velocity", "t_start", "t_end"):
        assert getattr(ours, field) == getattr(theirs, field), field
    np.testing.assert_allclose(ours.inertia, theirs.inertia, rtol=1e-15)
    a, b = simulate_pendulum(ours, VerifyOptions(steps=200)), simulate(scene)
    np.testing.assert_allclose(a.body_position, b.body_position, rtol=0, atol=1e-12)
    assert a.settings["steps"] == b.settings["steps"] == 200


def _pendulum(**tables):
    data = {
        "gravity": [0.0, 0.0, -9.81],
        "time": {"end": 2.0},
        "body": {"mass": 0.1, "box": [2.0, 2.0, 2.0]},
        "pendulum": {},
        "rope": {"EA": 1.0, "rhoA": 1.0, "L": 1.0, "elements": 10},
    }
    for name, value in tables.items():
        if isinstance(value, dict):
            # None removes a key of the base scene
            merged = {**data.get(name, {}), **value}
            data[name] = {k: v for k, v in merged.items() if v is not None}
        else:
            data[name] = value
    return scene_from_dict(data)


@pytest.mark.parametrize(
    "law, drifts",
    [
        ("hyperelastic", (1.32e-4, 3.33e-5, 8.34e-6)),
        ("linear", (5.36e-4, 1.39e-4, 3.49e-5)),
    ],
)
def test_energy_is_conserved_to_second_order(law, drifts):
    """Ex. 5.2 over 5 s with 1000, 2000 and 4000 steps: the largest relative drift of the total energy
    (1.8125 J above the equilibrium) measured 1.32e-4, 3.33e-5, 8.34e-6 (hyperelastic rope; rates
    1.99, 2.00) and 5.36e-4, 1.39e-4, 3.49e-5 (linear rope; rates 1.95, 1.99): the integrator's
    second-order error, not a modelling error, which would not fall with the step."""
    got = []
    for steps in (1000, 2000, 4000):
        sm = simulate_pendulum(ex5_2(law), VerifyOptions(steps=steps)).summary()
        assert sm["energy_start"] == pytest.approx(0.5 * (0.1 + 0.5 / 20) * 29, rel=1e-12)
        got.append(sm["max_relative_energy_drift"])
    rates = np.log2(np.array(got[:-1]) / got[1:])
    assert np.all(rates > 1.8), (got, rates)
    # bounded by twice the measured drifts (a better integrator may do better, not worse)
    assert np.all(np.array(got) < 2 * np.array(drifts)), (got, drifts)


def test_example_swings_and_its_rope_goes_slack():
    """The energy splits between motion, height and stretch and returns; the rope, ten times heavier
    than the cube, is compressed next to the cube around t = 3.35 s (measured: from 3.35 s, 1.2 % of
    the time, least stretch 0.27), which the summary reports."""
    sim = simulate_pendulum(ex5_2(), VerifyOptions(steps=1000))
    sm = sim.summary()
    E = sim.energy
    assert E["kinetic"].min() < 0.5 * E["kinetic"][0] and E["gravity"].max() > 0.3 * E["total"][0]
    assert E["gravity"][0] == E["elastic"][0] == 0.0
    assert sm["slack"]["occurs"] and 3.2 < sm["slack"]["first_t"] < 3.5 and sm["min_stretch"]["value"] < 1
    assert sm["min_stretch"]["s"] > 0.9 and 1.5 < sm["max_body_displacement"] < 2.5
    assert sm["max_relative_energy_drift"] < 2e-4


@pytest.mark.parametrize("case, speed, moved", [("cube", 1e-13, 2e-14), ("tilted", 1.5e-7, 7e-13)])
def test_equilibrium_is_exact(case, speed, moved):
    """Without initial velocity nothing moves.  Measured over 2 s (400 steps): the cube hanging on the
    z axis moves by 1.8e-15 m, its rope masses by 3.6e-15 m at speeds below 1.4e-14 m/s.  An
    off-centre attachment under an inclined gravity, where the body first has to be turned so that
    its centre hangs below the joint: positions change by up to 4.1e-13 m and the rotation by 2.2e-13, but
    the speeds of the body and of the rope mass joined to it reach 4.8e-8 m/s (growing with time and
    as the step shrinks; the other rope masses stay below 1e-14 m/s), with the energy constant to
    1.8e-13 J.  That is the tolerance of Exudyn's modified Newton iteration, not the equilibrium:
    what each step leaves of the residual piles up in the velocities (over 8 s in 6400 steps they
    reach 3.3e-5 m/s with Exudyn's defaults and 6e-10 m/s with a full Newton to 1e-12, while a
    tighter static equilibrium changes nothing); the shared integrator keeps Exudyn's defaults.
    These tilted figures change by a factor of five with the round-off of the static equilibrium (a banded
    against a sparse LU in its Newton iteration gave 5.8e-14 m, 8.7e-9 m/s and 3.4e-14 J; one more Newton
    step on the equilibrium changes nothing), which Exudyn's iteration then amplifies.  The bounds are 2 to 6 times the larger measurements."""
    if case == "cube":
        scene = _pendulum()
    else:
        scene = _pendulum(
            gravity=[1.0, 2.0, -9.0],
            body={"box": None, "inertia": [0.05, 0.07, 0.09]},
            pendulum={"attachment": [0.3, -0.2, 0.8], "top": [1.0, 2.0, 3.0]},
        )
    sim = simulate(scene)
    assert np.abs(sim.body_position - sim.body_position[0]).max() < moved
    assert np.abs(sim.body_rotation - sim.body_rotation[0]).max() < moved
    assert np.abs(sim.rope_x - sim.rope_x[0]).max() < moved
    assert np.abs(sim.rope_v[:, :-1]).max() < 1e-13
    assert np.abs(sim.rope_v).max() < speed and np.abs(sim.body_velocity).max() < speed
    np.testing.assert_allclose(sim.rope_x[0, 0], scene["pendulum.top"], atol=1e-14)
    sm = sim.summary()
    assert sm["max_relative_energy_drift"] is None and sm["max_energy_drift"] < (5e-13 if case == "tilted" else 1e-13)
    if case == "tilted":
        # the centre lies on the rope's line, below the joint
        joint = sim.body_position[0] + sim.body_rotation[0] @ np.array([0.3, -0.2, 0.8])
        g = np.array([1.0, 2.0, -9.0]) / np.linalg.norm([1.0, 2.0, -9.0])
        below = sim.body_position[0] - joint
        np.testing.assert_allclose(below, np.linalg.norm([0.3, -0.2, 0.8]) * g, atol=1e-12)
        np.testing.assert_allclose(joint, sim.rope_x[0, -1], atol=1e-12)


def test_hanging_rotation():
    for a, g in (([0, 0, 1.0], [0, 0, -9.81]), ([0, 0, -1.0], [0, 0, -9.81]), ([0.3, -0.2, 0.8], [1, 2, -9.0])):
        R = hanging_rotation(a, g)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(
            R @ -np.asarray(a) / np.linalg.norm(a), np.asarray(g) / np.linalg.norm(g), atol=1e-14
        )


def test_scene_keys():
    scene = _pendulum()
    assert scene["scene.kind"] == "pendulum" and scene["pendulum.velocity"] == [0.0, 0.0, 0.0]
    with pytest.raises(SceneError, match=r"^pendulum.attachment: missing"):
        _pendulum(body={"box": None, "inertia": [1.0, 1.0, 1.0]})
    with pytest.raises(SceneError, match=r"^time.elements: does not apply"):
        _pendulum(time={"elements": 10})
    with pytest.raises(SceneError, match=r"^body.attachments: does not apply"):
        _pendulum(body={"attachments": [[0.0, 0.0, 1.0]] * 4})
    with pytest.raises(SceneError, match=r"^gravity: a pendulum scene is 3-D"):
        _pendulum(gravity=[0.0, -9.81])
    with pytest.raises(SceneError, match=r"^pendulum.velocity: must have 3 components"):
        _pendulum(pendulum={"velocity": [1.0, 2.0]})


def test_cli_writes_files(capsys, tmp_path, example):
    out = tmp_path / "ex5_2"
    code = main(["simulate", str(example(STEM)), "--out", str(out), "--set", "verify.steps=200"])
    text, err = capsys.readouterr()
    assert code == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ex5_2"]  # no temporary directory left
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "simulation.npz", "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    with np.load(out / "simulation.npz") as res:
        n = len(res["t"])
        assert n == 201 and res["t"][-1] == pytest.approx(5.0)
        assert res["body.position"].shape == (n, 3) and res["body.rotation"].shape == (n, 3, 3)
        assert res["rope.x"].shape == (n, 21, 3) and res["rope.stretch"].shape == (n, 20)
        # released from equilibrium: all of it is the kinetic energy of the cube and of the half
        # rope segment at its end, 1/2 (0.1 + 0.5/20) |(2, -5, 0)|^2
        assert res["energy.total"][0] == pytest.approx(0.5 * (0.1 + 0.5 / 20) * 29, rel=1e-12)
    assert summary["steps"] == 200 and summary["slack"]["occurs"]
    assert "relative drift" in text and "goes slack" in text and text.count("\n") == 3


@pytest.mark.parametrize(
    "override, key",
    [
        ("pendulum.velocty=[1.0, 0.0, 0.0]", "pendulum.velocty"),
        ("rope.EA=-1", "rope.EA"),
        ("time.elements=10", "time.elements"),
    ],
)
def test_cli_bad_key(capsys, tmp_path, example, override, key):
    out = tmp_path / "o"
    code = main(["simulate", str(example(STEM)), "--out", str(out), "--set", override])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1 and key in err, err
    assert list(tmp_path.iterdir()) == []


def test_cli_plan_refuses_a_pendulum_and_simulate_a_plan(capsys, tmp_path, example):
    code = main(["plan", str(example(STEM)), "--out", str(tmp_path / "o")])
    _, err = capsys.readouterr()
    assert code == 2 and "ffcontrol simulate" in err and err.count("\n") == 1
    code = main(["simulate", str(example("ex4_24_string_line")), "--out", str(tmp_path / "o")])
    _, err = capsys.readouterr()
    assert code == 2 and "scene.kind" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []
