"""The checks of a continuum's state that refuse a plan: hyperbolicity (no slack rope, no inverted bar or
beam) and the stability of the march along s on the space-time mesh (docs/theory.md)."""

from __future__ import annotations

import numpy as np

from ffcontrol.errors import PlanError
from flexible.models.beam import PlanarBeam

# largest tolerated growth of high temporal frequencies from s = L to s = 0
MAX_AMPLIFICATION = 100.0


def element_measure(model, s, X):
    """Strain measure per element (stretch of a rope, axial stretch of a beam) at the midpoints.

    Parameters
    ----------
    model : flexible.models.string.String or flexible.models.beam.PlanarBeam
    s : ndarray (n_s + 1,)
        Arc-length nodes [m].
    X : ndarray (..., n_s + 1, m)
        Nodal fields, on one or more time lines.

    Returns
    -------
    ndarray (..., n_s)
        The model's strain measure (:meth:`strain_measure`) per element.
    """
    x_mid, p = 0.5 * (X[..., 1:, :] + X[..., :-1, :]), np.diff(X, axis=-2) / np.diff(s)[:, None]
    shape = x_mid.shape[:-1]
    m = X.shape[-1]
    return model.strain_measure(x_mid.reshape(-1, m), p.reshape(-1, m)).reshape(shape)


def mesh_message(c, mesh, amplification, where):
    """The refusal of a mesh whose march along s amplifies high temporal frequencies too much.

    Parameters
    ----------
    c : ndarray (n_s,)
        Slowest wave speed per element [m/s of s].
    mesh : flexible.spacetime.SpaceTimeMesh
    amplification : float
        The march's amplification from s = L to s = 0.
    where : str
        Which configuration the speeds are of, for the message.

    Returns
    -------
    str
        One line naming ``time.elements`` and the meshes that would pass.
    """
    courant = c * mesh.h_t / mesh.h_s
    bad = int(np.sum(courant < 0.5))
    # c h_t / h_s >= 1/2 in every element makes the march neutrally stable
    nt_max = int(np.floor(2 * c.min() * (mesh.t_end - mesh.t_start) / mesh.h_s))
    ns_min = int(np.ceil(mesh.length / (2 * c.min() * mesh.h_t)))
    return (
        f"time.elements: the {mesh.n_s} x {mesh.n_t} mesh is too fine in time: {where} the discrete problem "
        f"amplifies the fastest temporal modes by {amplification:.1e} from s = L to s = 0 (Courant number "
        f"c h_t / h_s = {courant.min():.3g} < 1/2 in {bad} of {mesh.n_s} elements); use at most about "
        f"{max(nt_max, 1)} time elements, or about {ns_min} space elements, or set checks.mesh = false"
    )


def check_stretch(name, model, s, stretch, times, when, failure=None):
    """Refuse a non-hyperbolic state: slack or compressed string (d >= 2), inversion (d = 1 or a beam).

    With ``failure`` (the message of a Newton iteration that stopped) the state is its last iterate,
    and the message says that a slack iterate is the likely, not the certain, reason.

    Parameters
    ----------
    name : str
        The continuum's name, for the message.
    model : flexible.models.string.String or flexible.models.beam.PlanarBeam
    s : ndarray (n_s + 1,)
        Arc-length nodes [m].
    stretch : ndarray (n_times, n_s)
        Strain measure per element on each time line.
    times : ndarray (n_times,)
        The time of each line [s].
    when : str
        When the state is reached, for the message (e.g. "during the maneuver").
    failure : str, optional
        The message of a Newton iteration that stopped.

    Returns
    -------
    value, s, t : float
        The least strain measure and where and when it occurs.

    Raises
    ------
    PlanError
        The state is not finite, or slack, compressed or inverted somewhere.
    """
    limit = model.measure_limit
    what_is = "beam" if isinstance(model, PlanarBeam) else "rope"
    if not np.all(np.isfinite(stretch)):
        raise PlanError(f"{what_is} '{name}': the solution is not finite")
    j, e = np.unravel_index(np.argmin(stretch), stretch.shape)
    vmin = stretch[j, e]
    if vmin <= limit:
        what = "goes slack or into compression" if model.needs_tension() else "is inverted"
        why = "; a string carries tension only" if model.needs_tension() else ""
        s_mid = 0.5 * (s[e] + s[e + 1])
        where = f"at s = {s_mid:.4g} m, t = {times[j]:.4g} s ({model.measure_name} {vmin:.4g} <= {limit:g}{why})"
        if failure is not None:
            raise PlanError(
                f"{what_is} '{name}': {failure}; its last iterate {what} {where}: most likely the "
                f"motion demands it there, else Newton started too far off (try a finer mesh)"
            )
        raise PlanError(f"{what_is} '{name}' {what} {when} {where}")
    return float(vmin), float(0.5 * (s[e] + s[e + 1])), float(times[j])
