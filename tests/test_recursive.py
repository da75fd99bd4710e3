"""The recursive space-stepping solver (Tab. 4.1, (4.86)-(4.88)) against the simultaneous one."""

from pathlib import Path

import numpy as np
import pytest

from ffcontrol import trajectories as tr
from ffcontrol.planner import plan, plan_problem
from ffcontrol.problem import ContinuumProblem, GivenPath, SolverOptions
from ffcontrol.scene import load_scene
from flexible.models.beam import PlanarBeam
from problems import string_problem as _problem

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _beam(servo=(0, 1, 2), **solver):
    """Ex. 4.29's beam on its 10 x 50 mesh, the fields ``servo`` prescribed at s = L and as many
    components actuated at s = 0."""
    arc = tr.arc([1.0, 0.0, 0.0], [0.0, 0.0], np.pi / 2, profile="composite_step", t0=2.0, tf=4.0)
    return ContinuumProblem(
        kind="beam",
        name="beam",
        scene_name="python",
        model=PlanarBeam(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, gravity=(0.0, 0.0)),
        elements=10,
        t_start=0.0,
        t_end=6.0,
        time_elements=50,
        path=GivenPath(arc),
        servo_components=tuple(servo),
        actuated_components=tuple(servo),
        equilibrium={"anchor": [0.0, 0.0, 0.0], "held": list(servo)},
        solver=SolverOptions(**solver),
    )


def _both(make, *args):
    return plan_problem(make(*args)), plan_problem(make(*args, method="stfem"))


@pytest.mark.parametrize(
    "make, mesh",
    [(_problem, ("line", 25, 75)), (_problem, ("mass", 20, 80)), (_problem, ("helix", 8, 75)), (_beam, ())],
)
def test_same_discrete_solution_as_the_simultaneous_solver(make, mesh):
    rec, sim = _both(make, *mesh)
    assert rec.stats.method == "stfem-recursive" and sim.stats.method == "stfem"
    assert rec.stats.newton.residual < 1e-10  # the whole system's residual, not just the slabs'
    scale = np.abs(sim.u).max()
    assert np.abs(rec.u - sim.u).max() < 1e-8 * scale
    assert np.abs(rec.x - sim.x).max() < 1e-8 * (1 + np.abs(sim.x).max())
    # Rem. 4.20: one slab's iteration matrix against the whole one
    nt, m = rec.stats.mesh.n_t, rec.x.shape[-1]
    assert rec.stats.iteration_matrix == {"simultaneous": sim.stats.unknowns, "slab": 2 * nt * m}
    assert len(rec.stats.newton.per_slab) == rec.stats.mesh.n_s + 1


def test_the_march_is_stable_along_the_slabs():
    """The difference to the simultaneous solution stays at round-off level over 80 slabs of the bar
    (measured 2e-11 m at s = 0, growing polynomially, not exponentially, with the slab count) and each
    slab of the linear bar needs one Newton step."""
    rec, sim = _both(_problem, "bar", 80, 400)
    per_line = np.abs(rec.x - sim.x).max(axis=(0, 2))[::-1]  # from s = L
    assert per_line.max() < 1e-10  # measured 2.0e-11
    assert set(rec.stats.newton.per_slab) == {1}
    assert rec.stats.analytic_relative_error_max == pytest.approx(sim.stats.analytic_relative_error_max, rel=1e-6)


def test_contact_forces_along_the_slab_boundaries():
    """Rem. 4.19: f_i = n(s_i, t).  At s = 0 it is the actuation; at a free end it vanishes; at an end
    mass it is M (g - a), second order in the mesh for a C3 motion."""
    free = plan_problem(_problem("line", 25, 75))
    np.testing.assert_allclose(free.contact[:, 0], -free.u, atol=1e-12 * np.abs(free.u).max())
    assert np.abs(free.contact[:, -1]).max() < 1e-10 * np.abs(free.u).max()
    # a hanging rope at rest: the tension grows linearly towards the top
    assert np.all(np.linalg.norm(free.contact[0, :-1], axis=1) > np.linalg.norm(free.contact[0, 1:], axis=1))
    errors = []
    for ns, nt in ((12, 50), (24, 100)):
        prob = _problem("mass", ns, nt, "composite_step")
        p = plan_problem(prob)
        M, g = prob.model.end.mass, np.asarray(prob.model.gravity)
        expected = M * (g - p.trajectory.acceleration(p.t))
        errors.append(np.abs(p.contact[:, -1] - expected).max())
    assert np.log2(errors[0] / errors[1]) > 1.8, errors


def test_partial_servo_falls_back_to_the_simultaneous_solver():
    p = plan_problem(_beam(servo=(0, 1)))
    assert p.stats.method == "stfem" and p.stats.linear_solver == "direct" and p.contact is None


@pytest.mark.parametrize("method", ["stfem-recursive", "stfem", "moc"])
def test_every_method_reports_the_same_fields(method, tmp_path):
    """One scene, three solvers: the same result arrays and summary fields, and actuations that agree to
    the discretisation error (composite step, Ex. 4.24 at 25 x 75)."""
    import json
    from ffcontrol.cli import main

    out = tmp_path / method
    args = [
        "plan",
        str(EXAMPLES / "ex4_24_string_line.toml"),
        "--out",
        str(out),
        "--set",
        "rope.elements=25",
        "--set",
        "time.elements=75",
        "--set",
        "trajectory.profile='composite_step'",
        "--set",
        f"solver.method='{method}'",
    ]
    assert main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert {"runtime_s", "newton_iterations", "unknowns", "residual"} <= set(summary)
    rope = summary["subsystems"]["rope"]
    assert rope["method"] == method and "iteration_matrix" in rope and rope["newton"]["iterations"] >= 1
    with np.load(out / "result.npz") as z:
        assert {"t", "u", "u_names", "rope.x", "rope.v", "rope.contact", "rope.stretch"} <= set(z.files)
        u = z["u"]
    ref = plan(
        load_scene(
            EXAMPLES / "ex4_24_string_line.toml",
            ["rope.elements=25", "time.elements=75", "trajectory.profile='composite_step'"],
        )
    )
    # the ST-FEM variants solve one discrete problem; the MOC differs by its discretisation error
    # (4.1e-4 measured at this mesh, order 2 under refinement: tests/test_characteristics.py)
    tol = 1e-3 if method == "moc" else 1e-8
    assert np.abs(u - ref.u).max() < tol * np.abs(ref.u).max()
