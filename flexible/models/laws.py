"""Constitutive laws of the string, each given by its stored energy ``W(v)``, and their registry.

A law is a :class:`StringLaw`: the stored energy per unit reference length
``W(v)`` of the stretch ``v = |x_s|`` (thesis Ex. 2.1).  Everything the
string needs follows from it: the tension ``N = W'(v)``, its slope ``N'(v)``,
the inverse law ``v(N)`` and the wave-speed factors.  The base class
derives them by CasADi automatic differentiation; a law with closed forms
overrides them, as the two laws of the thesis do:

* ``"hyperelastic"``: ``W = EA/4 (v^2 - 2 ln v - 1)``, ``N = EA/2 (v - 1/v)`` (2.7)
* ``"linear"``: ``W = EA/2 (v - 1)^2``, ``N = EA (v - 1)`` (2.8)

Laws are made by name (:func:`make_law`).  Other packages add laws with
:func:`register_law` or, without being imported by anyone, through the
entry-point group ``"ffcontrol.laws"``: an entry point's name is the law's
name and its object the factory (usually the :class:`StringLaw` subclass).

This module is the public entry point of the laws: besides the registry it
re-exports :class:`StringLaw` (:mod:`flexible.models.string_law`) and the
built-in laws (:mod:`flexible.models.builtin_laws`).
"""

from __future__ import annotations

import functools
import importlib.metadata
import inspect

from flexible.models.builtin_laws import HyperelasticLaw, LinearLaw
from flexible.models.string_law import StringLaw

ENTRY_POINT_GROUP = "ffcontrol.laws"


BUILTIN_LAWS = {"hyperelastic": HyperelasticLaw, "linear": LinearLaw}
_registered = dict(BUILTIN_LAWS)


def register_law(name, factory):
    """Make a law known by name.

    Parameters
    ----------
    name : str
        The name scenes give as ``rope.law``.
    factory : callable
        ``factory(EA, **parameters)`` returns a :class:`StringLaw`; its
        keyword arguments other than ``EA`` are the law's parameters.

    Raises
    ------
    ValueError
        ``name`` is not a non-empty string, names a built-in law, or
        ``factory`` is not callable.
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"a law's name must be a non-empty string (got {name!r})")
    if name in BUILTIN_LAWS:
        raise ValueError(f"law {name!r} is built in and cannot be replaced")
    if not callable(factory):
        raise ValueError(f"the factory of law {name!r} must be callable (got {factory!r})")
    _registered[name] = factory


class _Plugin:
    """A law announced by an entry point; its module is imported when the law is first made."""

    def __init__(self, entry_point):
        self.entry_point = entry_point
        dist = getattr(entry_point, "dist", None)
        self.label = f"{dist.name if dist is not None else 'plugin'} ({entry_point.value})"
        self._factory = None

    def factory(self):
        if self._factory is None:
            try:
                self._factory = self.entry_point.load()
            except Exception as exc:  # whatever a broken plugin raises, it is the plugin's
                text = str(exc).splitlines()[0] if str(exc) else ""
                raise ValueError(
                    f"law {self.entry_point.name!r}: the plugin {self.label} cannot be loaded "
                    f"({type(exc).__name__}{': ' + text if text else ''})"
                ) from None
            if not callable(self._factory):
                self._factory = None
                raise ValueError(f"law {self.entry_point.name!r}: the plugin {self.label} is not a factory of laws")
        return self._factory


@functools.cache
def _plugins():
    """The laws of the entry-point group, by name, read once (the first of a name counts)."""
    found = {}
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name not in BUILTIN_LAWS and ep.name not in found:
            found[ep.name] = _Plugin(ep)
    return found


def law_names():
    """Names of every known law: the built-in ones, then the registered and the installed ones, sorted.

    Returns
    -------
    tuple of str
    """
    others = (set(_registered) | set(_plugins())) - set(BUILTIN_LAWS)
    return tuple(BUILTIN_LAWS) + tuple(sorted(others))


def law_factory(name):
    """The factory of the law ``name``, importing its plugin if an entry point announced it.

    Parameters
    ----------
    name : str

    Returns
    -------
    callable
        ``factory(EA, **parameters)``.

    Raises
    ------
    ValueError
        An unknown name (naming the known ones) or a plugin that cannot be loaded.
    """
    if name in _registered:
        return _registered[name]
    plugin = _plugins().get(name)
    if plugin is None:
        raise ValueError(f"unknown law {name!r} (known: {', '.join(law_names())})")
    return plugin.factory()


def law_parameter_names(factory):
    """The parameters a law's factory takes besides ``EA``, read from its signature.

    Parameters
    ----------
    factory : callable
        ``factory(EA, **parameters)``, as :func:`register_law` takes it.

    Returns
    -------
    tuple of (tuple of str, tuple of str) or None
        ``(required, optional)``: the names of the parameters after the
        first without and with a default; None if the factory takes any
        keyword (``**kwargs``) or has no signature to read.
    """
    try:
        signature = inspect.signature(factory)
    except (TypeError, ValueError):
        return None
    params = list(signature.parameters.values())[1:]  # the first is EA
    if any(p.kind is p.VAR_KEYWORD for p in params):
        return None
    named = [p for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    return (
        tuple(p.name for p in named if p.default is p.empty),
        tuple(p.name for p in named if p.default is not p.empty),
    )


def make_law(name, EA, **parameters):
    """The law ``name`` with axial stiffness ``EA`` and the given parameters.

    Parameters
    ----------
    name : str
        A name of :func:`law_names`.
    EA : float
        Axial stiffness [N].
    **parameters : float
        The law's own parameters.

    Returns
    -------
    StringLaw
        Checked by :meth:`StringLaw.check`.

    Raises
    ------
    ValueError
        An unknown law or parameter (naming it and the known ones), a
        missing or invalid parameter, a plugin that cannot be loaded, or a
        law that fails :meth:`StringLaw.check`.
    """
    factory = law_factory(name)
    names = law_parameter_names(factory)
    if names is not None:
        required, optional = names
        known = required + optional
        unknown = [p for p in parameters if p not in known]
        if unknown:
            raise ValueError(
                f"law {name!r} has no parameter {unknown[0]!r} (its parameters: "
                f"{', '.join(known) if known else 'none'})"
            )
        missing = [p for p in required if p not in parameters]
        if missing:
            raise ValueError(f"law {name!r} needs the parameter{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
    try:
        law = factory(EA, **parameters)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"law {name!r}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
    if not isinstance(law, StringLaw):
        raise ValueError(f"law {name!r}: its factory returned {type(law).__name__}, not a StringLaw")
    law.name = name
    law.parameters = dict(parameters)
    law.check()
    return law
