"""Linear solvers for the Newton steps of the space-time system.

:class:`BlockForwardSubstitution` (``solver.linear_solver = "march"``) is
linear: it solves one Newton step of the simultaneous iteration.  The
Jacobian is block lower triangular when unknowns and equations are ordered
from the servo end to the actuated end (see :mod:`flexible.spacetime.assembly`),
so forward substitution solves one space line after the other, each a
small sparse system that couples neighbouring time nodes only.  It is the
linear counterpart of the nonlinear space stepping of
:class:`flexible.spacetime.recursive.SpaceStepping` (Tab. 4.1, Rem. 4.20)
and costs O(n_s n_t); a generic sparse LU of the whole matrix fills badly
instead.

:class:`DirectSolver` (``solver.linear_solver = "direct"``) factorises the
whole matrix with SuperLU; it checks the forward substitution independently
and solves the systems without that structure (partial servo constraints).
:class:`ChordSolver` keeps one such factorisation across Newton steps (the
membrane).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg.lapack import dgbsv

from flexible.spacetime.newton import SingularBlockError


class BlockForwardSubstitution:
    """Block forward substitution for a block lower-triangular sparse matrix (a linear solver).

    Each diagonal block is reordered once by reverse Cuthill-McKee, which
    turns it into a narrow band (its rows couple neighbouring time nodes
    only), and solved by banded LU with partial pivoting (LAPACK ``gbsv``).
    The index maps depend on the sparsity pattern only, so they are built at
    the first factorisation and reused for every later Newton step.

    Parameters
    ----------
    ranges : list of (int, int)
        Row/column ranges of the diagonal blocks, in order.
    """

    name = "march"

    def __init__(self, ranges):
        self.ranges = ranges
        self._pattern = None

    def _prepare(self, J):
        from scipy.sparse.csgraph import reverse_cuthill_mckee  # only this solver orders blocks: load it here

        indptr, indices = J.indptr, J.indices
        self._blocks = []
        orderings = {}  # interior blocks share one pattern: order it once
        for r0, r1 in self.ranges:
            n = r1 - r0
            seg = np.arange(indptr[r0], indptr[r1])
            local_rows = np.repeat(np.arange(n), np.diff(indptr[r0 : r1 + 1]))
            cols = indices[seg]
            on = cols >= r0
            lr, lc = local_rows[on], cols[on] - r0
            key = (n, len(lr), hash(lr.tobytes()), hash(lc.tobytes()))
            if key not in orderings:
                A = sp.csr_matrix((np.ones(len(lr)), (lr, lc)), shape=(n, n))
                perm = reverse_cuthill_mckee((A + A.T).tocsr(), symmetric_mode=True)
                inv = np.empty(n, dtype=np.int64)
                inv[perm] = np.arange(n)
                pr, pc = inv[lr], inv[lc]
                kl, ku = int(max(0, (pr - pc).max())), int(max(0, (pc - pr).max()))
                orderings[key] = (perm, kl, ku, (ku + pr - pc) * n + pc)
            perm, kl, ku, band_index = orderings[key]
            off = ~on
            self._blocks.append(
                dict(
                    r0=r0,
                    r1=r1,
                    n=n,
                    perm=perm,
                    kl=kl,
                    ku=ku,
                    diag_pos=seg[on],
                    band_index=band_index,
                    off_pos=seg[off],
                    off_rows=local_rows[off],
                    off_cols=cols[off],
                )
            )
        self._pattern = (J.shape, J.nnz, indices.ctypes.data)

    def factor(self, J):
        """Take the values of ``J`` (CSR; the pattern is cached).

        Parameters
        ----------
        J : scipy.sparse matrix, shape (n, n)
            Block lower triangular in :attr:`ranges`.

        Returns
        -------
        BlockForwardSubstitution
            This solver.
        """
        J = sp.csr_matrix(J)
        if self._pattern != (J.shape, J.nnz, J.indices.ctypes.data):
            self._prepare(J)
        self._data = J.data
        return self

    def renumber(self, positions):
        """Read the values of later steps from another array, in which entry ``e`` of the factored ``J`` is ``positions[e]``.

        A caller that permutes its own matrix into the block order gives its values directly to
        :meth:`take_values` then, with no permuted copy.

        Parameters
        ----------
        positions : ndarray of int (nnz,)
            For every stored entry of the last factored ``J``, its place in the other array.

        Returns
        -------
        BlockForwardSubstitution
            This solver.
        """
        for blk in self._blocks:
            blk["diag_pos"], blk["off_pos"] = positions[blk["diag_pos"]], positions[blk["off_pos"]]
        self._pattern = None  # a later factor() of a matrix prepares its pattern anew
        self._data = None
        return self

    def take_values(self, data):
        """The values for the next solves, in the numbering given to :meth:`renumber`.

        Parameters
        ----------
        data : ndarray
            The values.

        Returns
        -------
        BlockForwardSubstitution
            This solver.
        """
        self._data = data
        return self

    def solve(self, rhs):
        """Solve ``J x = rhs`` by block forward substitution with the last factored ``J``.

        Parameters
        ----------
        rhs : ndarray, shape (n,)
            Right-hand side.

        Returns
        -------
        ndarray, shape (n,)

        Raises
        ------
        SingularBlockError
            A diagonal block is singular.
        """
        x = np.empty_like(rhs)
        data = self._data
        for k, blk in enumerate(self._blocks):
            r0, r1, n = blk["r0"], blk["r1"], blk["n"]
            b = rhs[r0:r1].copy()
            if len(blk["off_pos"]):
                # coupling to the lines already solved
                b -= np.bincount(blk["off_rows"], data[blk["off_pos"]] * x[blk["off_cols"]], minlength=n)
            kl, ku = blk["kl"], blk["ku"]
            # LAPACK gbsv storage: kl extra rows on top receive the fill of partial pivoting
            ab = np.zeros((2 * kl + ku + 1) * n)
            ab[blk["band_index"] + kl * n] = data[blk["diag_pos"]]
            _, _, y, info = dgbsv(kl, ku, ab.reshape(2 * kl + ku + 1, n), b[blk["perm"]], overwrite_ab=1, overwrite_b=1)
            if info != 0:
                raise SingularBlockError(f"block {k} of the space march is singular (LAPACK gbsv info {info})")
            x[r0 + blk["perm"]] = y
        return x


class DirectSolver:
    """Sparse LU (SuperLU, COLAMD ordering) of the whole Jacobian."""

    name = "direct"

    def factor(self, J):
        """Factorise ``J``.

        Parameters
        ----------
        J : scipy.sparse matrix, shape (n, n)
            The Jacobian.

        Returns
        -------
        DirectSolver
            This solver.
        """
        self._lu = spla.splu(sp.csc_matrix(J))
        return self

    def solve(self, rhs):
        """Solve ``J x = rhs`` with the factors of the last :meth:`factor`.

        Parameters
        ----------
        rhs : ndarray, shape (n,)
            Right-hand side.

        Returns
        -------
        ndarray, shape (n,)
        """
        return self._lu.solve(rhs)

    @property
    def factor_nnz(self):
        """Nonzeros of the factors ``L`` and ``U``."""
        return self._lu.L.nnz + self._lu.U.nnz


class ChordSolver(DirectSolver):
    """Sparse LU kept across Newton steps (the chord method), refactored only when convergence slows.

    For a mildly nonlinear problem (the membrane's strains stay below 1 %)
    the first tangent serves the later steps: each one then costs a
    back-substitution instead of a factorisation.  The solver sees the
    residuals it is asked to reduce; when one has not fallen below
    ``slow`` times the previous, the next call factors the current tangent.

    Parameters
    ----------
    slow : float, optional
        Largest ratio of successive residuals (largest entries) at which the kept factors
        are still used.

    Attributes
    ----------
    factorisations : int
        Factorisations so far.
    """

    name = "chord"

    def __init__(self, slow=0.5):
        self.slow = slow
        self._lu, self._last, self.factorisations = None, None, 0

    def factor(self, J):
        """Remember the tangent: a matrix, or a callable that builds it (only called if it is factored).

        Parameters
        ----------
        J : scipy.sparse matrix or callable
            The tangent, or ``J() -> matrix``.

        Returns
        -------
        ChordSolver
            This solver.
        """
        self._J = J
        return self

    def solve(self, rhs):
        """Solve with the kept factors, after factoring the remembered tangent if convergence slowed.

        Parameters
        ----------
        rhs : ndarray, shape (n,)
            Right-hand side (the residual; its size decides whether to refactor).

        Returns
        -------
        ndarray, shape (n,)
        """
        norm = float(np.max(np.abs(rhs)))
        if self._lu is None or (self._last is not None and norm > self.slow * self._last):
            J = self._J() if callable(self._J) else self._J
            self._lu = spla.splu(sp.csc_matrix(J))
            self.factorisations += 1
        self._last = norm
        return self._lu.solve(rhs)
