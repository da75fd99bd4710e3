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
"""

from __future__ import annotations

import functools
import importlib.metadata
import inspect

import casadi as ca
import numpy as np

ENTRY_POINT_GROUP = "ffcontrol.laws"

# CasADi's operations that StringLaw.tension_expression rewrites in another system of symbols, given
# the module F of its functions (CasADi's symbols take the built-in abs, Exudyn's do not)
_REPLAY = {
    ca.OP_ASSIGN: lambda F, a: a,
    ca.OP_ADD: lambda F, a, b: a + b,
    ca.OP_SUB: lambda F, a, b: a - b,
    ca.OP_MUL: lambda F, a, b: a * b,
    ca.OP_DIV: lambda F, a, b: a / b,
    ca.OP_POW: lambda F, a, b: a**b,
    ca.OP_CONSTPOW: lambda F, a, b: a**b,
    ca.OP_NEG: lambda F, a: -a,
    ca.OP_SQ: lambda F, a: a * a,
    ca.OP_TWICE: lambda F, a: a + a,
    ca.OP_INV: lambda F, a: 1 / a,
    ca.OP_FABS: lambda F, a: getattr(F, "abs", abs)(a),
    **{
        getattr(ca, f"OP_{name.upper()}"): (lambda name: lambda F, a: getattr(F, name)(a))(name)  # noqa: B023
        for name in ("sqrt", "exp", "log", "sin", "cos", "tan", "sinh", "cosh", "tanh")
    },
}


class StringLaw:
    """A constitutive law of the string, defined by its stored energy :meth:`energy`.

    Subclasses implement :meth:`energy`; their further constructor arguments
    are the law's parameters (floats, given by keyword).

    Parameters
    ----------
    EA : float
        Axial stiffness [N]; ``N'(1) = EA`` for the laws of the thesis.

    Raises
    ------
    ValueError
        ``EA`` is not a positive number.

    Attributes
    ----------
    name : str or None
        The name the law was made under (set by :func:`make_law`).
    parameters : dict
        The parameters it was made with (set by :func:`make_law`).
    linear : bool
        True for ``N = EA (v - 1)`` exactly, i.e. a linear spring of stiffness
        ``EA`` per unit length.
    """

    name = None
    linear = False
    # Newton on N(v) = N converges quadratically; the cap only ends a law on which it cycles
    _NEWTON_ITERATIONS = 100
    # point counts of the mapped CasADi functions: a call goes through these instead of building a map
    # of its own size (building one costs about as much as evaluating it)
    _CHUNKS = (1, 16, 256, 4096)

    def __init__(self, EA):
        if not (np.isfinite(EA) and EA > 0):
            raise ValueError(f"EA must be a positive number (got {EA!r})")
        self.EA = float(EA)
        self.parameters = {}
        self._maps = {}

    def __repr__(self):
        """The constructor call that makes the law: its class, ``EA`` and its parameters."""
        args = ", ".join(f"{k}={v!r}" for k, v in {"EA": self.EA, **self.parameters}.items())
        return f"{type(self).__name__}({args})"

    def energy(self, v):
        """Stored energy per unit reference length ``W(v)`` [J/m].

        Parameters
        ----------
        v : casadi.SX or float
            Stretch; written with arithmetic and CasADi's functions
            (``ca.log``, ``ca.sqrt`` ...), the expression accepts a CasADi
            symbol, from which the base class derives the tension.

        Returns
        -------
        casadi.SX or float
        """
        raise NotImplementedError

    # -- derived by automatic differentiation ------------------------------
    def __getstate__(self):
        """The law's attributes for pickling, without its CasADi functions."""
        # the CasADi buffers cannot be pickled (a process pool sends laws); they are rebuilt on demand
        return {**self.__dict__, "_maps": {}}

    def _function(self, count):
        """``v -> (W, N, N')`` mapped over ``count`` points: its input, outputs and run, bound once."""
        self.__dict__.setdefault("_maps", {})
        if count not in self._maps:
            v = ca.SX.sym("v")
            W = self.energy(v)
            N = ca.gradient(W, v)
            law = ca.Function("law", [v], [W, N, ca.jacobian(N, v)])
            mapped = law.map(count, "serial") if count > 1 else law
            buf, run = mapped.buffer()
            # padding stays at the stress-free stretch, where every law is defined
            arg, res = np.ones(count), np.empty((3, count))
            buf.set_arg(0, memoryview(arg))
            for k in range(3):
                buf.set_res(k, memoryview(res[k]))
            # the buffer needs its Function alive
            self._maps[count] = (arg, res, run, buf, mapped)
        return self._maps[count][:3]

    def _derived(self, v):
        """``W``, ``N = W'`` and ``N'`` at stretches ``v`` (any shape) by AD of :meth:`energy`."""
        if isinstance(v, (float, int)):
            # a spring user function of the verifier asks for one stretch at a time
            arg, res, run = self._function(1)
            arg[0] = v
            run()
            return float(res[0, 0]), float(res[1, 0]), float(res[2, 0])
        v = np.asarray(v, float)
        flat = v.reshape(-1)
        out = np.empty((3, len(flat)))
        lo = 0
        while lo < len(flat):
            left = len(flat) - lo
            # the largest map that the points fill; the last few padded to the smallest map but one
            count = (
                1
                if left == 1
                else self._CHUNKS[1]
                if left <= self._CHUNKS[1]
                else max(c for c in self._CHUNKS if c <= left)
            )
            hi = min(lo + count, len(flat))
            arg, res, run = self._function(count)
            arg[: hi - lo] = flat[lo:hi]
            arg[hi - lo :] = 1.0
            run()
            out[:, lo:hi] = res[:, : hi - lo]
            lo = hi
        return tuple(o.reshape(v.shape) for o in out)

    def stored_energy(self, v):
        """Stored energy per unit reference length ``W(v)`` [J/m] at stretches ``v``, as numbers.

        Parameters
        ----------
        v : array_like or float
            Stretches.

        Returns
        -------
        ndarray or float
            Of the shape of ``v`` (a float for a float).
        """
        return self._derived(v)[0]

    def tension(self, v):
        """Tension ``N(v) = W'(v)`` [N] at stretches ``v``.

        Parameters
        ----------
        v : array_like or float
            Stretches.

        Returns
        -------
        ndarray or float
            Of the shape of ``v`` (a float for a float).
        """
        return self._derived(v)[1]

    def tension_and_slope(self, v):
        """Tension ``N(v)`` and its slope ``N'(v)`` at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        N, dN : ndarray
            Of the shape of ``v``.
        """
        _, N, dN = self._derived(v)
        return N, dN

    def stretch_for_tension(self, N):
        """Inverse law: the stretch ``v`` with ``N(v) = N``, by a vectorised Newton iteration.

        Parameters
        ----------
        N : array_like
            Tensions [N]; entries that are not finite give NaN.

        Returns
        -------
        ndarray
            Stretches, of the shape of ``N``.

        Raises
        ------
        ValueError
            The law is not invertible on the way (``N'(v) <= 0``), or no
            stretch carries some tension.
        """
        N = np.asarray(N, float)
        target = N.reshape(-1)
        known = np.isfinite(target)
        n = np.where(known, target, 0.0) / self.EA
        # the linear law's stretch under tension; under compression one that stays positive
        v = np.where(n >= 0, 1 + n, 1 / (1 + np.abs(n)))
        active = known.copy()
        for _ in range(self._NEWTON_ITERATIONS):
            if not active.any():
                break
            Na, dNa = self.tension_and_slope(v[active])
            if not np.all(dNa > 0):
                k = int(np.flatnonzero(~(dNa > 0))[0])
                raise ValueError(
                    f"law {self.name or type(self).__name__!r} is not invertible at stretch "
                    f"{v[active][k]:.6g}: N'(v) = {dNa[k]:.4g} is not positive"
                )
            step = (Na - target[active]) / dNa
            old = v[active]
            # a stretch is positive: a step beyond zero goes half-way there instead
            new = np.where(old - step > 0, old - step, 0.5 * old)
            v[active] = new
            done = np.abs(step) <= 4 * np.finfo(float).eps * np.abs(new)
            active[np.flatnonzero(active)[done]] = False
        residual = np.abs(self.tension(v[known]) - target[known])
        if np.any(~(residual <= 1e-9 * (self.EA + np.abs(target[known])))):
            k = int(np.argmax(~(residual <= 1e-9 * (self.EA + np.abs(target[known])))))
            raise ValueError(
                f"law {self.name or type(self).__name__!r}: no stretch found that carries the "
                f"tension {target[known][k]:.6g} N"
            )
        return np.where(known, v, np.nan).reshape(N.shape)

    def wave_speed_factors(self, v):
        """Squared wave speeds relative to ``EA / rhoA`` at stretches ``v`` (thesis (4.22)).

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        longitudinal, transversal : ndarray
            ``N'(v) / EA`` and ``N(v) / (v EA)``: ``c_long^2 = N'(v) / rhoA``,
            ``c_trans^2 = N / (v rhoA)``.
        """
        v = np.asarray(v, float)
        N, dN = self.tension_and_slope(v)
        return dN / self.EA, N / (v * self.EA)

    def tension_expression(self, v, functions):
        """The tension ``N(v)`` as an expression in another system of symbols.

        The base class rewrites CasADi's expression of ``N = W'``, operation
        by operation, with ``v`` and ``functions``; Exudyn's symbolic user
        functions (:func:`ffcontrol.verify.rope.add_chain`) take it.

        Parameters
        ----------
        v : object
            The stretch in that system (an ``exudyn.symbolic.Real``; with
            ``numpy``, an array; with ``casadi``, a symbol).
        functions : module
            Its ``sqrt``, ``exp``, ``log``, ``sin``, ``cos``, ``tan``, ``sinh``,
            ``cosh``, ``tanh`` and, if it has one, ``abs`` (``exudyn.symbolic``,
            ``numpy``, ``casadi``).

        Returns
        -------
        object or None
            None if ``N`` holds an operation outside these (a condition, say)
            or one that the system cannot do (a number to a symbolic power).
        """
        self.__dict__.setdefault("_maps", {})
        if "tension" not in self._maps:
            s = ca.SX.sym("v")
            self._maps["tension"] = ca.Function("tension", [s], [ca.gradient(self.energy(s), s)])
        f = self._maps["tension"]
        work, out = {}, None
        for k in range(f.n_instructions()):
            op, args, res = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
            if op == ca.OP_CONST:
                work[res[0]] = f.instruction_constant(k)
            elif op == ca.OP_INPUT:
                work[res[0]] = v
            elif op == ca.OP_OUTPUT:
                out = work[args[0]]
            elif op in _REPLAY:
                try:
                    work[res[0]] = _REPLAY[op](functions, *(work[a] for a in args))
                except TypeError:
                    return None
            else:
                return None
        return out

    def check(self):
        """Refuse a law whose reference length is not stress-free or that does not stiffen there.

        Raises
        ------
        ValueError
            ``N(1) != 0`` or ``N'(1) <= 0`` (with the values).
        """
        N, dN = (float(a[0]) for a in self.tension_and_slope(np.ones(1)))
        label = self.name or type(self).__name__
        if not (np.isfinite(N) and abs(N) <= 1e-9 * self.EA):
            raise ValueError(
                f"law {label!r}: the tension at the stress-free stretch 1 must vanish (got N(1) = {N:.6g})"
            )
        if not (np.isfinite(dN) and dN > 0):
            raise ValueError(f"law {label!r}: the tension must grow with the stretch at v = 1 (got N'(1) = {dN:.6g})")


class HyperelasticLaw(StringLaw):
    """The hyperelastic law (2.7): ``W = EA/4 (v^2 - 2 ln v - 1)``, ``N = EA/2 (v - 1/v)``.

    Parameters
    ----------
    EA : float
        Axial stiffness [N].
    """

    def energy(self, v):
        return self.EA / 4 * (v**2 - 2 * ca.log(v) - 1)

    def stored_energy(self, v):
        """Stored energy ``W(v) = EA/4 (v^2 - 2 ln v - 1)`` [J/m] at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        v = np.asarray(v, float)
        return self.EA / 4 * (v**2 - 2 * np.log(v) - 1)

    def tension(self, v):
        """Tension ``N(v) = EA/2 (v - 1/v)`` [N] at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        v = np.asarray(v, float)
        return self.EA / 2 * (v - 1 / v)

    def tension_and_slope(self, v):
        v = np.asarray(v, float)
        return self.EA / 2 * (v - 1 / v), self.EA / 2 * (1 + 1 / v**2)

    def stretch_for_tension(self, N):
        n = np.asarray(N, float) / self.EA
        return n + np.sqrt(n**2 + 1)

    def wave_speed_factors(self, v):
        v = np.asarray(v, float)
        return 0.5 * (1 + 1 / v**2), 0.5 * (1 - 1 / v**2)

    def tension_expression(self, v, functions):
        return self.EA / 2 * (v - 1 / v)


class LinearLaw(StringLaw):
    """The linear law (2.8): ``W = EA/2 (v - 1)^2``, ``N = EA (v - 1)``.

    Parameters
    ----------
    EA : float
        Axial stiffness [N].
    """

    linear = True

    def energy(self, v):
        return self.EA / 2 * (v - 1) ** 2

    def stored_energy(self, v):
        """Stored energy ``W(v) = EA/2 (v - 1)^2`` [J/m] at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        v = np.asarray(v, float)
        return self.EA / 2 * (v - 1) ** 2

    def tension(self, v):
        """Tension ``N(v) = EA (v - 1)`` [N] at stretches ``v``.

        Parameters
        ----------
        v : array_like
            Stretches.

        Returns
        -------
        ndarray
            Of the shape of ``v``.
        """
        v = np.asarray(v, float)
        return self.EA * (v - 1)

    def tension_and_slope(self, v):
        v = np.asarray(v, float)
        return self.EA * (v - 1), np.full_like(v, self.EA)

    def stretch_for_tension(self, N):
        return 1 + np.asarray(N, float) / self.EA

    def wave_speed_factors(self, v):
        v = np.asarray(v, float)
        return np.ones_like(v), (v - 1) / v

    def tension_expression(self, v, functions):
        return self.EA * (v - 1)


# -- registry -------------------------------------------------------------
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
