"""Numeric evaluation of a model's CasADi expressions at many points at once.

A model writes its stored energy for one point, as a CasADi expression of
that point's arguments (fields and slopes for a 1-D continuum, the
deformation gradient for the membrane); its stresses and tangents are
CasADi derivatives of it.  :class:`PointwiseFunction` turns such expressions
into one numeric function of arrays of N points: a CasADi ``Function``
mapped over a fixed number of points and called through CasADi's buffer
interface, which writes straight into numpy arrays.  Once the compiled C code
of the function is available (:mod:`flexible.models.native`), the same maps
run it instead.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from flexible.models.native import NativeBuild


class PointwiseFunction:
    """CasADi expressions of one point, evaluated at N points per call.

    Parameters
    ----------
    name : str
        Name of the CasADi function.
    inputs : list of casadi.SX
        Purely symbolic arguments of one point (vectors or matrices).
    outputs : list of casadi.SX
        Expressions of ``inputs``; they are densified, since the buffer
        interface writes nonzeros only.
    chunk : int
        Points per mapped call.  Points go in chunks of this size; what is
        left goes through the largest of the maps of ``chunk / 4^k`` points
        (at least 16) that it fills, and the last few points padded to 16, so
        a few maps serve every number of points: building a map of a new size
        costs about as much as evaluating it.
    compiled : bool, optional
        Look for (and build) its compiled twin (:mod:`flexible.models.native`); False for a
        function whose compiled code lives in a library of its own caller.

    Notes
    -----
    An argument of shape ``(r, c)`` is passed as an array of N points that
    reshapes to ``(N, r, c)`` (a vector argument as ``(N, r)``); an output of
    shape ``(r, c)`` comes back as ``(N, r, c)``, in numpy's (row, column)
    order.
    """

    def __init__(self, name, inputs, outputs, chunk=4096, compiled=True):
        # common subexpressions evaluated once: a quarter fewer instructions for a beam's tangent
        self.function = ca.Function(name, list(inputs), [ca.densify(o) for o in outputs], {"cse": True})
        self.chunk = int(chunk)
        f = self.function
        self._in = [(f.size1_in(k), f.size2_in(k)) for k in range(f.n_in())]
        self._out = [(f.size1_out(k), f.size2_out(k)) for k in range(f.n_out())]
        self._mapped = {}
        self._compiled = bool(compiled)
        self._native = NativeBuild(f) if compiled else None
        self._evaluated = f  # the interpreted function until the compiled one is there

    @property
    def compiled(self):
        """True once the calls run the compiled C code."""
        return self._evaluated is not self.function

    def __getstate__(self):
        """The picklable state: the interpreted function, without buffers or the compiled twin."""
        # buffers and a loaded library cannot be pickled: the receiving process rebuilds the first and
        # finds the second in the cache
        state = self.__dict__.copy()
        state["_mapped"] = {}
        state["_evaluated"] = self.function
        state["_native"] = None
        return state

    def __setstate__(self, state):
        """Restore a pickled function and look up its compiled twin in this process's cache."""
        self.__dict__.update(state)
        self._native = NativeBuild(self.function) if self._compiled else None

    def _switch(self):
        """Run the compiled function from now on, if it has appeared."""
        native = self._native.load()
        if native is not None:
            self._evaluated, self._mapped = native, {}
        if native is not None or self._native.path is None:
            self._native = None  # nothing more to wait for

    def _buffer(self, size):
        if size not in self._mapped:
            mapped = self._evaluated.map(size, "serial")
            self._mapped[size] = (mapped, *mapped.buffer())  # the buffer needs its Function alive
        return self._mapped[size][1:]

    def _size(self, count):
        """The map size for ``count`` remaining points: the largest that they fill, at least 16.

        Going down the sizes ``chunk / 4^k`` greedily leaves at most three calls per size and pads
        fewer than 16 points: padding a few hundred points to the next size would double the work.
        """
        size = self.chunk
        while size > 16 and size > count:
            size //= 4
        return max(size, 16)

    def __call__(self, *args, exact=False):
        """Evaluate at N points.

        Parameters
        ----------
        *args : ndarray
            One array per input, the N points first (see the class notes).
        exact : bool, optional
            Use maps of exactly the points given (up to ``chunk`` each) instead of the few standard
            sizes: for a caller that evaluates the same number of points many times, where one
            call without padding is worth a map of its own.

        Returns
        -------
        list of ndarray
            One array per output, shape ``(N, r, c)``.
        """
        if self._native is not None:
            self._switch()
        # CasADi stores matrices column-major: per point, a (r, c) argument is r * c numbers column by column
        cols = [
            np.ascontiguousarray(np.asarray(a, float).reshape(-1, r, c).transpose(0, 2, 1)).reshape(-1, r * c)
            for a, (r, c) in zip(args, self._in)
        ]
        count = len(cols[0])
        sizes = [r * c for r, c in self._out]
        outs = [np.empty((count, n)) for n in sizes]
        lo = 0
        while lo < count:
            # a few points (one line of a slab) go through a small map: padding them to the full chunk
            # would cost as much as evaluating the chunk
            C = min(count - lo, self.chunk) if exact else self._size(count - lo)
            buf, run = self._buffer(C)
            hi = min(lo + C, count)
            if hi - lo == C:
                ins, res = [a[lo:hi] for a in cols], [o[lo:hi] for o in outs]
            else:  # pad the last chunk with a harmless copy of its first point
                idx = np.concatenate([np.arange(lo, hi), np.repeat(lo, C - (hi - lo))])
                ins, res = [a[idx] for a in cols], [np.empty((C, n)) for n in sizes]
            for k, a in enumerate(ins):
                buf.set_arg(k, memoryview(a))
            for k, o in enumerate(res):
                buf.set_res(k, memoryview(o.reshape(-1)))
            run()
            if hi - lo != C:
                for o, oc in zip(outs, res):
                    o[lo:hi] = oc[: hi - lo]
            lo = hi
        return [o.reshape(count, c, r).transpose(0, 2, 1) for o, (r, c) in zip(outs, self._out)]
