"""Planner of the plane-stress membrane (thesis Ex. 4.31): the traction on one edge that moves the opposite edge.

The reference domain is the rectangle ``origin + [0, a_1] x [0, a_2]``.  The
edge ``s_1 = origin_1`` is actuated by an unknown traction field, the edge
``s_1 = origin_1 + a_1`` translates with the trajectory (its displacement
from the reference configuration) and stays straight, and the edges
``s_2 = const`` are free.  The space-time problem is the product assembly
of :mod:`flexible.spacetime.product` on trilinear hexahedra, solved by
Newton.  Its linear steps march in space from the prescribed edge to the actuated one
(:class:`flexible.spacetime.lines.LineMarch`) when the traction has one piece per element of the edge,
and otherwise keep one sparse LU (:class:`flexible.spacetime.march.ChordSolver`): a coarser traction
couples both edges.

Why the traction is interpolated coarsely along the edge
(``membrane.traction_elements``, default 1): with data on the whole
prescribed edge (its position, and zero traction since it is not actuated)
the inverse problem is a Cauchy problem across the membrane.  Along ``s_2``
every mode of wave number ``k`` above ``omega / c`` grows like
``exp(k a_1)`` from that edge to the other, so the discrete problem with a
nodal traction (the thesis's 10 x 10 x 80, 40 480 unknowns) amplifies the
finest modes by ``exp(pi n_2 a_1 / a_2)``: measured condition numbers are in
``docs/membrane.md``.  Prescribing the edge's translation through ``p + 1``
moments along it (``p`` linear pieces, tested with the functions that carry
the traction) keeps what Ex. 4.31 asks for — the edge translates and stays
straight on average and to first order — and leaves the finer shape of the
edge to the forward dynamics, which is well posed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ffcontrol.plan_protocol import PlanMethods
from ffcontrol.errors import PlanError
from ffcontrol.membrane_statistics import MembraneMeshStats, MembraneNewtonStats, MembraneStats, MembraneWaveSpeeds


@dataclass
class MembranePlan(PlanMethods):
    """A planned membrane: nodal fields over space-time and the traction on the actuated edge.

    Attributes
    ----------
    scene_name : str
        The problem's ``scene_name`` (``scene.name`` of a membrane scene).
    t : ndarray (n_t + 1,)
        Time nodes [s].
    s1, s2 : ndarray
        Reference coordinates of the node lines.
    x, v : ndarray (n_t + 1, n_1 + 1, n_2 + 1, 2)
        Positions and velocities.
    traction : ndarray (n_t + 1, p + 1, 2)
        Applied traction (force per unit reference edge length, what the
        actuator applies) at the traction knots ``traction_s2`` of the
        actuated edge, linear in between and in time.
    traction_s2 : ndarray (p + 1,)
        The traction knots along the actuated edge [m].
    gamma : ndarray (n_t + 1, 2)
        Prescribed displacement of the prescribed edge.
    trajectory : ffcontrol.trajectories.Trajectory
        The prescribed displacement as a path.
    stats : ffcontrol.membrane_statistics.MembraneStats or None
        Mesh, Newton, wave speeds, strain, hyperbolicity, edge deviation and momentum balance
        (``summary.json``).
    verification : ffcontrol.verify.Verification or None
        Set by :func:`ffcontrol.verify.verify`.
    kind, name : str
        ``"membrane"``.
    problem : ffcontrol.membrane_problem.MembraneProblem or None
        The problem it solves (its law and rectangle are what the forward check simulates).
    """

    scene_name: str
    t: np.ndarray
    s1: np.ndarray
    s2: np.ndarray
    x: np.ndarray
    v: np.ndarray
    traction: np.ndarray
    traction_s2: np.ndarray
    gamma: np.ndarray
    trajectory: object
    stats: MembraneStats | None = None
    verification: object = None
    kind: str = "membrane"
    name: str = "membrane"
    problem: object = None

    @property
    def u(self):
        """The traction as one column per knot and component, ``(n_t + 1, 2 (p + 1))``."""
        return self.traction.reshape(len(self.t), -1)

    @property
    def u_names(self):
        """Names of the columns of :attr:`u`: ``membrane.tx[k]``, ``membrane.ty[k]`` per knot ``k``."""
        return [f"membrane.t{c}[{k}]" for k in range(len(self.traction_s2)) for c in "xy"]

    def arrays(self):
        """Arrays for ``result.npz``."""
        return {
            "t": self.t,
            "u": self.u,
            "u_names": np.array(self.u_names),
            "membrane.s1": self.s1,
            "membrane.s2": self.s2,
            "membrane.x": self.x,
            "membrane.v": self.v,
            "membrane.traction": self.traction,
            "membrane.traction_s2": self.traction_s2,
            "gamma": self.gamma,
        }

    def summary(self):
        """Content of ``summary.json``."""
        st = self.stats
        out = {
            "scene": self.scene_name,
            "kind": "membrane",
            "runtime_s": st.runtime_s,
            "newton_iterations": st.newton.iterations,
            "unknowns": st.unknowns,
            "residual": st.newton.residual,
            "units": "SI (m, s, kg, N)",
            "u_convention": "traction the actuator applies on the edge s_1 = origin_1, per unit reference "
            "length, at the knots membrane.traction_s2",
            "subsystems": {"membrane": {k: v for k, v in st.to_dict().items() if k != "runtime_s"}},
        }
        if self.verification is not None:
            out["verification"] = self.verification.summary()
        return out


def traction_basis(s2, knots):
    """Hat functions on ``knots`` at the edge nodes ``s2``.

    Parameters
    ----------
    s2 : ndarray (n,)
        Coordinates of the edge nodes [m].
    knots : ndarray (p + 1,)
        Increasing knots of the traction along the same edge [m].

    Returns
    -------
    ndarray (n, p + 1)
        Column ``k``: the piecewise linear function that is 1 at knot ``k`` and 0 at the others.
    """
    return np.stack([np.interp(s2, knots, np.eye(len(knots))[k]) for k in range(len(knots))], axis=1)


def prepare_membrane(problem):
    """Mesh, time nodes, traction knots and the checks that need no solve (causality, mesh).

    Parameters
    ----------
    problem : ffcontrol.membrane_problem.MembraneProblem
        The membrane's inverse problem.

    Returns
    -------
    dict
        ``model``, ``mesh`` (:class:`flexible.spacetime.elements.SpaceMesh`), ``t`` (time nodes),
        ``trajectory``, ``travel_time`` (of the slowest wave across the membrane [s]), ``knots``,
        ``wave_speeds`` and ``window`` (of the motion, or None).

    Raises
    ------
    PlanError
        The window is too short for the waves, the edge is not at rest at the start, or the
        mesh is too fine in time (with the solver's ``check_causality`` and ``check_mesh`` on).
    """
    from flexible.spacetime.elements import rectangle_mesh

    model, traj, options = problem.model, problem.trajectory, problem.solver
    (a1, a2), o = problem.size, problem.origin
    n1, n2 = problem.elements
    mesh = rectangle_mesh(o, [a1, a2], n1, n2)
    t = np.linspace(problem.t_start, problem.t_end, problem.time_elements + 1)
    cL, cT = model.wave_speeds()["plane_stress"]
    travel = a1 / cT
    window = traj.motion_window(t[0], t[-1])
    if options.check_causality and window is not None:
        if window[0] - travel < t[0] - 1e-12 or window[1] + travel > t[-1] + 1e-12:
            raise PlanError(
                f"time.start/time.end: the motion on [{window[0]:g}, {window[1]:g}] s needs actuation "
                f"from {window[0] - travel:.4g} s to {window[1] + travel:.4g} s (the slowest wave, "
                f"c_T = {cT:.4g} m/s, crosses the membrane in {travel:.4g} s); the window is "
                f"[{t[0]:g}, {t[-1]:g}] s"
            )
    _, v0, a0 = traj.evaluate(t[:1])
    if np.abs(v0).max() > 1e-9 or np.abs(a0).max() > 1e-9:
        raise PlanError(
            f"trajectory.t0: the membrane starts at rest at time.start = {t[0]:g} s, so its edge must be at rest there"
        )
    h_t, h_s = t[1] - t[0], min(a1 / n1, a2 / n2)
    if options.check_mesh and cT * h_t / h_s < 0.5:
        raise PlanError(
            f"time.elements: the mesh is too fine in time against the space elements (c_T h_t / h_s "
            f"= {cT * h_t / h_s:.3g} < 1/2: the discrete problem then amplifies the fastest temporal "
            f"modes across the membrane); use at most about "
            f"{int(2 * cT * (t[-1] - t[0]) / h_s)} time elements or set checks.mesh = false"
        )
    p = problem.traction_elements
    knots = o[1] + np.linspace(0.0, a2, p + 1)
    return {
        "model": model,
        "mesh": mesh,
        "t": t,
        "trajectory": traj,
        "travel_time": travel,
        "knots": knots,
        "wave_speeds": model.wave_speeds(),
        "window": window,
    }


def _loss_of_hyperbolicity(system, model, mesh, t, X):
    """Deformation gradients at the quadrature points, and where the acoustic tensor is not positive (or None)."""
    grads = system.gradients(X)  # (n_t, E, P, Q, 2, 2)
    acoustic = model.acoustic_check(grads.reshape(-1, 2, 2))
    if acoustic.min() > 0:
        return grads, acoustic, None
    k, e = np.unravel_index(int(np.argmin(acoustic)), grads.shape[:4])[:2]
    centre = mesh.nodes[mesh.elements[e]].mean(axis=0)
    return (
        grads,
        acoustic,
        (
            f"the acoustic tensor is not positive in the element at s = ({centre[0]:.4g}, "
            f"{centre[1]:.4g}) m between t = {t[k]:.4g} and {t[k + 1]:.4g} s"
        ),
    )


#: the linear solvers of the membrane's Newton steps (``solver.linear_solver``)
LINEAR_SOLVERS = ("march", "chord", "direct")


def _known_linear_solver(name):
    if name not in LINEAR_SOLVERS:
        raise ValueError(
            f"solver.linear_solver: the membrane is solved with {', '.join(repr(n) for n in LINEAR_SOLVERS)} "
            f"(got {name!r})"
        )


def linear_solver(name, system):
    """The linear solver of the membrane's Newton steps, and its name.

    Parameters
    ----------
    name : {"march", "chord", "direct"}
        ``"march"``: block forward substitution in the line order of
        :func:`flexible.spacetime.lines.line_ordering`, from the prescribed edge to the actuated one
        (``"chord"`` when the system has no such ordering: a traction with fewer pieces than the edge
        has elements); ``"chord"``: one sparse LU kept across the steps; ``"direct"``: a new one at
        every step.
    system : flexible.spacetime.product.ProductSystem
        The membrane's space-time system.

    Returns
    -------
    solver : object
        With ``factor``, ``solve`` and ``factorisations``.
    which : str
        The solver that runs.

    Raises
    ------
    ValueError
        An unknown ``name``.
    """
    from flexible.spacetime.lines import LineMarch, line_ordering
    from flexible.spacetime.march import ChordSolver

    _known_linear_solver(name)
    if name == "march":
        try:
            return LineMarch(line_ordering(system)), "march"
        except ValueError:
            name = "chord"  # a coarse traction couples both edges: nothing to march along
    if name == "chord":
        return ChordSolver(), "chord"
    return ChordSolver(slow=0.0), "direct"  # refactors whenever the residual is not zero: Newton's own tangent


def plan_membrane(problem):
    """Traction on the actuated edge of a membrane (Ex. 4.31).

    Parameters
    ----------
    problem : ffcontrol.membrane_problem.MembraneProblem
        The membrane's inverse problem (:func:`ffcontrol.membrane_problem.from_scene` makes it from a
        scene; :func:`ffcontrol.plan` also checks a scene's memory first).

    Returns
    -------
    MembranePlan

    Raises
    ------
    PlanError
        The window is too short for the waves, the mesh too fine in time,
        Newton fails, or the law stops being hyperbolic somewhere.
    ValueError
        A linear solver other than ``"march"``, ``"chord"`` or ``"direct"``.
    """
    from flexible.spacetime.newton import NewtonError, newton
    from flexible.spacetime.product import ProductSystem

    t_wall = time.perf_counter()
    _known_linear_solver(problem.solver.linear_solver)  # before any work
    prep = prepare_membrane(problem)
    model, mesh, t, traj = prep["model"], prep["mesh"], prep["t"], prep["trajectory"]
    n1, n2 = mesh.shape
    basis = traction_basis(mesh.nodes[mesh.boundaries["left"], 1], prep["knots"])

    def gamma(s, times):
        return s[None, :, :] + traj.position(times)[:, None, :]

    x0 = mesh.nodes.copy()
    system = ProductSystem(
        model, mesh, t, x0, np.zeros_like(x0), np.zeros((len(prep["knots"]), 2)), "left", "right", gamma, basis=basis
    )
    solver, which = linear_solver(problem.solver.linear_solver, system)
    d = traj.position(t)

    def tangent(z):
        # the chord method factors the first tangent and seldom another: build one only when asked
        return (lambda: system.jacobian(z)[0]), system.residual(z)

    try:
        # from the reference configuration at rest (Sec. 4.3): carried with the edge, the first steps backtrack
        z, info = newton(
            tangent,
            system.residual,
            system.initial_guess(),
            solver,
            tol=problem.solver.tolerance,
            max_iterations=problem.solver.max_iterations,
            atol=1e-13,
        )
    except NewtonError as exc:
        where = (
            None
            if exc.z is None or not np.all(np.isfinite(exc.z))
            else _loss_of_hyperbolicity(system, model, mesh, t, system.unpack(exc.z)[0])[2]
        )
        if where is not None:
            raise PlanError(
                f"membrane: {exc}; most likely because the law stops being hyperbolic: in its last iterate "
                f"{where} (the motion compresses the membrane too much)"
            ) from None
        p = problem.traction_elements
        raise PlanError(
            f"membrane: {exc}"
            + (
                f"; with membrane.traction_elements = {p} the discrete problem is "
                f"ill-conditioned (see docs/membrane.md)"
                if p > 1
                else ""
            )
        ) from None
    X, V, F = system.unpack(z)
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(F))):
        raise PlanError("membrane: the solution is not finite")
    grads, acoustic, where = _loss_of_hyperbolicity(system, model, mesh, t, X)
    if where is not None:
        raise PlanError(f"membrane: the law stops being hyperbolic: {where}")
    Fg = grads.reshape(-1, 2, 2)
    Eg = 0.5 * (np.einsum("kia,kib->kab", Fg, Fg) - np.eye(2))
    strain = np.abs(np.linalg.eigvalsh(Eg)).max()
    edge = X[:, mesh.boundaries["right"]] - gamma(mesh.nodes[mesh.boundaries["right"]], t)
    # momentum balance: applied force = rate of the total momentum (no other external force)
    mass = system.M_s.sum(axis=0).A1 * model.density
    P_tot = np.einsum("n,tnc->tc", mass, V)
    force = np.einsum("k,tkc->tc", system.M_f.sum(axis=0), F)
    dP = np.gradient(P_tot, t, axis=0)
    shape = (len(t), n1 + 1, n2 + 1, 2)
    stats = MembraneStats(
        unknowns=system.size,
        mesh=MembraneMeshStats(n1, n2, len(t) - 1),
        jacobian_nonzeros=system.nnz,
        newton=MembraneNewtonStats(
            iterations=info["iterations"],
            residual=info["residual"],
            residual_abs=info["residual_abs"],
            history=info["history"],
            time_s=info["time_s"],
            factorisations=solver.factorisations,
        ),
        traction_elements=problem.traction_elements,
        wave_speeds=MembraneWaveSpeeds(**prep["wave_speeds"]),
        travel_time_s=prep["travel_time"],
        max_green_strain=float(strain),
        least_acoustic_eigenvalue=float(acoustic.min()),
        edge_deviation_max_m=float(np.abs(edge).max()),
        momentum_balance_max_N=float(np.abs(dP - force)[1:-1].max()),
        peak_traction_N_per_m=float(np.abs(F).max()),
        law="St. Venant-Kirchhoff, plane stress",
        runtime_s=time.perf_counter() - t_wall,
        linear_solver=which,
    )
    s1 = np.unique(mesh.nodes[:, 0])
    s2 = np.unique(mesh.nodes[:, 1])
    return MembranePlan(
        scene_name=problem.scene_name,
        t=t,
        s1=s1,
        s2=s2,
        x=X.reshape(shape),
        v=V.reshape(shape),
        traction=F,
        traction_s2=prep["knots"],
        gamma=d,
        trajectory=traj,
        stats=stats,
        problem=problem,
    )
