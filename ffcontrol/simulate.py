"""Forward simulation without feedforward: the pendulum of thesis Ex. 5.2.

A rigid body hangs from one elastic rope whose top is fixed in space.  The
rope is the chain of point masses of :mod:`ffcontrol.verify.rope`
(``rope.elements`` segments, lumped masses ``rhoA h``, half at the ends,
the rope's own tension law), the body an Exudyn rigid body (Euler
parameters) with ``body.mass`` and the inertia of ``body.box`` or
``body.inertia``; the last mass of the chain is held at the body's
attachment point by an ``ObjectJointSpherical``, the first at
``pendulum.top`` by another one to the ground.  Gravity acts on the body
and on every mass.  Nothing drives the system: this is the forward model the
verifiers use, checked on its own by the conservation of energy.

Initial state: the static equilibrium of rope and body hanging from the top
(rope straight along gravity, the body below it with its centre of mass on
the rope's line), then the body gets the velocity ``pendulum.velocity``.
The rope stays at rest except its last mass, which is joined to the body
and so must move with it; giving it the body's velocity keeps the initial
state consistent with the joint (otherwise the integrator would resolve the
mismatch by an impact in the first step, which loses energy).

Energies are measured from the static equilibrium (its potential energy is
zero), so the total energy at the start is the kinetic energy given to the
system and does not depend on the choice of a datum.  Integration is
generalised-alpha with ``verify.spectral_radius`` (1: no numerical damping;
then the energy is conserved up to the integrator's error, second order in
the time step).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field

import numpy as np

from ffcontrol.verify.integrate import integrate
from ffcontrol.verify.rope import add_chain, lumped_masses

# default time step of a pendulum: 200 steps per second of the window
STEPS_PER_SECOND = 200


@dataclass
class Simulation:
    """Time series and settings of a forward simulation.

    Attributes
    ----------
    t : ndarray (N,)
        Output times [s].
    body_position : ndarray (N, 3)
        Centre of mass of the body [m].
    body_rotation : ndarray (N, 3, 3)
        Rotation matrix of the body (body to world coordinates).
    body_velocity : ndarray (N, 3)
        Velocity of the centre of mass [m/s].
    body_angular_velocity : ndarray (N, 3)
        Angular velocity in body coordinates [rad/s].
    rope_x, rope_v : ndarray (N, n + 1, 3)
        Positions [m] and velocities [m/s] of the rope's masses, top first.
    stretch : ndarray (N, n)
        Stretch ``v`` of every rope segment (current over reference length).
    energy : dict of ndarray (N,)
        ``kinetic``, ``gravity``, ``elastic`` and ``total`` [J], the
        potential parts measured from the static equilibrium.
    runtime_s : float
        Wall time of building and integrating the model [s].
    settings : dict
        Model, discretisation and initial conditions.
    name : str
        Scene name.
    """

    t: np.ndarray
    body_position: np.ndarray
    body_rotation: np.ndarray
    body_velocity: np.ndarray
    body_angular_velocity: np.ndarray
    rope_x: np.ndarray
    rope_v: np.ndarray
    stretch: np.ndarray
    energy: dict
    runtime_s: float
    settings: dict = field(default_factory=dict)
    name: str = "pendulum"

    def summary(self):
        """The contents of ``summary.json``: energy balance, stretch range, settings."""
        E = self.energy["total"]
        E0 = float(E[0])
        drift = np.abs(E - E0)
        v_min, v_max = float(self.stretch.min()), float(self.stretch.max())
        i_min, k_min = np.unravel_index(np.argmin(self.stretch), self.stretch.shape)
        # the chain's law carries compression, a real rope goes slack instead: where that
        # happens the simulation no longer describes a rope
        slack = np.any(self.stretch <= 1.0, axis=1)
        n = self.stretch.shape[1]
        return {
            "scene": self.name,
            "runtime_s": self.runtime_s,
            "energy_start": E0,
            "max_energy_drift": float(drift.max()),
            "max_relative_energy_drift": float(drift.max() / E0) if E0 > 0 else None,
            "final_relative_energy_drift": float((E[-1] - E0) / E0) if E0 > 0 else None,
            "max_stretch": v_max,
            "min_stretch": {
                "value": v_min,
                "t": float(self.t[i_min]),
                "s": float((k_min + 0.5) / n * self.settings["rope_length"]),
            },
            "slack": {
                "occurs": bool(slack.any()),
                "first_t": float(self.t[np.argmax(slack)]) if slack.any() else None,
                "fraction_of_time": float(slack.mean()),
            },
            "max_body_displacement": float(np.max(np.linalg.norm(self.body_position - self.body_position[0], axis=1))),
            "units": {
                "runtime_s": "s",
                "energy": "J, potential energy measured from the static equilibrium",
                "relative_energy_drift": "|E(t) - E(t_start)| / E(t_start)",
                "stretch": "current / reference segment length",
                "s": "m (reference arc length)",
                "t": "s",
                "max_body_displacement": "m",
            },
            **self.settings,
        }

    def arrays(self):
        """Time series for ``simulation.npz``."""
        return {
            "t": self.t,
            "body.position": self.body_position,
            "body.rotation": self.body_rotation,
            "body.velocity": self.body_velocity,
            "body.angular_velocity": self.body_angular_velocity,
            "rope.x": self.rope_x,
            "rope.v": self.rope_v,
            "rope.stretch": self.stretch,
            **{f"energy.{k}": v for k, v in self.energy.items()},
        }


def box_inertia(mass, sides):
    """Principal moments of inertia of a homogeneous box about its centre.

    Parameters
    ----------
    mass : float
        Mass [kg].
    sides : array_like, shape (3,)
        Side lengths along the body axes [m].

    Returns
    -------
    ndarray, shape (3,)
        ``M / 12 (b^2 + c^2, a^2 + c^2, a^2 + b^2)`` [kg m^2].
    """
    sq = np.asarray(sides, float) ** 2
    return mass / 12 * (sq.sum() - sq)


def hanging_rotation(attachment, gravity):
    """Orientation in which a body hangs at rest from a point of it.

    Parameters
    ----------
    attachment : array_like, shape (3,)
        The point it hangs from, body coordinates relative to the centre of
        mass.
    gravity : array_like, shape (3,)

    Returns
    -------
    ndarray, shape (3, 3)
        The smallest rotation that turns the direction from the attachment
        to the centre of mass, ``-attachment``, along gravity; the identity
        if either vanishes (then every orientation is at rest).
    """
    a, g = np.asarray(attachment, float), np.asarray(gravity, float)
    if not (np.linalg.norm(a) > 0 and np.linalg.norm(g) > 0):
        return np.eye(3)
    u, e = -a / np.linalg.norm(a), g / np.linalg.norm(g)
    axis, c = np.cross(u, e), float(u @ e)
    if np.linalg.norm(axis) < 1e-12:
        if c > 0:
            return np.eye(3)
        # half a turn about any axis normal to u
        w = np.cross(u, np.eye(3)[np.argmin(np.abs(u))])
        w /= np.linalg.norm(w)
        return 2 * np.outer(w, w) - np.eye(3)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    # Rodrigues with sin = |axis| and cos = c folded in: R = I + K + K^2 / (1 + c)
    return np.eye(3) + K + K @ K / (1 + c)


def pendulum_equilibrium(problem):
    """Static equilibrium of the pendulum: rope nodes, centre and orientation of the body.

    Parameters
    ----------
    problem : ffcontrol.pendulum_problem.PendulumProblem

    Returns
    -------
    X : ndarray, shape (elements + 1, 3)
        Positions of the chain's masses, top first.
    centre : ndarray, shape (3,)
        Centre of mass of the body.
    R : ndarray, shape (3, 3)
        Rotation matrix of the body.

    Notes
    -----
    The body weighs on the rope's end like a point mass (the rope model's end mass), which is the
    static problem of :func:`flexible.semidiscrete.static_equilibrium` for a rope with an end mass;
    on the chain's mesh its consistent loads are the chain's lumped weights, so the result is the
    chain's own equilibrium.
    """
    from flexible.semidiscrete import static_equilibrium

    g = np.asarray(problem.rope.gravity, float)
    X, _, _ = static_equilibrium(
        problem.rope, problem.elements, anchor=list(problem.top), direction=g if np.any(g) else None
    )
    attachment = np.asarray(problem.attachment, float)
    R = hanging_rotation(attachment, g)
    return X, X[-1] - R @ attachment, R


def segment_stretch(x, h):
    """Stretch of every segment of chains of points.

    Parameters
    ----------
    x : array_like, shape (..., n + 1, 3)
        Positions of the chains' masses [m], along the chain on the
        second-to-last axis.
    h : float
        Reference segment length [m].

    Returns
    -------
    ndarray, shape (..., n)
        Current over reference length of every segment.
    """
    return np.linalg.norm(np.diff(x, axis=-2), axis=-1) / h


def elastic_energy(stretch, h, law):
    """Stored energy of the segments, summed over the last axis [J].

    ``W(v) h`` per segment with the law's stored energy ``W`` (for the
    hyperelastic law (2.7) ``EA/4 (v^2 - 2 ln v - 1)``): the energy whose
    derivative is the chain's spring force.

    Parameters
    ----------
    stretch : array_like
        Segment stretches, segments along the last axis.
    h : float
        Reference segment length [m].
    law : flexible.models.laws.StringLaw

    Returns
    -------
    ndarray or float
    """
    return h * law.stored_energy(np.asarray(stretch, float)).sum(axis=-1)


def simulate_pendulum(problem, options=None):
    """Release the pendulum of Ex. 5.2 from its equilibrium and integrate it in Exudyn.

    Parameters
    ----------
    problem : ffcontrol.pendulum_problem.PendulumProblem
    options : ffcontrol.verify.options.VerifyOptions, optional
        Time steps (default 200 per second of the window) and the integrator's spectral radius.

    Returns
    -------
    Simulation

    Raises
    ------
    RuntimeError
        If the equilibrium is not found, the simulation does not finish or
        it returns non-finite values.
    """
    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyPosition, ObjectGround, ObjectJointSpherical, SensorBody, SensorNode
    from exudyn.utilities import RigidBodyInertia

    from ffcontrol.verify.options import VerifyOptions

    options = options or VerifyOptions()
    t_wall = time.perf_counter()
    t_start, t_end = problem.t_start, problem.t_end
    n_steps = options.steps_or(np.ceil(STEPS_PER_SECOND * (t_end - t_start)))
    rope = problem.rope
    g = np.asarray(rope.gravity, float)
    L, law = rope.length, rope.law
    n = problem.elements
    M = problem.mass
    J = np.asarray(problem.inertia, float)
    v0 = np.asarray(problem.velocity, float)
    attachment = np.asarray(problem.attachment, float)
    X0, x0, R0 = pendulum_equilibrium(problem)
    h, mass = lumped_masses(rope.rhoA, L, n)

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    rigid = mbs.CreateRigidBody(
        referencePosition=list(x0),
        referenceRotationMatrix=R0,
        inertia=RigidBodyInertia(M, np.diag(J), inertiaTensorAtCOM=True),
        gravity=list(g),
        initialVelocity=list(v0),
    )
    rope_law = rope.constitutive_law
    nodes, markers, tension = add_chain(mbs, X0, mass, h, rope_law, g)
    mbs.SetNodeParameter(nodes[-1], "initialVelocities", list(v0))
    ground = mbs.AddObject(ObjectGround(referencePosition=list(problem.top)))
    at_top = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0, 0, 0]))
    mbs.AddObject(ObjectJointSpherical(markerNumbers=[at_top, markers[0]]))
    at_body = mbs.AddMarker(MarkerBodyPosition(bodyNumber=rigid, localPosition=list(attachment)))
    mbs.AddObject(ObjectJointSpherical(markerNumbers=[at_body, markers[-1]]))
    out = exu.OutputVariableType
    body_sensors = {
        name: mbs.AddSensor(SensorBody(bodyNumber=rigid, storeInternal=True, outputVariableType=v))
        for name, v in (
            ("x", out.Position),
            ("v", out.Velocity),
            ("R", out.RotationMatrix),
            ("w", out.AngularVelocityLocal),
        )
    }
    node_sensors = [
        [mbs.AddSensor(SensorNode(nodeNumber=k, storeInternal=True, outputVariableType=v)) for k in nodes]
        for v in (out.Position, out.Velocity)
    ]
    mbs.Assemble()

    # Exudyn's clock runs from 0 (see integrate); time.start only shifts the reported times
    integrate(mbs, t_end - t_start, n_steps, options.spectral_radius)
    runtime = time.perf_counter() - t_wall
    data = {name: mbs.GetSensorStoredData(s) for name, s in body_sensors.items()}
    t = data["x"][:, 0] + t_start
    xb, vb, wb = data["x"][:, 1:4], data["v"][:, 1:4], data["w"][:, 1:4]
    # Exudyn stores the rotation matrix row by row
    R = data["R"][:, 1:10].reshape(-1, 3, 3)
    rope_x, rope_v = (np.stack([mbs.GetSensorStoredData(s)[:, 1:4] for s in group], axis=1) for group in node_sensors)
    del tension
    if not all(np.all(np.isfinite(a)) for a in (xb, vb, wb, R, rope_x, rope_v)):
        raise RuntimeError("the Exudyn forward simulation returned non-finite values")

    stretch = segment_stretch(rope_x, h)
    kinetic = (
        0.5 * np.einsum("k,tkc,tkc->t", mass, rope_v, rope_v)
        + 0.5 * M * np.sum(vb**2, axis=1)
        + 0.5 * np.sum(J * wb**2, axis=1)
    )
    # differences to the equilibrium before the sums, so that round-off stays at the level of the motion
    gravity = -(np.einsum("k,tkc,c->t", mass, rope_x - X0, g) + M * (xb - x0) @ g)
    elastic = elastic_energy(stretch, h, rope_law) - elastic_energy(segment_stretch(X0, h), h, rope_law)
    energy = {"kinetic": kinetic, "gravity": gravity, "elastic": elastic, "total": kinetic + gravity + elastic}
    settings = {
        "model": "Exudyn rigid body on a point-mass rope chain, top fixed",
        "elements": n,
        "steps": n_steps,
        "time_step_s": (t_end - t_start) / n_steps,
        "time_window_s": [t_start, t_end],
        "integrator": "generalized-alpha",
        "spectral_radius": options.spectral_radius,
        "joint": "ObjectJointSpherical at the attachment point and at the top",
        "rotation_parameters": "Euler parameters",
        "law": law,
        "rope_length": L,
        "body_mass": M,
        "body_inertia": J.tolist(),
        "attachment": attachment.tolist(),
        "initial_velocity": v0.tolist(),
        "top": list(problem.top),
        "equilibrium_length": float(np.sum(np.linalg.norm(np.diff(X0, axis=0), axis=1))),
        "equilibrium_stretch": [float(segment_stretch(X0, h).min()), float(segment_stretch(X0, h).max())],
    }
    return Simulation(
        t=t,
        body_position=xb,
        body_rotation=R,
        body_velocity=vb,
        body_angular_velocity=wb,
        rope_x=rope_x,
        rope_v=rope_v,
        stretch=stretch,
        energy=energy,
        runtime_s=runtime,
        settings=settings,
        name=problem.scene_name,
    )


def simulate(scene, steps=None):
    """Forward simulation of a scene; only pendulum scenes have one.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
    steps : int, optional
        Overrides ``verify.steps``.

    Returns
    -------
    Simulation

    Raises
    ------
    ffcontrol.scene.SceneError
        If the scene is not a pendulum (a planned scene is simulated by
        ``ffcontrol plan --verify``).
    """
    from ffcontrol import kinds

    return kinds.get(scene["scene.kind"]).simulate(scene, steps=steps)


def write_simulation(sim, directory):
    """Write ``simulation.npz`` and ``summary.json`` into ``directory``.

    Both go into a temporary directory first and are moved into
    ``directory`` only when complete, so a failure leaves no partial files.

    Parameters
    ----------
    sim : Simulation
        The simulation to write.
    directory : str or pathlib.Path
        Output directory, created if missing and otherwise replaced as a
        whole (:func:`ffcontrol.output.atomic_directory`).

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ffcontrol.errors.InputError
        ``directory`` may not be replaced.
    """
    from ffcontrol.output import atomic_directory

    with atomic_directory(directory) as (tmp, written):
        np.savez(tmp / "simulation.npz", **sim.arrays())
        (tmp / "summary.json").write_text(json.dumps(sim.summary(), indent=2) + "\n")
    return written
