"""The carrier that moves a rope's top (``rope.carrier.mass``): its path is the top's, and its drive
force closes the momentum balance of carrier, rope and end mass."""

import json

import numpy as np
import pytest

import ffcontrol
from ffcontrol.cli import main
from ffcontrol.scene import examples_dir, load_scene

MESH = ["rope.elements=12", "time.elements=48"]


def _plan(*sets):
    scene = load_scene(examples_dir() / "ex4_25_string_mass.toml", MESH + list(sets))
    return scene, ffcontrol.plan(scene)


def test_the_drive_force_closes_the_momentum_balance():
    """d/dt (momentum of carrier, rope and end mass) = drive force + total weight: a conservation law
    that the carrier's force must satisfy, computed here from the nodal velocities alone."""
    scene, p = _plan("rope.carrier.mass=3")
    c = p.carrier
    rhoA, M, g = scene["rope.rhoA"], scene["rope.end.mass"], np.array(scene["gravity"])
    w = np.full(len(p.s), p.s[1] - p.s[0])
    w[[0, -1]] *= 0.5
    momentum = rhoA * np.einsum("s,tsd->td", w, p.v) + M * p.v[:, -1] + c.mass * c.v
    rate = np.gradient(momentum, p.t, axis=0, edge_order=2)
    weight = (rhoA * scene["rope.L"] + M + c.mass) * g
    assert np.abs(rate - c.f - weight).max() < 5e-3 * np.abs(c.f).max()  # 1.5e-3 at this mesh
    # and without the carrier's own mass the balance fails by its inertia and weight
    assert np.abs(rate - p.u - (rhoA * scene["rope.L"] + M) * g).max() > 0.1 * np.abs(c.f).max()


def test_a_massless_carrier_is_driven_by_the_applied_force_along_the_top_path():
    _, p = _plan("rope.carrier.mass=0")
    assert np.array_equal(p.carrier.f, p.u)
    assert np.array_equal(p.carrier.x, p.x[:, 0]) and np.array_equal(p.carrier.v, p.v[:, 0])


def test_the_result_holds_the_carrier_and_its_limits(tmp_path):
    args = ["plan", str(examples_dir() / "ex4_25_string_mass.toml"), "--out", str(tmp_path / "o")]
    for s in MESH + ["rope.carrier.mass=2", "limits.carrier_speed_max=5", "limits.carrier_accel_max=50"]:
        args += ["--set", s]
    assert main(args) == 0
    r = np.load(tmp_path / "o" / "result.npz")
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert {f"rope.carrier.{k}" for k in "xvaf"} <= set(r.files)
    carrier = summary["subsystems"]["rope"]["carrier"]
    assert carrier["mass_kg"] == 2.0
    assert carrier["peak_speed_m_s"] == pytest.approx(np.linalg.norm(r["rope.carrier.v"], axis=1).max())
    lim = summary["limits"]
    assert lim["limits.carrier_speed_max"]["peak"] == pytest.approx(carrier["peak_speed_m_s"])
    assert lim["limits.carrier_accel_max"]["peak"] == pytest.approx(carrier["peak_acceleration_m_s2"])


def test_without_a_carrier_mass_there_is_no_carrier_output():
    _, p = _plan()
    assert p.carrier is None and not any("carrier" in k for k in p.arrays())


def test_every_transport_rope_has_its_carrier():
    scene = load_scene(
        examples_dir() / "ex5_3_cooperative.toml", ["rope.elements=4", "time.elements=40", "rope.carrier.mass=1.5"]
    )
    p = ffcontrol.plan(scene)
    for r in p.ropes:
        assert r.carrier is not None and r.carrier.mass == 1.5
        assert f"{r.name}.carrier.f" in p.arrays()
        g = np.array(scene["gravity"])
        assert np.allclose(r.carrier.f, 1.5 * (r.carrier.a - g) + r.u)


def test_the_carrier_acceleration_joins_the_fastest_search(tmp_path):
    args = ["fastest", str(examples_dir() / "ex4_25_string_mass.toml"), "--out", str(tmp_path / "f")]
    for s in ["rope.elements=12", "time.elements=96", "rope.carrier.mass=2", "limits.carrier_accel_max=12"]:
        args += ["--set", s]
    assert main(args) == 0
    found = json.loads((tmp_path / "f" / "summary.json").read_text())["fastest"]
    assert found["binding"] == "limits.carrier_accel_max" and found["duration_s"] < 2.0
