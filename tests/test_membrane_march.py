"""The membrane's space march: the line ordering of the product system, the block forward substitution
that solves Newton's steps in it, and the chord method where the traction is coarser than the edge."""

import dataclasses
import json

import numpy as np
import pytest

from ffcontrol.cli import examples_dir, main
from ffcontrol.footprint import estimate_membrane
from ffcontrol.membrane import plan_membrane, prepare_membrane, traction_basis
from flexible.spacetime.lines import LineMarch, line_ordering
from flexible.spacetime.product import ProductSystem

from membrane_problems import membrane_problem

EXAMPLE = examples_dir() / "ex4_31_membrane.toml"


def _system(n, n_t, p, size=(0.5, 0.5), actuated="left", prescribed="right"):
    """The product system of Ex. 4.31 on n x n x n_t elements with p traction pieces."""
    problem = dataclasses.replace(membrane_problem(n, n_t, traction_elements=p, check_mesh=False), size=size)
    prep = prepare_membrane(problem)
    mesh, traj = prep["mesh"], prep["trajectory"]
    basis = traction_basis(mesh.nodes[mesh.boundaries[actuated], 1], prep["knots"])
    return ProductSystem(
        problem.model,
        mesh,
        prep["t"],
        mesh.nodes.copy(),
        np.zeros_like(mesh.nodes),
        np.zeros((p + 1, 2)),
        actuated,
        prescribed,
        lambda s, t: s[None] + traj.position(t)[:, None, :],
        basis=basis,
    )


def _strip(n, n_t, **solver):
    """Ex. 4.31 on a strip a fifth as long across (0.1 x 0.5) with a nodal traction: the Cauchy problem from
    the prescribed edge amplifies the finest modes of the edge by exp(pi n a_1 / a_2) = 12 only (n = 4)."""
    return dataclasses.replace(membrane_problem(n, n_t, traction_elements=n, **solver), size=(0.1, 0.5))


def test_the_line_ordering_makes_the_jacobian_block_lower_triangular():
    """At a deformed state of 4 x 4 x 8 elements with a nodal traction: nothing above the diagonal blocks
    of the line ordering, every block square and well conditioned, and the march solves the whole system
    to round-off (backward error); the lines in the opposite order (from the actuated edge) leave entries
    above the blocks."""
    system = _system(4, 8, 4)
    rng = np.random.default_rng(3)
    z = system.initial_guess() + 1e-2 * rng.standard_normal(system.size)
    J, R = system.jacobian(z)
    order = line_ordering(system)
    assert len(order.ranges) == 4 + 2 and order.ranges[-1][1] == system.size
    assert order.entries_above_blocks(J) == 0
    P = order.permute(J)
    for r0, r1 in order.ranges:
        block = P[r0:r1, r0:r1].toarray()
        assert np.linalg.cond(block, 1) < 1e6, (r0, r1)
    assert [len(line) for line in order.lines] == [5] * 5
    np.testing.assert_array_equal(order.lines[0], system.pre)
    dz = LineMarch(order).factor(J).solve(R)
    assert np.abs(J @ dz - R).max() < 1e-14 * abs(J).sum(axis=1).max() * np.abs(dz).max()
    # the same blocks taken from the actuated edge: the momentum balance of a line then reaches a later one
    reverse = dataclasses.replace(
        order,
        rows=np.concatenate([order.rows[r0:r1] for r0, r1 in order.ranges[::-1]]),
        cols=np.concatenate([order.cols[r0:r1] for r0, r1 in order.ranges[::-1]]),
        ranges=[(system.size - r1, system.size - r0) for r0, r1 in order.ranges[::-1]],
    )
    assert reverse.entries_above_blocks(J) > 0


def test_no_line_ordering_without_a_nodal_traction_or_across_adjacent_edges():
    """A traction coarser than the edge leaves the prescribed line with more unknowns than equations, and an
    actuated edge next to the prescribed one is not the last line from it: both are refused, saying why."""
    with pytest.raises(ValueError, match="2 modes along the actuated boundary and that boundary 5 nodes"):
        line_ordering(_system(4, 8, 1))
    with pytest.raises(ValueError, match="not the line of nodes farthest"):
        line_ordering(_system(3, 8, 3, prescribed="bottom"))


@pytest.mark.parametrize(
    "problem",
    [
        pytest.param(lambda **s: _strip(4, 20, **s), id="strip 4x4x20, nodal traction"),
        pytest.param(lambda **s: membrane_problem(2, 20, traction_elements=2, **s), id="Ex. 4.31 2x2x20, nodal"),
    ],
)
def test_march_and_direct_give_the_same_plan(problem):
    """Newton with the space march and with a new sparse LU at every step: the same traction and positions to
    1e-9 (relative), on a nonlinear motion (the edge moves by 1.41 m) that takes several Newton steps."""
    march, direct = plan_membrane(problem()), plan_membrane(problem(linear_solver="direct"))
    assert (march.stats.linear_solver, direct.stats.linear_solver) == ("march", "direct")
    assert march.stats.newton.iterations >= 3
    assert march.stats.newton.factorisations == march.stats.newton.iterations
    scale = np.abs(direct.traction).max()
    assert scale > 0.1
    np.testing.assert_allclose(march.traction, direct.traction, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(march.x, direct.x, rtol=0, atol=1e-9 * np.abs(direct.x).max())


def test_a_coarse_traction_falls_back_to_the_chord_method(tmp_path, capsys):
    """``solver.linear_solver = "march"`` (the default) with one traction piece along a 2-element edge runs the
    chord method and the summary says so; with a nodal traction it marches; the check names what will run."""
    runs = {}
    for p in (1, 2):
        out = tmp_path / f"p{p}"
        argv = ["plan", str(EXAMPLE), "--out", str(out), "--set", "membrane.elements=[2, 2]"]
        argv += ["--set", "time.elements=20", "--set", f"membrane.traction_elements={p}"]
        assert main(argv) == 0
        runs[p] = json.loads((out / "summary.json").read_text())["subsystems"]["membrane"]
    assert runs[1]["linear_solver"] == "chord" and runs[1]["newton"]["factorisations"] == 1
    assert runs[2]["linear_solver"] == "march"
    assert runs[2]["newton"]["factorisations"] == runs[2]["newton"]["iterations"]
    capsys.readouterr()
    assert main(["check", str(EXAMPLE), "--set", "membrane.elements=[2, 2]", "--set", "time.elements=20"]) == 0
    assert "one sparse LU" in capsys.readouterr().out
    argv = ["check", str(EXAMPLE), "--set", "membrane.elements=[2, 2]", "--set", "membrane.traction_elements=2"]
    assert main(argv) == 0
    assert "marched line by line" in capsys.readouterr().out


def test_the_linear_solver_key_of_a_membrane(capsys, tmp_path):
    """``solver.linear_solver`` takes march, chord and direct for a membrane (or ``plan(scene, linear_solver=...)``),
    and chord for no other kind."""
    from ffcontrol import load_scene, plan

    argv = ["check", str(EXAMPLE), "--set", "membrane.elements=[2, 2]", "--set", "solver.linear_solver=chord"]
    assert main(argv) == 0
    capsys.readouterr()
    scene = load_scene(EXAMPLE, ["membrane.elements=[2, 2]", "time.elements=20", "solver.linear_solver='direct'"])
    assert plan(scene).stats.linear_solver == "direct"
    assert plan(scene, linear_solver="chord").stats.linear_solver == "chord"
    bar = examples_dir() / "ex4_23_bar.toml"
    assert main(["check", str(bar), "--set", "solver.linear_solver=chord"]) == 2
    assert "solver.linear_solver: must be one of march, direct" in capsys.readouterr().err


def test_the_memory_estimate_follows_the_solver_that_runs():
    """At the thesis's mesh with a nodal traction the march needs a fraction of the sparse LU's memory; with
    one traction piece "march" is estimated as the chord method that then runs."""
    march, chord = estimate_membrane(10, 10, 80, 10, "march"), estimate_membrane(10, 10, 80, 10, "chord")
    assert "space march" in march["solver"] and "sparse LU" in chord["solver"]
    assert march["total"] < 0.3 * chord["total"] and march["total"] < chord["lower"] * 1.5
    assert estimate_membrane(10, 10, 80, 1, "march") == estimate_membrane(10, 10, 80, 1, "chord")
