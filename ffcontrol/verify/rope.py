"""Exudyn forward model of a rope: a chain of point masses with the rope's own law.

The chain has its own mesh (``verify.elements`` segments, lumped masses
``rhoA h``, half at the ends, plus the end mass), its segments carry the
same tension law ``N(v)`` as the plan (the linear law (2.8) as a built-in
spring, the others through a symbolic spring user function of their
expression of ``N(v)``, or a Python one that evaluates it where that
expression has no symbolic form), gravity acts on every mass, and the top
mass is driven by the plan's reported actuation ``u(t)``, interpolated
linearly between the plan's time nodes.  The chain starts at rest in *its
own* static equilibrium, held where the plan's rope is held: the same
physical state in the verifier's discretisation (the plan's nodal positions
would not be an equilibrium of the chain and would start waves that have
nothing to do with the plan).  Integration is
generalised-alpha with spectral radius 1, i.e. without numerical damping.
"""

from __future__ import annotations

import time

import numpy as np

from ffcontrol.verify.integrate import integrate
from flexible.semidiscrete import static_equilibrium


def _pad3(v):
    out = np.zeros(3)
    out[: len(v)] = v
    return out


def lumped_masses(rhoA, L, n):
    """Masses of a chain of ``n`` segments: ``rhoA h`` per node, half at both ends.

    Parameters
    ----------
    rhoA : float
        Mass per unit reference length [kg/m].
    L : float
        Reference length of the rope [m].
    n : int
        Segments.

    Returns
    -------
    h : float
        Segment length ``L / n`` [m].
    mass : ndarray, shape (n + 1,)
        Nodal masses [kg].
    """
    h = L / n
    mass = np.full(n + 1, rhoA * h)
    mass[[0, -1]] *= 0.5
    return h, mass


def path_length(traj, t0, t1, samples=4001):
    """Distance a trajectory travels on ``[t0, t1]`` (trapezoidal rule of ``|gamma'|``).

    Parameters
    ----------
    traj : ffcontrol.trajectories.Trajectory
        The path.
    t0, t1 : float
        The interval [s].
    samples : int, optional
        Points of the uniform grid.

    Returns
    -------
    float
        Path length [m].
    """
    t = np.linspace(t0, t1, samples)
    return float(np.trapezoid(np.linalg.norm(traj.velocity(t), axis=1), t))


def add_chain(mbs, X0, mass, h, law, gravity, tension=None):
    """Add a rope as a chain of point masses joined by springs with the rope's tension law.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system the chain is added to (not yet assembled).
    X0 : ndarray, shape (n + 1, d)
        Initial nodal positions, ``d = 2`` (planar nodes) or ``3``.
    mass : ndarray, shape (n + 1,)
        Lumped nodal masses [kg].
    h : float
        Reference (stress-free) segment length [m].
    law : flexible.models.laws.StringLaw
        Tension law of the segments: a linear law as the built-in linear
        spring of stiffness ``EA / h``; any other through a symbolic spring
        user function of its
        :meth:`~flexible.models.laws.StringLaw.tension_expression`, or, if it
        has none, a Python one that evaluates its tension.
    gravity : array_like, shape (d,) or (3,)
        Gravitational acceleration, applied to every mass [m/s^2].
    tension : object, optional
        The user function returned by an earlier call with the same ``h``
        and ``law``; chains of equal segments share it.

    Returns
    -------
    nodes : list
        Node indices from the first to the last mass.
    markers : list
        A ``MarkerBodyPosition`` on every mass.
    tension : object or None
        The spring user function (None for a linear law); keep a
        reference to it until the simulation has finished.
    """
    import exudyn as exu
    from exudyn.itemInterface import (
        LoadMassProportional,
        MarkerBodyMass,
        MarkerBodyPosition,
        MassPoint,
        MassPoint2D,
        NodePoint,
        NodePoint2D,
        ObjectConnectorSpringDamper,
    )
    from exudyn.utilities import CreateSymbolicUserFunction

    planar = np.shape(X0)[1] < 3
    markers, nodes = [], []
    g3 = _pad3(gravity)
    n = len(X0) - 1
    for i in range(n + 1):
        p = _pad3(X0[i])
        if planar:
            node = mbs.AddNode(NodePoint2D(referenceCoordinates=list(p[:2])))
            body = mbs.AddObject(MassPoint2D(mass=mass[i], nodeNumber=node))
        else:
            node = mbs.AddNode(NodePoint(referenceCoordinates=list(p)))
            body = mbs.AddObject(MassPoint(mass=mass[i], nodeNumber=node))
        nodes.append(node)
        markers.append(mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[0, 0, 0])))
        if np.any(g3):
            mbs.AddLoad(
                LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=body)), loadVector=list(g3))
            )
    springs = [
        mbs.AddObject(
            ObjectConnectorSpringDamper(
                markerNumbers=[markers[i], markers[i + 1]], referenceLength=h, stiffness=law.EA / h
            )
        )
        for i in range(n)
    ]
    if law.linear:
        return nodes, markers, None
    # u is the elongation of a segment, so its stretch is 1 + u / h
    if tension is None and law.tension_expression(1.0, np) is not None:

        def spring_force(mbs, t, item, u, v, k, damping, f):
            return law.tension_expression(1 + u / h, exu.symbolic)

        tension = CreateSymbolicUserFunction(mbs, spring_force, "springForceUserFunction", springs[0])
    elif tension is None:
        # called at every residual evaluation: several times the cost of a symbolic one
        def tension(mbs, t, item, u, v, k, damping, f):
            return float(law.tension(1 + u / h))

    for s in springs:
        mbs.SetObjectParameter(s, "springForceUserFunction", tension)
    return nodes, markers, tension


def verify_rope(result, options=None):
    """Simulate the rope of a plan forward in Exudyn, driven by the plan's actuation.

    Parameters
    ----------
    result : ffcontrol.planner.ContinuumPlan
        The plan; its problem's model is simulated.
    options : ffcontrol.verify.options.VerifyOptions, optional
        Forward mesh and steps (default twice the plan's elements, four steps per time element) and
        the integrator's spectral radius.

    Returns
    -------
    ffcontrol.verify.Verification

    Notes
    -----
    The tracking error ``|x(L, t) - gamma(t)|`` compares with the exact
    trajectory, so it contains the plan's error, the verifier's own
    discretisation error and the small difference between the two
    discretisations' equilibria (visible at ``t = t_start``); all of them
    vanish as both meshes are refined.
    """
    import exudyn as exu
    from exudyn.itemInterface import LoadForceVector, SensorNode

    from ffcontrol.verify.options import VerifyOptions

    options = options or VerifyOptions()
    t_wall = time.perf_counter()
    problem = result.problem
    model = problem.model
    d = model.n_fields
    n = options.elements_or(2 * problem.elements)
    n_steps = options.steps_or(4 * problem.time_elements)
    t_plan, u_plan = result.t, result.u
    t0 = float(t_plan[0])  # Exudyn's clock runs from 0 (see integrate)
    X0, _, _ = static_equilibrium(
        model, n, anchor=result.x[0, 0], direction=result.x[0, -1] - result.x[0, 0], t=t_plan[0]
    )
    h, mass = lumped_masses(model.rhoA, model.length, n)
    mass[-1] += model.end.mass

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    nodes, markers, keep_alive = add_chain(mbs, X0, mass, h, model.constitutive_law, model.gravity)
    # the end force of Rem. 2.3, if any, is a known function of time
    if model.end.kind == "force":
        eta_t = np.linspace(t_plan[0], t_plan[-1], 4 * len(t_plan))
        eta = model.end.force(eta_t, d)
        mbs.AddLoad(
            LoadForceVector(
                markerNumber=markers[-1],
                loadVector=[0, 0, 0],
                loadVectorUserFunction=lambda mbs, t, load: list(
                    _pad3([np.interp(t + t0, eta_t, eta[:, c]) for c in range(d)])
                ),
            )
        )

    def actuation(mbs, t, load):
        return list(_pad3([np.interp(t + t0, t_plan, u_plan[:, c]) for c in range(d)]))

    mbs.AddLoad(LoadForceVector(markerNumber=markers[0], loadVector=[0, 0, 0], loadVectorUserFunction=actuation))
    s_end = mbs.AddSensor(
        SensorNode(nodeNumber=nodes[-1], storeInternal=True, outputVariableType=exu.OutputVariableType.Position)
    )
    s_top = mbs.AddSensor(
        SensorNode(nodeNumber=nodes[0], storeInternal=True, outputVariableType=exu.OutputVariableType.Position)
    )
    mbs.Assemble()

    integrate(mbs, t_plan[-1] - t0, n_steps, options.spectral_radius)
    runtime = time.perf_counter() - t_wall
    end = mbs.GetSensorStoredData(s_end)
    top = mbs.GetSensorStoredData(s_top)
    t = end[:, 0] + t0
    simulated = end[:, 1 : 1 + d]
    prescribed = result.trajectory.position(t)
    if not np.all(np.isfinite(simulated)):
        raise RuntimeError("the Exudyn forward simulation returned non-finite positions")
    error = np.linalg.norm(simulated - prescribed, axis=1)
    top_plan = np.stack([np.interp(t, t_plan, result.x[:, 0, c]) for c in range(d)], axis=1)
    del keep_alive
    from ffcontrol.verify.result import Verification

    return Verification(
        t=t,
        prescribed=prescribed,
        simulated=simulated,
        error=error,
        distance=path_length(result.trajectory, t_plan[0], t_plan[-1]),
        runtime_s=runtime,
        size=float(model.length),
        settings={
            "model": "Exudyn chain of point masses",
            "elements": n,
            "steps": n_steps,
            "time_step_s": (t_plan[-1] - t_plan[0]) / n_steps,
            "integrator": "generalized-alpha",
            "spectral_radius": options.spectral_radius,
            "initial_offset": float(error[0]),
            "top_deviation_max": float(np.max(np.linalg.norm(top[:, 1 : 1 + d] - top_plan, axis=1))),
        },
        extra={"top_simulated": top[:, 1 : 1 + d], "top_plan": top_plan},
    )
