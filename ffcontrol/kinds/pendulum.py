"""The pendulum of Ex. 5.2: a rigid body on a rope, simulated forward without actuation."""

from __future__ import annotations

from ffcontrol.errors import SceneError
from ffcontrol.keys import GRAVITY, Key
from ffcontrol.kinds import register, rope, transport
from ffcontrol.kinds.base import Kind

KEYS = [
    Key(
        "pendulum.velocity",
        "vector",
        [0.0, 0.0, 0.0],
        "Velocity given to the body (and the rope mass "
        "joined to it) at time.start, out of the static equilibrium; the rope is otherwise at rest.",
        "m/s",
    ),
    Key(
        "pendulum.attachment",
        "vector",
        None,
        "Point of the body the rope is joined to (spherical joint), "
        "body coordinates relative to the centre of mass; default the middle of the top face (0, 0, a_z/2) "
        "of body.box, required with body.inertia.",
        "m",
    ),
    Key("pendulum.top", "vector", [0.0, 0.0, 0.0], "Fixed position of the rope's top.", "m"),
]


class Pendulum(Kind):
    """A rigid body hanging from a rope, simulated forward without actuation (not planned).

    Registered as ``scene.kind = "pendulum"``; the methods are those of :class:`~ffcontrol.kinds.base.Kind`.
    """

    name = "pendulum"
    summary = "the `pendulum` of Ex. 5.2, simulated forward without actuation (`ffcontrol simulate`)"
    uses = GRAVITY + ("verify.spectral_radius",) + rope.SHARED + transport.SHARED_BODY
    tables = ("pendulum",)
    infer_rank = 60
    planned = False

    def keys(self):
        return KEYS

    def claims(self, data, flat):
        # all its keys have defaults, so an empty [pendulum] table counts
        return "pendulum" in data or super().claims(data, flat)

    def fields(self, flat):
        return 3

    def validate(self, scene):
        if len(scene["gravity"]) != 3:
            raise SceneError(f"gravity: a pendulum scene is 3-D (got {len(scene['gravity'])} components)")
        if (scene["body.box"] is None) == (scene["body.inertia"] is None):
            raise SceneError("body.box: give either body.box or body.inertia")
        transport.check_body(scene)
        if scene["pendulum.attachment"] is None and scene["body.box"] is None:
            raise SceneError("pendulum.attachment: missing (required with body.inertia, m)")
        rope.check_law(scene)

    def simulate(self, scene, steps=None):
        from ffcontrol.pendulum_problem import PendulumProblem
        from ffcontrol.simulate import simulate_pendulum
        from ffcontrol.verify.options import VerifyOptions

        return simulate_pendulum(PendulumProblem.from_scene(scene), VerifyOptions.from_scene(scene, steps=steps))


KIND = register(Pendulum())
