"""How a plan's forward check is run and judged: the :class:`VerifyOptions` of every verifier."""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class VerifyOptions:
    """Settings of a forward verification, independent of the scene file.

    Parameters
    ----------
    elements : int or None
        Elements (segments, point masses - 1) of the forward model; None: the verifier's default,
        twice the plan's mesh.
    steps : int or None
        Time steps of the forward simulation; None: the verifier's default (four per time element).
    spectral_radius : float
        Spectral radius of the generalised-alpha integrator; 1 is no numerical damping.
    tolerance : float or None
        Largest admissible tracking error relative to the distance the tracked point travels; None:
        the kind's default (:attr:`ffcontrol.kinds.base.Kind.tolerance`).
    """

    elements: int | None = None
    steps: int | None = None
    spectral_radius: float = 1.0
    tolerance: float | None = None

    @classmethod
    def from_scene(cls, scene, elements=None, steps=None):
        """The options of a scene's ``verify.*`` keys; ``elements`` and ``steps`` override them.

        Parameters
        ----------
        scene : ffcontrol.scene.Scene or None
            The scene a plan was made from; None gives the defaults.
        elements, steps : int, optional
            Replace ``verify.elements`` and ``verify.steps``.

        Returns
        -------
        VerifyOptions
        """
        scene = scene or {}
        return cls(
            elements=elements or scene.get("verify.elements"),
            steps=steps or scene.get("verify.steps"),
            spectral_radius=float(scene.get("verify.spectral_radius", cls.spectral_radius)),
            tolerance=scene.get("verify.tolerance"),
        )

    def with_(self, **changes):
        """A copy with ``changes`` applied.

        Parameters
        ----------
        **changes
            Fields to replace.

        Returns
        -------
        VerifyOptions
        """
        return replace(self, **changes)

    def elements_or(self, default):
        """The forward model's elements: :attr:`elements`, else ``default``.

        Parameters
        ----------
        default : int

        Returns
        -------
        int
        """
        return int(self.elements or default)

    def steps_or(self, default):
        """The forward simulation's time steps: :attr:`steps`, else ``default``.

        Parameters
        ----------
        default : int

        Returns
        -------
        int
        """
        return int(self.steps or default)
