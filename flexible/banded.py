"""LU factors of band matrices, in compiled code of ours once it is built, else LAPACK through SciPy.

The recursive space stepping and the static equilibrium solve small band systems: a slab's Newton
matrix, the time mass of the contact forces, the tangent of the equilibrium.  LAPACK's ``gbtrf`` /
``gbtrs`` do it well, but reaching them through SciPy costs a quarter of a second of imports in every
process, more than a rope plan of a thousand unknowns takes.  :data:`BAND_LU_C` is the same algorithm
(LU with partial pivoting of ``gbtf2``, the unblocked form ``gbtrf`` takes for such bands) in C;
the compiled slab iteration (:mod:`flexible.spacetime.compiled_slab`) contains it, and
:class:`BandLU` calls it through a small library of its own, compiled and cached like the model
functions (:mod:`flexible.models.native`).  Until that library exists, and without a compiler,
:class:`BandLU` uses SciPy's LAPACK.  Both pivot alike; their solutions agree to round-off (tested).
"""

from __future__ import annotations

import ctypes
import functools

import numpy as np

# LAPACK's band storage for gbtrf, column major: entry (i, j) of the matrix at ab[kl + ku + i - j, j],
# ldab = 2 kl + ku + 1 (the first kl rows are room for the fill-in of the pivoting)
BAND_LU_C = r"""
#include <math.h>

#define AB(row, col) ab[(kv + (row) - (col)) + (col) * ldab]

/* LU with partial pivoting of a band matrix in gbtrf storage (LAPACK's gbtf2); 0, or 1 if singular */
static int band_lu(double* ab, int n, int kl, int ku, int* ipiv) {
  int ldab = 2 * kl + ku + 1, kv = ku + kl, j, i, c, ju = 0, singular = 0;
  for (j = 0; j < n; j++) {
    int km = (kl < n - 1 - j) ? kl : n - 1 - j, jp = 0;
    double big = fabs(AB(j, j));
    for (i = 1; i <= km; i++)
      if (fabs(AB(j + i, j)) > big) { big = fabs(AB(j + i, j)); jp = i; }
    ipiv[j] = j + jp;
    if (AB(j + jp, j) == 0.0) { singular = 1; continue; }
    int last = j + ku + jp; if (last > n - 1) last = n - 1; if (last > ju) ju = last;
    if (jp != 0)
      for (c = j; c <= ju; c++) { double t = AB(j, c); AB(j, c) = AB(j + jp, c); AB(j + jp, c) = t; }
    double piv = AB(j, j);
    for (i = 1; i <= km; i++) AB(j + i, j) /= piv;
    for (c = j + 1; c <= ju; c++) {
      double u = AB(j, c);
      if (u != 0.0)
        for (i = 1; i <= km; i++) AB(j + i, c) -= AB(j + i, j) * u;
    }
  }
  return singular;
}

/* solve with the factors of band_lu, one right-hand side b of length n, in place */
static void band_solve(const double* ab, int n, int kl, int ku, const int* ipiv, double* b) {
  int ldab = 2 * kl + ku + 1, kv = ku + kl, j, i;
  for (j = 0; j < n; j++) {
    int km = (kl < n - 1 - j) ? kl : n - 1 - j;
    if (ipiv[j] != j) { double t = b[j]; b[j] = b[ipiv[j]]; b[ipiv[j]] = t; }
    for (i = 1; i <= km; i++) b[j + i] -= AB(j + i, j) * b[j];
  }
  for (j = n - 1; j >= 0; j--) {
    b[j] /= AB(j, j);
    int top = j - kv; if (top < 0) top = 0;
    for (i = top; i < j; i++) b[i] -= AB(i, j) * b[j];
  }
}

#undef AB
"""

# the entry points of BandLU's own library
_EXPORTS = r"""
int ff_band_lu(double* ab, int n, int kl, int ku, int* ipiv) { return band_lu(ab, n, kl, ku, ipiv); }

/* nrhs right-hand sides, each contiguous (b[r * n .. r * n + n - 1]) */
void ff_band_solve(const double* ab, int n, int kl, int ku, const int* ipiv, double* b, int nrhs) {
  int r;
  for (r = 0; r < nrhs; r++) band_solve(ab, n, kl, ku, ipiv, b + (long)r * n);
}
"""


@functools.lru_cache(maxsize=1)
def _build():
    from flexible.models.native import NativeBuild

    return NativeBuild([], BAND_LU_C + _EXPORTS, "band_lu")


_functions = None


def _library():
    """The two C functions once their library is loaded, else None (compiling, failed or interpreted)."""
    global _functions
    if _functions is None:
        lib = _build().load_library()
        if lib is None:
            return None
        # raw addresses: the solves are small, and typed pointers would cost more than some of them
        v, i = ctypes.c_void_p, ctypes.c_int
        lib.ff_band_lu.argtypes = [v, i, i, i, v]
        lib.ff_band_lu.restype = i
        lib.ff_band_solve.argtypes = [v, i, i, i, v, v, i]
        lib.ff_band_solve.restype = None
        _functions = (lib.ff_band_lu, lib.ff_band_solve)
    return _functions


class BandLU:
    """LU factors, with partial pivoting, of a band matrix in LAPACK's ``gbtrf`` storage.

    Parameters
    ----------
    ab : ndarray, shape (2 kl + ku + 1, n)
        Entry ``(i, j)`` of the matrix at ``ab[kl + ku + i - j, j]``; the first ``kl`` rows are
        work space.  Not changed.
    kl, ku : int
        Sub- and superdiagonals.

    Attributes
    ----------
    singular : bool
        A pivot is exactly zero: :meth:`solve` then returns values that are not finite.
    compiled : bool
        The factors come from the compiled code (else from SciPy's LAPACK).
    """

    def __init__(self, ab, kl, ku):
        self.kl, self.ku = int(kl), int(ku)
        self.n = ab.shape[1]
        functions = _library()
        self.compiled = functions is not None
        if self.compiled:
            self._lu = np.array(ab, dtype=float, order="F")
            self._piv = np.empty(self.n, dtype=np.intc)
            flag = functions[0](self._lu.ctypes.data, self.n, self.kl, self.ku, self._piv.ctypes.data)
            self.singular = bool(flag)
        else:
            from scipy.linalg.lapack import dgbtrf

            self._lu, self._piv, info = dgbtrf(np.array(ab, dtype=float), self.kl, self.ku)
            if info < 0:
                raise RuntimeError(f"LAPACK gbtrf: argument {-info} is invalid")
            self.singular = info > 0

    def solve(self, b):
        """The solution for one or several right-hand sides.

        Parameters
        ----------
        b : ndarray, shape (n,) or (n, k)

        Returns
        -------
        ndarray, shaped like ``b``
        """
        b = np.asarray(b, dtype=float)
        if not self.compiled:
            from scipy.linalg.lapack import dgbtrs

            x, _ = dgbtrs(self._lu, self.kl, self.ku, b, self._piv)
            return x
        # each right-hand side contiguous: the transpose of b in C order
        x = np.array(b.reshape(self.n, -1).T, order="C")
        _library()[1](self._lu.ctypes.data, self.n, self.kl, self.ku, self._piv.ctypes.data, x.ctypes.data, x.shape[0])
        return x.T.reshape(b.shape)
