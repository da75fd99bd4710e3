"""Forward verification: every plan is proved by an independent simulation in Exudyn.

A verifier builds its own discretisation of the same physics, drives it with
the *reported* actuation interpolated in time, integrates it without
numerical damping and compares the simulated motion of the prescribed point
with the prescription.  Each subsystem kind has its module (``rope``, ``beam``,
``transport``, ``arm``) returning a :class:`Verification`.
Exudyn is imported only inside the verifiers.  The membrane has no fitting
Exudyn element; ``membrane`` drives an independent semi-discrete model of its
own instead, and the crane and the carriage of Ch. 3 are integrated in other
coordinates (:func:`ffcontrol.discrete.verify_discrete`).
"""

from ffcontrol.verify.arm import verify_arm
from ffcontrol.verify.beam import verify_beam
from ffcontrol.verify.result import Verification
from ffcontrol.verify.rope import verify_rope
from ffcontrol.verify.transport import verify_transport


#: default ``verify.tolerance`` per kind: the largest tracking error, relative to the distance the
#: tracked point travels, that a plan may show in its forward check.  Each is about three times
#: the worst example of its kind at the examples' meshes (docs/verification.md tabulates them).
DEFAULT_TOLERANCE = {"rope": 0.03, "beam": 0.05, "arm": 0.02, "transport": 0.01, "membrane": 0.01,
                     "crane": 0.005, "carriage": 0.005}


def tolerance(kind, scene):
    """The tolerance a plan of ``kind`` is judged against: ``verify.tolerance`` or the kind's default."""
    value = scene.get("verify.tolerance")
    return DEFAULT_TOLERANCE[kind] if value is None else float(value)


def verify(result, scene, elements=None, steps=None):
    """Verify a plan by forward simulation and judge it against ``verify.tolerance``.

    Parameters
    ----------
    result : ffcontrol.planner.Plan, ffcontrol.cascade.TransportPlan, ffcontrol.arm.ArmPlan or
        ffcontrol.membrane.MembranePlan or ffcontrol.discrete.DiscretePlan
    scene : ffcontrol.scene.Scene
        Supplies the verification settings (``verify.*``).
    elements, steps : int, optional
        Override ``verify.elements`` and ``verify.steps``.

    Returns
    -------
    Verification
        With ``tolerance`` set; ``passed`` says whether the plan tracked within it.
    """
    return _simulate(result, scene, elements, steps).judge(tolerance(result.kind, scene))


def _simulate(result, scene, elements, steps):
    if result.kind == "beam":
        return verify_beam(result, scene, elements=elements, steps=steps)
    if result.kind == "transport":
        return verify_transport(result, scene, elements=elements, steps=steps)
    if result.kind == "arm":
        return verify_arm(result, scene, elements=elements, steps=steps)
    if result.kind == "membrane":
        from ffcontrol.verify.membrane import verify_membrane
        return verify_membrane(result, scene, steps=steps)
    if result.kind in ("crane", "carriage"):
        from ffcontrol.discrete import verify_discrete
        return verify_discrete(result, scene, steps=steps)
    return verify_rope(result, scene, elements=elements, steps=steps)


__all__ = ["DEFAULT_TOLERANCE", "Verification", "tolerance", "verify", "verify_arm", "verify_beam", "verify_rope",
           "verify_transport"]
