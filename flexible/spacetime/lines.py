"""Line ordering of the product system: the space march of :mod:`flexible.spacetime.assembly` on a 2-D mesh.

The unknowns of :class:`flexible.spacetime.product.ProductSystem` are grouped by lines of nodes, counted
from the prescribed boundary (line 0) to the actuated one (line ``n``), each line holding its nodes at
every time node after the first.  A line is found from the previous ones as the nodes that share an
element with the last line found, so that an element touches two neighbouring lines only.  Blocks:

* block 0: unknowns ``(Q, V)`` of line 0; equations the servo constraint and the kinematics of line 0;
* block ``k = 1 .. n``: unknowns ``(Q, V)`` of line ``k``; equations the momentum balance of line
  ``k - 1`` and the kinematics of line ``k``;
* block ``n + 1``: the traction; equations the momentum balance of line ``n`` (the actuated boundary).

The momentum balance of a node involves the nodes of its elements only, so that of line ``k - 1`` involves
lines ``k - 2 .. k``: in this ordering the Jacobian is block lower triangular, and block forward
substitution (:class:`flexible.spacetime.march.BlockForwardSubstitution`) solves it line after line.  The
blocks are square only when the traction has as many modes as the actuated boundary has nodes (the servo
constraint is tested with the same modes): with fewer, the prescribed line has more unknowns than
equations, the system couples both boundaries and has no such ordering.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from flexible.spacetime.march import BlockForwardSubstitution


@dataclass(frozen=True)
class LineOrdering:
    """Permutation of the product system's unknowns and equations by lines, and its diagonal blocks.

    Attributes
    ----------
    rows, cols : ndarray of int (size,)
        Equation and unknown numbers of the system in the line order: the permuted Jacobian is
        ``J[rows][:, cols]``.
    ranges : list of (int, int)
        Ranges of the diagonal blocks in the permuted numbering (the same for rows and columns).
    lines : list of ndarray of int
        Node numbers of each line, from the prescribed boundary to the actuated one.
    """

    rows: np.ndarray
    cols: np.ndarray
    ranges: list
    lines: list

    def permute(self, J):
        """The Jacobian in the line order.

        Parameters
        ----------
        J : scipy.sparse matrix (size, size)
            A Jacobian of the system, in its own numbering.

        Returns
        -------
        scipy.sparse.csr_matrix
            ``J[rows][:, cols]``.
        """
        return sp.csr_matrix(J)[self.rows][:, self.cols]

    def block_of(self):
        """The diagonal block of every row (and column) of the permuted numbering.

        Returns
        -------
        ndarray of int (size,)
        """
        block = np.empty(len(self.rows), dtype=np.int64)
        for b, (r0, r1) in enumerate(self.ranges):
            block[r0:r1] = b
        return block

    def entries_above_blocks(self, J):
        """Nonzero entries of the permuted ``J`` right of its diagonal blocks (none for a block lower-triangular one).

        Parameters
        ----------
        J : scipy.sparse matrix (size, size)
            A Jacobian of the system, in its own numbering.

        Returns
        -------
        int
            The number of nonzero entries whose column lies in a later block than their row.
        """
        P = self.permute(J).tocoo()
        block = self.block_of()
        return int(np.count_nonzero((block[P.col] > block[P.row]) & (P.data != 0)))


def _lines(space, prescribed, actuated):
    """Node lines from the prescribed boundary to the actuated one, or a ValueError saying why there are none."""
    el = np.asarray(space.elements)
    n_n = space.n_nodes
    adjacency = sp.coo_matrix(
        (
            np.ones(el.shape[0] * el.shape[1] ** 2),
            (np.repeat(el, el.shape[1], axis=1).ravel(), np.tile(el, el.shape[1]).ravel()),
        ),
        shape=(n_n, n_n),
    ).tocsr()
    first = np.asarray(prescribed)
    width = len(first)
    seen = np.zeros(n_n, bool)
    seen[first] = True
    lines = [first]
    while seen.sum() < n_n:
        near = np.unique(adjacency[lines[-1]].indices)
        new = near[~seen[near]]
        if len(new) != width:
            raise ValueError(
                f"line {len(lines)} from the prescribed boundary has {len(new)} nodes, not {width}: the mesh is "
                "not made of lines of nodes parallel to the prescribed boundary"
            )
        seen[new] = True
        lines.append(new)
    # every element must touch two neighbouring lines only
    line_of = np.empty(n_n, dtype=np.int64)
    for k, line in enumerate(lines):
        line_of[line] = k
    spans = line_of[el].max(axis=1) - line_of[el].min(axis=1)
    if np.any(spans != 1):
        raise ValueError("an element does not lie between two neighbouring lines of nodes")
    if set(np.asarray(actuated).tolist()) != set(lines[-1].tolist()):
        raise ValueError(
            "the actuated boundary is not the line of nodes farthest from the prescribed one: the system "
            "cannot be marched from one to the other"
        )
    return lines


def line_ordering(system):
    """The line ordering of a product system, in which its Jacobian is block lower triangular.

    Parameters
    ----------
    system : flexible.spacetime.product.ProductSystem
        The system; its actuated and prescribed boundaries must be opposite sides of a mesh made of lines
        of nodes parallel to them (a structured ``Quad4`` mesh between them, or a ``Line2`` mesh).

    Returns
    -------
    LineOrdering

    Raises
    ------
    ValueError
        The mesh is not made of such lines, the actuated boundary is not the last of them, or the traction
        has fewer modes than the actuated boundary has nodes (or a singular basis), so that the blocks
        are not square and nonsingular.
    """
    n_b = len(system.act)
    if system.n_modes != n_b:
        raise ValueError(
            f"the traction has {system.n_modes} modes along the actuated boundary and that boundary {n_b} "
            "nodes: the space march needs one mode per node (a traction element per mesh element)"
        )
    if np.linalg.matrix_rank(system.basis) < n_b:
        raise ValueError("the traction basis is singular: the space march cannot determine the traction")
    lines = _lines(system.space, system.pre, system.act)
    n_t, m = system.n_t, system.m
    j = np.arange(1, n_t + 1)[:, None, None]
    c = np.arange(m)[None, None, :]

    def q(line):  # Q numbers of a line at every time node, time node after time node
        return system._q(j, np.asarray(line)[None, :, None], c).ravel()

    f = system._f(j, np.arange(system.n_modes)[None, :, None], c).ravel()
    nf = system.n_field
    cols = [np.concatenate([q(line), nf + q(line)]) for line in lines] + [f]
    rows = [np.concatenate([f, nf + q(lines[0])])]  # servo rows share the traction's numbers
    rows += [np.concatenate([q(lines[k - 1]), nf + q(lines[k])]) for k in range(1, len(lines))]
    rows += [q(lines[-1])]  # momentum rows share the positions' numbers
    sizes = [len(b) for b in cols]
    if sizes != [len(b) for b in rows]:  # by construction once the traction has one mode per node
        raise ValueError("the line blocks are not square")
    edges = np.concatenate([[0], np.cumsum(sizes)])
    ranges = [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    if len(np.unique(rows)) != system.size or len(np.unique(cols)) != system.size:
        raise ValueError("the lines do not cover every node once")
    return LineOrdering(rows=rows, cols=cols, ranges=ranges, lines=lines)


class LineMarch:
    """Newton's linear solver in the line order: block forward substitution from the prescribed boundary.

    Each Newton step permutes the Jacobian by :class:`LineOrdering`, and
    :class:`flexible.spacetime.march.BlockForwardSubstitution` solves one line after the other, each a
    banded system of its nodes at all time nodes.  The permuted pattern is fixed: the march reads the
    Jacobian's own values through index maps built at the first step.

    Parameters
    ----------
    ordering : LineOrdering
        The system's line ordering.

    Attributes
    ----------
    factorisations : int
        Jacobians solved so far (every Newton step factors its own).
    """

    name = "march"

    def __init__(self, ordering):
        self.ordering = ordering
        self.march = BlockForwardSubstitution(ordering.ranges)
        self.factorisations = 0
        self._key = None

    def factor(self, J):
        """Take a Jacobian (a matrix, or a callable that builds it) in the system's numbering.

        Parameters
        ----------
        J : scipy.sparse matrix or callable
            The tangent, or ``J() -> matrix``.

        Returns
        -------
        LineMarch
            This solver.

        Raises
        ------
        ValueError
            ``J`` has a nonzero entry above its diagonal line blocks.
        """
        self.march.take_values(None)  # the last step's values go before the next tangent is built
        J = sp.csr_matrix(J() if callable(J) else J)
        key = (J.shape, J.nnz, hash(J.indices.tobytes()), hash(J.indptr.tobytes()))
        if key != self._key:
            # the permuted pattern, once: row r of it is row rows[r] of J, its columns renumbered
            o = self.ordering
            n = J.shape[0]
            inverse = np.empty(n, dtype=np.int64)
            inverse[o.cols] = np.arange(n)
            counts = np.diff(J.indptr)[o.rows]
            indptr = np.concatenate([[0], np.cumsum(counts)])
            source = np.repeat(J.indptr[o.rows] - indptr[:-1], counts) + np.arange(J.nnz)
            columns = inverse[J.indices[source]]
            row_block = np.repeat(o.block_of(), counts)
            # a stored zero of the pattern may lie above the blocks (sparse Kronecker products keep
            # small dense blocks whole): it must stay zero, and the march leaves it out
            keep = o.block_of()[columns] <= row_block
            self._above = source[~keep]
            index = np.int32 if J.nnz < 2**31 else np.int64  # one index type: scipy then keeps the arrays
            kept = np.bincount(np.repeat(np.arange(n), counts)[keep], minlength=n)
            P = sp.csr_matrix(
                (
                    J.data[source[keep]],
                    columns[keep].astype(index),
                    np.concatenate([[0], np.cumsum(kept)]).astype(index),
                ),
                shape=J.shape,
            )
            # the march reads J's own values from now on: no permuted copy at each step
            self.march.factor(P).renumber(source[keep])
            self._key = key
        if np.any(J.data[self._above] != 0):
            raise ValueError("the Jacobian has nonzero entries above its diagonal line blocks")
        self.march.take_values(J.data)
        self.factorisations += 1
        return self

    def solve(self, rhs):
        """Solve with the last Jacobian.

        Parameters
        ----------
        rhs : ndarray (size,)
            Right-hand side, in the system's equation numbering.

        Returns
        -------
        ndarray (size,)
            The solution, in the system's unknown numbering.
        """
        y = self.march.solve(np.asarray(rhs, float)[self.ordering.rows])
        x = np.empty_like(y)
        x[self.ordering.cols] = y
        return x
