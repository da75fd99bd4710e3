"""Spatial finite elements and structured meshes for the product space-time assembly.

A space-time element of :mod:`flexible.spacetime.product` is a spatial
element times a linear element in time: a ``Line2`` gives the bilinear
rectangles of the 1-D continua, a ``Quad4`` the trilinear hexahedra of the
membrane (thesis Ex. 4.31).  Each element class only knows its reference
shape functions and a Gauss rule on the unit cell ``[0, 1]^dim``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexible.spacetime.mesh import gauss_01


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
        dN = np.stack([np.stack([-(1 - b), -(1 - a)], axis=1), np.stack([1 - b, -a], axis=1),
                       np.stack([b, a], axis=1), np.stack([-b, 1 - a], axis=1)], axis=1)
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
            M[e:e + 2, e:e + 2] += he / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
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
