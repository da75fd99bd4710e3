"""Finite elements: reference shapes, Gauss rules, linear-element stencils and structured meshes.

Every space-time element of the package is a product of linear elements in
time with a spatial element: a ``Line2`` gives the bilinear rectangles of
the 1-D continua, a ``Quad4`` the trilinear hexahedra of the membrane
(thesis Ex. 4.31).  Each element class only knows its reference shape
functions and a Gauss rule on the unit cell ``[0, 1]^dim``.

The stencils of the two-node element live here too: its mass, difference
and load integrals, the tridiagonal operators they assemble into on a
uniform line (the ``C_t``, ``M_t`` and ``M_s`` of the thesis (4.82), written
as node stencils), and their application to nodal values.  On a uniform
line every row of such an operator is one of three: the first node, an
interior node, the last node.  Operators in time keep the test nodes
``t_1 .. t_n`` only (``first_row=1``): ``t_0`` carries data, not an
equation.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


def gauss_01(n):
    """Gauss-Legendre points and weights on [0, 1].

    Parameters
    ----------
    n : int
        Number of points (exact for polynomials of degree ``2 n - 1``).

    Returns
    -------
    x, w : ndarray, shape (n,)
        Fresh arrays: a caller may change them.
    """
    x, w = _gauss_01(n)
    return x.copy(), w.copy()


@functools.cache
def _gauss_01(n):
    # numpy's leggauss solves an eigenproblem each time, and a semi-discrete force asks for it on every
    # call of an ODE right-hand side
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1), 0.5 * w


class Line2:
    """Two-node line element on ``[0, 1]``."""

    dim, n_nodes = 1, 2

    @staticmethod
    def shape(xi):
        """Shape functions and their reference gradients.

        Parameters
        ----------
        xi : ndarray, shape (P, 1)
            Points of ``[0, 1]``.

        Returns
        -------
        N : ndarray, shape (P, 2)
        dN : ndarray, shape (P, 2, 1)
        """
        x = xi[:, 0]
        N = np.stack([1 - x, x], axis=1)
        dN = np.broadcast_to(np.array([[-1.0], [1.0]]), (len(x), 2, 1)).copy()
        return N, dN

    @staticmethod
    def gauss(n):
        """Gauss rule of ``n`` points on ``[0, 1]``.

        Parameters
        ----------
        n : int
            Points.

        Returns
        -------
        xi : ndarray, shape (n, 1)
        w : ndarray, shape (n,)
        """
        x, w = gauss_01(n)
        return x[:, None], w


class Quad4:
    """Four-node bilinear quadrilateral on ``[0, 1]^2``; nodes counter-clockwise from the origin."""

    dim, n_nodes = 2, 4
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])

    @staticmethod
    def shape(xi):
        """Shape functions and their reference gradients.

        Parameters
        ----------
        xi : ndarray, shape (P, 2)
            Points of ``[0, 1]^2``.

        Returns
        -------
        N : ndarray, shape (P, 4)
        dN : ndarray, shape (P, 4, 2)
        """
        a, b = xi[:, 0], xi[:, 1]
        N = np.stack([(1 - a) * (1 - b), a * (1 - b), a * b, (1 - a) * b], axis=1)
        dN = np.stack(
            [
                np.stack([-(1 - b), -(1 - a)], axis=1),
                np.stack([1 - b, -a], axis=1),
                np.stack([b, a], axis=1),
                np.stack([-b, 1 - a], axis=1),
            ],
            axis=1,
        )
        return N, dN

    @staticmethod
    def gauss(n):
        """Tensor Gauss rule of ``n x n`` points on ``[0, 1]^2``.

        Parameters
        ----------
        n : int
            Points per direction.

        Returns
        -------
        xi : ndarray, shape (n^2, 2)
        w : ndarray, shape (n^2,)
        """
        x, w = gauss_01(n)
        X, Y = np.meshgrid(x, x, indexing="ij")
        return np.stack([X.ravel(), Y.ravel()], axis=1), np.outer(w, w).ravel()


# -- the two-node element on [0, h] ----------------------------------------------
# Integer patterns times one factor: an operator is applied as h / 6 (y_0 + 4 y_1 + y_2),
# so the factor is rounded once and the integer weights are exact.
_MASS = np.array([[2.0, 1.0], [1.0, 2.0]])  # int N_a N_b ds = h / 6 * _MASS
_DIFFERENCE = np.array([[-1.0, 1.0], [-1.0, 1.0]])  # int N_a N_b' ds = 1 / 2 * _DIFFERENCE


def element_mass(h, density=1.0):
    """Consistent mass ``int rho N_a N_b ds`` of a two-node element.

    Parameters
    ----------
    h : float
        Element length.
    density : float
        Constant density ``rho`` (mass per unit length).

    Returns
    -------
    ndarray, shape (2, 2)
        ``rho h / 6 [[2, 1], [1, 2]]``.
    """
    return density * h / 6 * _MASS


def element_difference():
    """``int N_a N_b' ds`` of a two-node element, ``[[-1, 1], [-1, 1]] / 2`` whatever its length.

    Returns
    -------
    ndarray, shape (2, 2)
    """
    return 0.5 * _DIFFERENCE


def element_weights(h):
    """Nodal load weights ``int N_a ds`` of a two-node element of length ``h``.

    Parameters
    ----------
    h : float
        Element length.

    Returns
    -------
    ndarray, shape (2,)
        ``(h / 2, h / 2)``.
    """
    return np.full(2, h / 2)


# -- assembled on a uniform line of n elements (nodes 0..n) -------------------------
def line_bands(element, n):
    """Rows of the matrix assembled from one element matrix on ``n`` equal elements.

    Parameters
    ----------
    element : ndarray, shape (2, 2)
        Element matrix, e.g. :func:`element_mass`.
    n : int
        Elements of the line.

    Returns
    -------
    ndarray, shape (n + 1, 3)
        Row ``i`` holds the coefficients of nodes ``i - 1``, ``i``, ``i + 1``
        (zero where a node lies outside the line).
    """
    bands = np.zeros((n + 1, 3))
    bands[1:, 0] = element[1, 0]
    bands[:-1, 1] += element[0, 0]
    bands[1:, 1] += element[1, 1]
    bands[:-1, 2] = element[0, 1]
    return bands


def mass_bands(h, n, density=1.0):
    """Node stencils of the consistent mass of a uniform line: ``rho h / 6 (1, 4, 1)``, ends ``(2, 1)``, ``(1, 2)``.

    Parameters
    ----------
    h : float
        Element length.
    n : int
        Elements of the line.
    density : float, optional
        Constant density ``rho`` (mass per unit length).

    Returns
    -------
    ndarray, shape (n + 1, 3)
        In the layout of :func:`line_bands`.
    """
    return line_bands(element_mass(h, density), n)


def difference_bands(n):
    """Node stencils of ``int N_i N_l' ds`` on a uniform line: ``(-1, 0, 1) / 2``, ends ``(-1, 1) / 2``.

    They do not depend on the element length.

    Parameters
    ----------
    n : int
        Elements of the line.

    Returns
    -------
    ndarray, shape (n + 1, 3)
        In the layout of :func:`line_bands`.
    """
    return line_bands(element_difference(), n)


def line_weights(h, n):
    """Nodal load weights ``int N_i ds`` of a uniform line: ``h`` inside, ``h / 2`` at both ends.

    Parameters
    ----------
    h : float
        Element length.
    n : int
        Elements of the line.

    Returns
    -------
    ndarray, shape (n + 1,)
    """
    return assemble_line(np.broadcast_to(element_weights(h), (n, 2)))


def assemble_line(per_element, first_row=0):
    """Sum element vectors onto the nodes of a line.

    Parameters
    ----------
    per_element : ndarray, shape (n, 2, ...)
        Contribution of element ``e`` to its nodes ``e`` and ``e + 1``.
    first_row : {0, 1}
        Keep the nodes from this one on.

    Returns
    -------
    ndarray, shape (n + 1 - first_row, ...)
    """
    per_element = np.asarray(per_element, float)
    out = np.zeros((len(per_element) + 1,) + per_element.shape[2:])
    out[:-1] += per_element[:, 0]
    out[1:] += per_element[:, 1]
    return out[first_row:]


def band_matrix(bands, first_row=0):
    """The matrix of node stencils as CSR: rows ``first_row .. n``, columns ``0 .. n``.

    Every entry of the band inside the line is stored, zero or not, so the
    sparsity pattern depends on the size only.

    Parameters
    ----------
    bands : ndarray, shape (n + 1, 3)
        From :func:`line_bands`.
    first_row : {0, 1}

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n + 1 - first_row, n + 1)
    """
    import scipy.sparse as sp  # the simultaneous solvers' matrices; the space stepping works on bands

    n = len(bands) - 1
    node = np.arange(first_row, n + 1)
    rows, cols, vals = [], [], []
    for k, offset in enumerate((-1, 0, 1)):
        inside = (node + offset >= 0) & (node + offset <= n)
        rows.append(node[inside] - first_row)
        cols.append(node[inside] + offset)
        vals.append(bands[first_row:, k][inside])
    return sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n + 1 - first_row, n + 1)
    ).tocsr()


def lapack_bands(bands):
    """Storage ``ab`` of :func:`scipy.linalg.solve_banded` ``((1, 1), ab, b)`` for the square matrix of these rows.

    Row ``r`` of ``bands`` is the ``r``-th row of the square matrix; its
    coefficient of the node before the first (the column of ``t_0`` when the
    rows are ``t_1 .. t_n``) is left out.

    Parameters
    ----------
    bands : ndarray, shape (k, 3)
        Node stencils in the layout of :func:`line_bands`, one row per row of the square matrix.

    Returns
    -------
    ndarray, shape (3, len(bands))
    """
    ab = np.zeros((3, len(bands)))
    ab[0, 1:] = bands[:-1, 2]
    ab[1] = bands[:, 1]
    ab[2, :-1] = bands[1:, 0]
    return ab


def _stencil_sum(terms):
    """``sum c y`` over ``(c, y)`` in order, without the zero coefficients and without multiplying by one."""
    total = None
    for c, y in terms:
        if c == 0:
            continue
        term = y if c == 1 else (-y if c == -1 else c * y)
        total = term if total is None else total + term
    return total


def _apply_pattern(pattern, factor, y, axis, first_row):
    """``factor * (A y)`` along ``axis``, ``A`` assembled from the 2 x 2 ``pattern`` on a uniform line."""
    y = np.asarray(y, float)
    # slices along the axis by index tuples: the solvers call this thousands of times on small arrays,
    # where moving the axis costs more than the arithmetic
    pre = (slice(None),) * (axis % y.ndim)

    def along(index):
        return pre + (index,)

    n = y.shape[axis]
    shape = list(y.shape)
    shape[axis] -= first_row
    out = np.empty(shape)
    (p00, p01), (p10, p11) = pattern
    if first_row == 0:
        out[along(0)] = factor * _stencil_sum(((p00, y[along(0)]), (p01, y[along(1)])))
    if n > 2:
        inner = ((p10, y[along(slice(0, -2))]), (p00 + p11, y[along(slice(1, -1))]), (p01, y[along(slice(2, None))]))
        out[along(slice(1 - first_row, -1))] = factor * _stencil_sum(inner)
    out[along(-1)] = factor * _stencil_sum(((p10, y[along(n - 2)]), (p11, y[along(n - 1)])))
    return out


def apply_mass(y, h, axis=0, first_row=0):
    """Consistent mass of a uniform line applied to nodal values: ``sum_l int N_i N_l ds  y_l``.

    Parameters
    ----------
    y : ndarray
        Nodal values, the nodes ``0 .. n`` along ``axis``.
    h : float
        Element length.
    axis : int
    first_row : {0, 1}
        First test node ``i`` (1 for the operators in time).

    Returns
    -------
    ndarray
        Shaped like ``y`` with ``n + 1 - first_row`` entries along ``axis``.
    """
    return _apply_pattern(_MASS, h / 6, y, axis, first_row)


def apply_difference(y, axis=0, first_row=0):
    """``sum_l int N_i N_l' ds  y_l`` of a uniform line (any element length).

    Parameters
    ----------
    y : ndarray
        Nodal values, the nodes ``0 .. n`` along ``axis``.
    axis : int, optional
        The axis of the nodes.
    first_row : {0, 1}, optional
        First test node ``i`` (1 for the operators in time).

    Returns
    -------
    ndarray
        Shaped like ``y`` with ``n + 1 - first_row`` entries along ``axis``.
    """
    return _apply_pattern(_DIFFERENCE, 0.5, y, axis, first_row)


@dataclass
class SpaceMesh:
    """Nodes and elements of a spatial mesh.

    Attributes
    ----------
    nodes : ndarray (n_nodes, dim)
        Reference coordinates.
    elements : ndarray (n_elements, element.n_nodes)
        Node numbers of each element.
    element : type
        ``Line2`` or ``Quad4``.
    boundaries : dict
        Name -> ordered node numbers along that boundary (a single node for a
        1-D end point).
    shape : tuple
        Elements per direction of a structured mesh.
    """

    nodes: np.ndarray
    elements: np.ndarray
    element: type
    boundaries: dict
    shape: tuple

    @property
    def n_nodes(self):
        """Number of nodes."""
        return len(self.nodes)

    def boundary_mass(self, name):
        """Consistent mass ``int N_a N_b dA`` of a boundary (a line for a 2-D mesh, a point for 1-D).

        Parameters
        ----------
        name : str
            A key of :attr:`boundaries`.

        Returns
        -------
        ndarray, shape (k, k)
            For the ``k`` nodes of the boundary (``[[1]]`` for a point).
        """
        idx = self.boundaries[name]
        if self.element.dim == 1:
            return np.ones((1, 1))
        xy = self.nodes[idx]
        h = np.linalg.norm(np.diff(xy, axis=0), axis=1)
        M = np.zeros((len(idx), len(idx)))
        for e, he in enumerate(h):
            M[e : e + 2, e : e + 2] += element_mass(he)
        return M

    def boundary_coordinates(self, name):
        """Reference coordinates of a boundary's nodes.

        Parameters
        ----------
        name : str
            A key of :attr:`boundaries`.

        Returns
        -------
        ndarray, shape (k, dim)
        """
        return self.nodes[self.boundaries[name]]


def interval_mesh(length, n):
    """``n`` elements on ``[0, length]``; boundaries ``start`` (s = 0) and ``end`` (s = L).

    Parameters
    ----------
    length : float
        Length ``L`` [m].
    n : int
        Elements.

    Returns
    -------
    SpaceMesh
        Of :class:`Line2` elements.
    """
    s = np.linspace(0.0, length, n + 1)
    elements = np.stack([np.arange(n), np.arange(1, n + 1)], axis=1)
    return SpaceMesh(s[:, None], elements, Line2, {"start": np.array([0]), "end": np.array([n])}, (n,))


def rectangle_mesh(origin, size, n1, n2):
    """``n1 x n2`` quadrilaterals on ``origin + [0, size_1] x [0, size_2]``.

    Node ``(i, j)`` (``i`` along ``s_1``, ``j`` along ``s_2``) is number
    ``i * (n2 + 1) + j``.  Boundaries, each ordered by increasing coordinate:
    ``left`` (``s_1`` smallest), ``right``, ``bottom`` (``s_2`` smallest), ``top``.

    Parameters
    ----------
    origin : array_like, shape (2,)
        Lower left corner [m].
    size : array_like, shape (2,)
        Side lengths [m].
    n1, n2 : int
        Elements along ``s_1`` and ``s_2``.

    Returns
    -------
    SpaceMesh
        Of :class:`Quad4` elements.
    """
    o, a = np.asarray(origin, float), np.asarray(size, float)
    s1 = o[0] + np.linspace(0.0, a[0], n1 + 1)
    s2 = o[1] + np.linspace(0.0, a[1], n2 + 1)
    S1, S2 = np.meshgrid(s1, s2, indexing="ij")
    nodes = np.stack([S1.ravel(), S2.ravel()], axis=1)
    num = np.arange((n1 + 1) * (n2 + 1)).reshape(n1 + 1, n2 + 1)
    elements = np.stack([num[:-1, :-1], num[1:, :-1], num[1:, 1:], num[:-1, 1:]], axis=-1).reshape(-1, 4)
    boundaries = {"left": num[0], "right": num[-1], "bottom": num[:, 0], "top": num[:, -1]}
    return SpaceMesh(nodes, elements, Quad4, boundaries, (n1, n2))
