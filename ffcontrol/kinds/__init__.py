"""The registry of system kinds: what a scene can describe, and everything each kind needs.

A kind (a rope, a beam, the cooperative transport, ...) is one :class:`~ffcontrol.kinds.base.Kind`
object in its own module: its scene keys, its checks, how it is planned, checked, verified, drawn
and summarised.  The scene loader, the command line, the verification and the figures ask this
registry for the kind of a scene or a plan and never compare kind names themselves.

The built-in kinds are the modules named in :data:`BUILTIN`; other packages add kinds through the
entry-point group ``ffcontrol.kinds`` (each entry point names a :class:`Kind` instance, or a module
that calls :func:`register` when imported; see ``docs/extending.md``).
"""

from __future__ import annotations

import importlib
from importlib import metadata

from ffcontrol.errors import SceneError
from ffcontrol.kinds.base import Kind

#: the modules of the built-in kinds, in the order of ``scene.kind``'s choices and of the schema
BUILTIN = ("rope", "beam", "beam3d", "transport", "arm", "membrane", "crane", "carriage", "pendulum")
#: the entry-point group through which other packages register kinds
ENTRY_POINTS = "ffcontrol.kinds"

_KINDS: dict[str, Kind] = {}
_loaded = False


def register(kind):
    """Add a kind to the registry; returns it (so a module can write ``KIND = register(MyKind())``).

    Parameters
    ----------
    kind : Kind

    Raises
    ------
    ValueError
        If it is not a :class:`Kind`, has no name, or its name is taken by another kind.
    """
    if not isinstance(kind, Kind):
        raise ValueError(f"a kind must be an instance of ffcontrol.kinds.Kind (got {type(kind).__name__})")
    if not kind.name or not kind.name.isidentifier():
        raise ValueError(f"a kind's name must be an identifier (got {kind.name!r})")
    known = _KINDS.get(kind.name)
    if known is not None and type(known) is not type(kind):
        raise ValueError(f"kind {kind.name!r} is registered already (by {type(known).__module__})")
    _KINDS[kind.name] = kind
    return kind


def _load():
    global _loaded
    if _loaded:
        return
    _loaded = True
    for name in BUILTIN:
        importlib.import_module(f"ffcontrol.kinds.{name}")
    for entry in metadata.entry_points(group=ENTRY_POINTS):
        try:
            obj = entry.load()
        except Exception as exc:  # a broken plugin must not break every scene
            raise SceneError(
                f"scene.kind: the plugin kind '{entry.name}' ({entry.value}) cannot be loaded: "
                f"{type(exc).__name__}: {exc}"
            ) from None
        if isinstance(obj, Kind):
            register(obj)


def kinds():
    """Every registered kind: the built-in ones in the order of :data:`BUILTIN`, then the others in
    registration order (whichever module happened to be imported first)."""
    _load()
    rank = {name: i for i, name in enumerate(BUILTIN)}
    return sorted(_KINDS.values(), key=lambda k: rank.get(k.name, len(BUILTIN)))


def names():
    """The names of every registered kind."""
    return [k.name for k in kinds()]


def get(name):
    """The kind called ``name``.

    Parameters
    ----------
    name : str
        A value of ``scene.kind``.

    Returns
    -------
    Kind

    Raises
    ------
    SceneError
        Naming ``scene.kind`` and the known kinds.
    """
    _load()
    try:
        return _KINDS[name]
    except KeyError:
        raise SceneError(f"scene.kind: must be one of {', '.join(_KINDS)} (got {name!r})") from None


def of(plan, fallback=None):
    """The kind of a plan (its ``kind`` attribute; a rope if it has none).

    Parameters
    ----------
    plan : Plan
        A plan, as :meth:`Kind.plan` returns.
    fallback : str, optional
        The kind to take when the plan's is not registered (duck-typed plans of the figures and
        pages, whose own checks then name what is wrong), instead of raising.

    Returns
    -------
    Kind

    Raises
    ------
    SceneError
        If the plan's kind is not registered and there is no ``fallback``.
    """
    name = getattr(plan, "kind", None) or "rope"
    if fallback is not None and not (isinstance(name, str) and name in names()):
        name = fallback
    return get(name)


__all__ = ["BUILTIN", "ENTRY_POINTS", "Kind", "get", "kinds", "names", "of", "register"]
