"""The constitutive law of a string, defined by its stored energy ``W(v)``.

A :class:`StringLaw` gives the stored energy per unit reference length
``W(v)`` of the stretch ``v = |x_s|`` (thesis Ex. 2.1); the tension
``N = W'(v)``, its slope ``N'(v)``, the inverse law ``v(N)`` and the
wave-speed factors follow from it by CasADi automatic differentiation.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.expression_rewrite import rewrite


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
        return rewrite(self._maps["tension"], v, functions)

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
