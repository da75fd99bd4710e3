"""Forward verification: every plan is proved by an independent simulation in Exudyn.

A verifier builds its own discretisation of the same physics, drives it with
the *reported* actuation interpolated in time, integrates it without
numerical damping and compares the simulated motion of the prescribed point
with the prescription.  Each subsystem kind has its module (``rope``, ``beam``,
``transport``, ``arm``) returning a :class:`Verification`.
Exudyn is imported only inside the verifiers.  The membrane has no fitting
Exudyn element; ``membrane`` drives an independent semi-discrete model of its
own instead, and the crane and the carriage of Ch. 3 are integrated in other
coordinates (:func:`ffcontrol.discrete.verify_crane`, :func:`ffcontrol.discrete.verify_carriage`).
"""

from ffcontrol import kinds
from ffcontrol.verify.arm import verify_arm
from ffcontrol.verify.beam import verify_beam
from ffcontrol.verify.result import Verification
from ffcontrol.verify.options import VerifyOptions
from ffcontrol.verify.rope import verify_rope
from ffcontrol.verify.transport import verify_transport


def default_tolerance(kind):
    """The default ``verify.tolerance`` of a kind (by name): the largest tracking error, relative to the
    distance the tracked point travels, that a plan may show in its forward check.  Each kind's is about
    three times the worst example of its kind at the examples' meshes (docs/verification.md tabulates them).

    Parameters
    ----------
    kind : str
        Name of a registered kind (``scene.kind``).

    Returns
    -------
    float
        The relative tolerance.

    Raises
    ------
    ffcontrol.errors.SceneError
        An unknown kind.
    """
    return kinds.get(kind).tolerance


def tolerance(kind, scene):
    """The tolerance a plan of ``kind`` is judged against: ``verify.tolerance`` or the kind's default.

    Parameters
    ----------
    kind : str
        Name of the plan's kind.
    scene : ffcontrol.scene.Scene or None
        Its ``verify.tolerance``, when set, wins.

    Returns
    -------
    float
        The relative tolerance.
    """
    value = (scene or {}).get("verify.tolerance")
    return default_tolerance(kind) if value is None else float(value)


def verify(result, scene=None, elements=None, steps=None, options=None):
    """Verify a plan by forward simulation and judge it against its tolerance.

    Parameters
    ----------
    result : Plan
        A plan of any kind; its kind's verifier (:meth:`ffcontrol.kinds.Kind.verify`) simulates what
        the plan holds.
    scene : ffcontrol.scene.Scene, optional
        The scene it was planned from: its ``verify.*`` keys are the settings, when ``options`` are
        not given.
    elements, steps : int, optional
        Override the forward model's elements and steps.
    options : ffcontrol.verify.options.VerifyOptions, optional
        The settings in Python; without them and without a scene, the defaults.

    Returns
    -------
    Verification
        With ``tolerance`` set (``options.tolerance``, else the kind's); ``passed`` says whether the
        plan tracked within it.
    """
    from ffcontrol.verify.options import VerifyOptions

    if options is None:
        options = VerifyOptions.from_scene(scene, elements, steps)
    elif elements or steps:
        options = options.with_(elements=elements or options.elements, steps=steps or options.steps)
    kind = kinds.of(result)
    limit = kind.tolerance if options.tolerance is None else float(options.tolerance)
    return kind.verify(result, options).judge(limit)


__all__ = [
    "Verification",
    "VerifyOptions",
    "default_tolerance",
    "tolerance",
    "verify",
    "verify_arm",
    "verify_beam",
    "verify_rope",
    "verify_transport",
]
