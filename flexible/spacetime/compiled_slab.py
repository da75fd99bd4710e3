"""A slab's Newton iteration in compiled code: the slab kernel, the banded LU and the line search in one call.

:class:`~flexible.spacetime.recursive.SpaceStepping` solves one slab after the other; in Python a
Newton step of a slab is two calls of the compiled slab kernel (:mod:`flexible.spacetime.slab_kernel`),
a banded LU and a dozen small array operations, each costing more in call overhead than in
arithmetic.  :func:`compiled_slab` puts the whole iteration of a slab into C: the C code CasADi
generates for the kernel's two functions (one time element, with and without its Jacobian) and a
short Newton loop of ours that calls them for every time element, assembles the slab's residual and
its band matrix, factors it by LU with partial pivoting (:data:`flexible.banded.BAND_LU_C`) and backtracks as the Python loop does.  It is
compiled and cached like the model's other functions (:mod:`flexible.models.native`), and until it is
there, and without a compiler, the Python loop runs.  Both loops make the same decisions on the same
equations; their results agree to round-off (tested).
"""

from __future__ import annotations

import ctypes
import threading

import numpy as np

from flexible.banded import BAND_LU_C
from flexible.models.native import NativeBuild

# The Newton loop of one slab.  Unknowns per time node j = 1..nt: (q, v) of the line, 2m numbers;
# element k (k = 0..nt-1) joins nodes k and k+1.  The band matrix is LAPACK's gbtrf storage, column
# major, kl = ku = 4m - 1, ldab = 2 kl + ku + 1.
_NEWTON = (
    BAND_LU_C
    + r"""
#include <math.h>
#include <string.h>

typedef int (*kernel_fn)(const casadi_real**, casadi_real**, casadi_int*, casadi_real*, int);

typedef struct {
  int nt, m;
  const double *par, *up, *fixed;
  double *Q, *V, *lower;
  double *rows, *jac, *elower, *lo, *hi;
  const casadi_real *arg[16];
  casadi_real *res[16];
  casadi_int *iw;
  casadi_real *w;
} slab_t;

/* the kernel on every time element: the slab's residual R (nt x 2m), its band matrix if ab is given,
   and the row's force on the line (nt x m); returns max |R| (inf when not finite) */
static double slab_eval(slab_t* s, double* R, double* ab, int with_tangent) {
  int nt = s->nt, m = s->m, m2 = 2 * m, m4 = 4 * m, k, j, r, c;
  int kl = 4 * m - 1, ku = kl, ldab = 2 * kl + ku + 1, n = 2 * nt * m;
  double worst = 0.0;
  memset(R, 0, sizeof(double) * n);
  memset(s->lower, 0, sizeof(double) * nt * m);
  if (ab) memset(ab, 0, sizeof(double) * ldab * n);
  for (k = 0; k < nt; k++) {
    memcpy(s->lo, s->Q + k * m, sizeof(double) * m);
    memcpy(s->lo + m, s->V + k * m, sizeof(double) * m);
    memcpy(s->hi, s->Q + (k + 1) * m, sizeof(double) * m);
    memcpy(s->hi + m, s->V + (k + 1) * m, sizeof(double) * m);
    s->arg[0] = s->lo; s->arg[1] = s->hi; s->arg[2] = s->up + k * m; s->arg[3] = s->par;
    s->res[0] = s->rows;
    if (with_tangent) {
      s->res[1] = s->jac; s->res[2] = s->elower;
      slab_tangent(s->arg, s->res, s->iw, s->w, 0);
    } else {
      s->res[1] = s->elower;
      slab_residual(s->arg, s->res, s->iw, s->w, 0);
    }
    /* rows of node t_k (the element's first) belong to slab row k - 1, those of t_k+1 to row k */
    for (r = 0; r < m2; r++) {
      R[k * m2 + r] += s->rows[m2 + r];
      if (k > 0) R[(k - 1) * m2 + r] += s->rows[r];
    }
    for (r = 0; r < m; r++) {
      s->lower[k * m + r] += s->elower[m + r];
      if (k > 0) s->lower[(k - 1) * m + r] += s->elower[r];
    }
    if (!ab) continue;
    /* Jacobian of the element's rows (t_k rows 0..2m-1, t_k+1 rows 2m..4m-1) against its nodes'
       unknowns (t_k columns 0..2m-1, t_k+1 columns 2m..4m-1), column major; node t_0 is known */
    for (r = 0; r < m4; r++) {
      int node_r = (r < m2) ? k - 1 : k;
      if (node_r < 0) continue;
      int row = node_r * m2 + (r % m2);
      for (c = 0; c < m4; c++) {
        int node_c = (c < m2) ? k - 1 : k;
        if (node_c < 0) continue;
        int col = node_c * m2 + (c % m2);
        ab[(kl + ku + row - col) + col * ldab] += s->jac[r + c * m4];
      }
    }
  }
  for (j = 0; j < nt; j++)
    for (r = 0; r < m; r++) R[j * m2 + r] += s->fixed[j * m + r];
  for (j = 0; j < n; j++) {
    double a = fabs(R[j]);
    if (!(a <= worst)) worst = isfinite(a) ? a : INFINITY;
    if (!isfinite(worst)) break;
  }
  return worst;
}

/* Newton with backtracking on one slab (as SpaceStepping.solve).  Q, V: (nt + 1) x m, the line t_0
   first and kept; returns 0 converged, 1 not within max_it, 2 a step not finite, 3 no decrease, and
   the iterations and final residual in out[0], out[1] */
CASADI_SYMBOL_EXPORT int slab_newton(int nt, int m, const double* par, double* Q, double* V, const double* up,
                                     const double* fixed, double limit, int max_it, double* lower,
                                     double* work, int* ipiv, casadi_int* iw, double* out) {
  slab_t s;
  int n = 2 * nt * m, kl = 4 * m - 1, ldab = 3 * kl + 1, it = 0, k, j, r, status = 0;
  double *R = work, *ab = R + n, *dy = ab + ldab * n, *y = dy + n, *R_try = y + n;
  s.nt = nt; s.m = m; s.par = par; s.up = up; s.fixed = fixed; s.Q = Q; s.V = V; s.lower = lower;
  s.rows = R_try + n; s.jac = s.rows + 4 * m; s.elower = s.jac + 16 * m * m;
  s.lo = s.elower + 2 * m; s.hi = s.lo + 2 * m; s.iw = iw; s.w = s.hi + 2 * m;
  double rn = slab_eval(&s, R, ab, 1);
  while (rn > limit) {
    if (it >= max_it) { status = 1; break; }
    it++;
    for (j = 0; j < nt; j++)
      for (r = 0; r < m; r++) { y[j * 2 * m + r] = Q[(j + 1) * m + r]; y[j * 2 * m + m + r] = V[(j + 1) * m + r]; }
    memcpy(dy, R, sizeof(double) * n);
    if (band_lu(ab, n, kl, kl, ipiv)) { status = 2; break; }
    band_solve(ab, n, kl, kl, ipiv, dy);
    for (j = 0; j < n; j++) if (!isfinite(dy[j])) { status = 2; break; }
    if (status) break;
    double step = 1.0, r_old = rn, r_new = INFINITY;
    for (k = 0; k < 9; k++) {
      for (j = 0; j < nt; j++)
        for (r = 0; r < m; r++) {
          Q[(j + 1) * m + r] = y[j * 2 * m + r] - step * dy[j * 2 * m + r];
          V[(j + 1) * m + r] = y[j * 2 * m + m + r] - step * dy[j * 2 * m + m + r];
        }
      r_new = slab_eval(&s, R_try, NULL, 0);
      if (isfinite(r_new) && (r_new < r_old || r_new <= limit)) break;
      step *= 0.5;
    }
    if (k == 9) { status = 3; rn = r_old; break; }
    rn = r_new;
    if (rn > limit) rn = slab_eval(&s, R, ab, 1);
  }
  out[0] = it; out[1] = rn;
  return status;
}
"""
)


def compiled_slab(kernel):
    """The :class:`CompiledSlab` of a slab kernel, one per kernel.

    Parameters
    ----------
    kernel : flexible.spacetime.slab_kernel.SlabKernel

    Returns
    -------
    CompiledSlab
    """
    if getattr(kernel, "_compiled", None) is None:
        kernel._compiled = CompiledSlab(kernel)
    return kernel._compiled


def workspace(kernel, nt):
    """Sizes of the work arrays of the compiled loop for a kernel and ``nt`` time elements.

    Parameters
    ----------
    kernel : flexible.spacetime.slab_kernel.SlabKernel
    nt : int
        Time elements of the slab.

    Returns
    -------
    doubles, ints : int
        Lengths of the real and of the integer work array.
    """
    m = kernel.m
    n = 2 * nt * m
    kl = 4 * m - 1
    f = [kernel.tangent.function, kernel.residual.function]
    sz_w = max(g.sz_w() for g in f)
    sz_iw = max(g.sz_iw() for g in f)
    doubles = 4 * n + (3 * kl + 1) * n + 4 * m + 16 * m * m + 2 * m + 4 * m + sz_w
    return doubles, sz_iw


class CompiledSlab:
    """The compiled Newton iteration of a slab kernel's slabs, once its library exists.

    Parameters
    ----------
    kernel : flexible.spacetime.slab_kernel.SlabKernel
    """

    def __init__(self, kernel):
        self.kernel = kernel
        functions = [kernel.tangent.function, kernel.residual.function]
        self._function = None
        self._build = None
        self._work = {}
        if all(f.sz_arg() <= 16 and f.sz_res() <= 16 for f in functions):  # the loop's pointer arrays
            self._build = NativeBuild(functions, _NEWTON, "slab_newton")

    def __getstate__(self):
        """The picklable state: without the loaded library's function (the receiver loads it from the cache)."""
        state = self.__dict__.copy()
        state["_function"] = None
        state["_work"] = {}
        return state

    @property
    def ready(self):
        """True once the library is loaded (it is looked for at every call until then)."""
        if self._function is None and self._build is not None:
            lib = self._build.load_library()
            if lib is not None:
                fn = lib.slab_newton
                # raw addresses (c_void_p) for the arrays: a slab is solved in well under a
                # millisecond, and building typed pointers for every argument costs a noticeable part
                v, i = ctypes.c_void_p, ctypes.c_int
                fn.argtypes = [i, i, v, v, v, v, v, ctypes.c_double, i, v, v, v, v, v]
                fn.restype = ctypes.c_int
                self._function = fn
        return self._function is not None

    def _buffers(self, nt):
        """The work arrays of ``nt`` time elements, made once per size and thread (a stepping reuses them
        in every slab; ropes planned in threads at once must not share them)."""
        key = (nt, threading.get_ident())
        cached = self._work.get(key)
        if cached is None:
            m = self.kernel.m
            doubles, ints = workspace(self.kernel, nt)
            arrays = (
                np.empty(doubles),
                np.empty(2 * nt * m, dtype=np.intc),
                np.empty(max(ints, 1), dtype=np.longlong),
                np.empty(2),
            )
            cached = self._work[key] = (arrays, tuple(a.ctypes.data for a in arrays))
        return cached

    def solve(self, Q, V, up, fixed, par, limit, max_iterations):
        """Newton on one slab, with the Python loop's stopping rule and backtracking.

        Parameters
        ----------
        Q, V : ndarray, shape (n_t + 1, m)
            The line's positions and velocities, C order: the start, overwritten with the solution (the
            first row, the known initial line, is kept).
        up : ndarray, shape (n_t + 1, m)
            Positions of the line above.
        fixed : ndarray, shape (n_t, m)
            The momentum terms that do not depend on the line
            (:meth:`~flexible.spacetime.recursive.SpaceStepping._fixed_terms`).
        par : ndarray, shape (3,)
            ``h_s``, ``h_t`` and the space mass coefficient between the lines.
        limit : float
            Residual (max norm) at which the slab has converged.
        max_iterations : int
            Newton steps before giving up.

        Returns
        -------
        status : int
            0 converged, 1 not within ``max_iterations``, 2 a step not finite, 3 no decrease.
        iterations : int
        residual : float
        lower : ndarray, shape (n_t, m)
            The element row's force on the line at its solution.
        """
        nt, m = len(Q) - 1, self.kernel.m
        for a in (Q, V):
            if not (a.flags.c_contiguous and a.dtype == np.float64):
                raise ValueError("Q and V are overwritten in place: they must be C-contiguous float arrays")
        (work, ipiv, iw, out), addresses = self._buffers(nt)
        lower = np.empty((nt, m))
        up = np.ascontiguousarray(up, float)
        fixed = np.ascontiguousarray(fixed, float)
        par = np.ascontiguousarray(par, float)
        status = self._function(
            nt,
            m,
            par.ctypes.data,
            Q.ctypes.data,
            V.ctypes.data,
            up.ctypes.data,
            fixed.ctypes.data,
            float(limit),
            int(max_iterations),
            lower.ctypes.data,
            *addresses,
        )
        return status, int(out[0]), float(out[1]), lower
