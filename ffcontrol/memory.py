"""Memory a plan needs, estimated from the mesh before anything is built.

:func:`estimate` counts the arrays that the solver chosen in a scene
allocates, in closed form from the mesh sizes: unknown vectors, residuals,
quadrature-point values, the Jacobian's values and index arrays (as many
copies as the code holds at once), the solver's own data (the march's
index maps, the slab band, the characteristic net, a sparse LU) and the
fields kept for the result.  A solve goes through phases (the pattern
set-up, the Newton steps, the checks on the solution); the estimate is the
largest phase, and its items are what that phase holds at its peak.  Sizes
are 8 bytes per float64 and int64 entry, 4 per int32 index, 1 per boolean.

The counts follow the code of :mod:`flexible.spacetime` (assembly, march,
recursive, product), :mod:`flexible.characteristics` and the planners line
by line; ``tests/test_memory.py`` checks the nonzero counts against the
assembled systems and the estimates against the bytes the solvers actually
allocate (``tracemalloc``).  What they leave out is not mesh-sized: the
interpreter, the libraries and their first use (BLAS buffers, CasADi
functions), a few tens of MB; :func:`current_bytes` reports what the
process holds, and a plan adds the estimate to it.

Only a sparse LU (SuperLU with COLAMD ordering, of the membrane and of
``solver.linear_solver = "direct"``) has a size that is unknown before it
is factorised.  It gets two bounds: at least the Jacobian's own nonzeros
(``L + U`` holds every entry of the matrix), at most a band LU with partial
pivoting of the same matrix, which holds ``N (3 b + 1)`` values for
half-bandwidth ``b`` in a time-major ordering of the unknowns (counted at
12 bytes each, a value and an index, as SuperLU stores them).  A plan is
refused when even the lower bound exceeds the available memory.

Functions here do arithmetic on Python integers only: they allocate
nothing of the mesh's size, so a scene with 10^8 elements is refused at
once.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field

from ffcontrol import kinds
from ffcontrol.footprint import fmt


class MemoryWarning(UserWarning):
    """The upper bound of a plan's memory exceeds the available memory (it may still fit)."""


@dataclass
class MemoryEstimate:
    """Estimated peak memory of a plan on top of the current process.

    Attributes
    ----------
    total : int
        Bytes at the peak (for a sparse LU: with its upper bound).
    items : dict
        What the peak phase holds: name -> bytes, largest first.
    solver : str
        The solver the estimate refers to.
    how : str
        One line: where the peak is and what sets it.
    key : str
        The mesh key whose refinement grows the estimate most.
    lower : int
        Bytes that are certainly needed (equal to ``total`` unless a sparse
        LU's fill is unknown).
    lower_items : dict
        The items of ``lower``.
    unknowns, nonzeros : int or None
        Unknowns and Jacobian nonzeros of the system solved (per rope for a
        transport), from the closed-form counts.
    baseline : int
        Resident memory of this process when the estimate was made.
    notes : list of str
        Remarks on the estimate (the bounds of a sparse LU).
    """

    total: int
    items: dict
    solver: str
    how: str
    key: str
    lower: int
    lower_items: dict = field(default_factory=dict)
    unknowns: int | None = None
    nonzeros: int | None = None
    baseline: int = 0
    notes: list = field(default_factory=list)

    @property
    def dominant(self):
        """Name of the largest item."""
        return max(self.items, key=self.items.get)


def available_bytes():
    """Memory available to a new allocation without swapping: ``MemAvailable`` of /proc/meminfo.

    Falls back to the free physical pages (``os.sysconf``) elsewhere; None if neither is known.
    """
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def current_bytes():
    """Resident memory of this process (``VmRSS`` of /proc/self/status); 0 if unknown."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


# -- closed-form counts ----------------------------------------------------------
def _dominant_key(footprint, sizes, total):
    """The mesh key whose doubling grows the estimate most (ties: the one with more elements)."""
    if len(sizes) == 1:
        return next(iter(sizes))
    growth = {}
    for key, value in sizes.items():
        if isinstance(value, (list, tuple)):
            g = max(
                footprint({key: [2 * v if i == j else v for j, v in enumerate(value)]})["total"]
                for i in range(len(value))
            )
        else:
            g = footprint({key: 2 * value})["total"]
        size = value[0] * value[1] if isinstance(value, (list, tuple)) else value
        growth[key] = (round(g / max(total, 1), 1), size)
    return max(sizes, key=lambda k: growth[k])


def footprint_estimate(footprint, sizes):
    """The :class:`MemoryEstimate` of a plan whose closed-form footprint is known, before anything is built.

    Parameters
    ----------
    footprint : callable
        ``footprint(changes)`` is the estimate (see :mod:`ffcontrol.footprint`) with the mesh sizes of
        ``changes`` (a dict by mesh key) in place of the plan's.
    sizes : dict
        The plan's mesh sizes by their keys (``"beam.elements"``, ...): the keys a refusal may name.

    Returns
    -------
    MemoryEstimate
    """
    e = footprint({})
    return MemoryEstimate(
        total=int(e["total"]),
        items=e["items"],
        solver=e["solver"],
        how=e["how"],
        key=_dominant_key(footprint, sizes, e["total"]),
        lower=int(e["lower"]),
        lower_items=e["lower_items"],
        unknowns=e["unknowns"],
        nonzeros=e["nonzeros"],
        baseline=current_bytes(),
        notes=e["notes"],
    )


def estimate(scene, workers=None, executor=None, linear_solver=None):
    """Memory a plan of ``scene`` needs, from its mesh sizes and solver, before anything is built.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        A scene of a kind that is planned.
    workers, executor : optional
        For a transport: the overrides of ``solver.workers`` and
        ``solver.executor`` that :func:`ffcontrol.cascade.plan_transport` gets.
    linear_solver : {"march", "direct"}, optional
        The override of ``solver.linear_solver`` that :func:`ffcontrol.planner.plan` gets.

    Returns
    -------
    MemoryEstimate

    Raises
    ------
    ValueError
        The scene's kind has nothing to plan (a pendulum).
    """
    kind = kinds.get(scene["scene.kind"])
    if not kind.planned:
        raise ValueError(f"a {kind.name} scene has nothing to plan")
    if linear_solver is not None and "solver.linear_solver" in scene:
        scene = type(scene)(scene)
        scene["solver.linear_solver"] = linear_solver
    parallel = kind.parallel(scene, workers, executor)
    sizes = {k: scene[k] for k in kind.mesh_keys(scene)}
    refined = {}
    if scene.get("solver.extrapolate"):  # the plan on the refined mesh is what has to fit
        refined = sizes = {k: 2 * v for k, v in sizes.items()}
    return footprint_estimate(lambda changes: kind.footprint(scene, {**refined, **changes}, parallel), sizes)


def describe(est, available=None):
    """One line for ``ffcontrol check``: the estimate, its largest part, what the process holds, what is available.

    Parameters
    ----------
    est : MemoryEstimate
        From :func:`estimate`.
    available : int, optional
        Bytes available (default :func:`available_bytes`).

    Returns
    -------
    str
    """
    available = available_bytes() if available is None else available
    big = est.dominant
    span = (
        f"at least {fmt(est.lower)}, at most {fmt(est.total)}"
        if est.lower < est.total
        else f"an estimated {fmt(est.total)}"
    )
    held = current_bytes() or est.baseline
    tail = "" if available is None else f"; {fmt(available)} available"
    return (
        f"memory: the plan needs {span} (largest part: {big}, {fmt(est.items[big])}) on top of the "
        f"{fmt(held)} this process holds now (interpreter, libraries, the checks so far){tail}"
    )


_WARNED = set()


def require_fits(scene, available=None, out=None, workers=None, executor=None, linear_solver=None):
    """Refuse a plan that cannot fit in memory; warn when it might not.

    Parameters
    ----------
    scene : ffcontrol.scene.Scene
        The scene to be planned.
    available : int, optional
        Bytes available (default :func:`available_bytes`).
    out : file, optional
        Where to write the warning line (e.g. ``sys.stdout``); default a
        :class:`MemoryWarning`.  A warning is given once per process.
    workers, executor, linear_solver : optional
        As for :func:`estimate`.

    Returns
    -------
    MemoryEstimate or None
        None for a kind that is not planned.

    Raises
    ------
    ffcontrol.planner.PlanError
        The estimate (its lower bound, for a sparse LU) exceeds the available
        memory; the one-line message names the dominant mesh key.
    """
    if not kinds.get(scene["scene.kind"]).planned:
        return None
    return require_estimate_fits(estimate(scene, workers, executor, linear_solver), available, out)


def require_estimate_fits(est, available=None, out=None):
    """Refuse a plan whose estimate cannot fit in memory; warn when it might not.

    Parameters
    ----------
    est : MemoryEstimate
        From :func:`estimate` or :func:`footprint_estimate`.
    available : int, optional
        Bytes available (default :func:`available_bytes`).
    out : file, optional
        Where to write the warning line; default a :class:`MemoryWarning`.  A warning is given once
        per process.

    Returns
    -------
    MemoryEstimate
        ``est``.

    Raises
    ------
    ffcontrol.planner.PlanError
        As :func:`require_fits`.
    """
    from ffcontrol.errors import PlanError

    available = available_bytes() if available is None else available
    if available is None:
        return est
    if est.lower > available:
        need = "at least" if est.lower < est.total else "an estimated"
        items = est.lower_items or est.items
        big = max(items, key=items.get)
        raise PlanError(
            f"{est.key}: the plan needs {need} {fmt(est.lower)} ({big}: {fmt(items[big])}; "
            f"{est.solver}) but {fmt(available)} are available; use fewer elements"
        )
    if est.total > available:
        msg = (
            f"{est.key}: the plan may need up to {fmt(est.total)} (at least {fmt(est.lower)}; the fill of its "
            f"sparse LU is known only once it is factorised) and {fmt(available)} are available"
        )
        if msg not in _WARNED:
            _WARNED.add(msg)
            if out is not None:
                print(f"warning: {msg}", file=out)
            else:
                warnings.warn(msg, MemoryWarning, stacklevel=3)
    return est
