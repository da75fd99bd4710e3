"""What a kind of system tells the rest of ffcontrol: the :class:`Kind` protocol with its defaults."""

from __future__ import annotations

import functools

from ffcontrol.errors import PlanError, SceneError


@functools.cache
def _tables_of(patterns):
    # ``path`` matches ``p`` (see ffcontrol.keys.matches) exactly when ``path + "."`` starts with ``p + "."``
    return tuple(p + "." for p in patterns)


class Kind:
    """One kind of system a scene can describe (subclass it, override what differs, register it).

    Class attributes
    ----------------
    name : str
        The value of ``scene.kind``.
    summary : str
        What it is, for the reference of ``scene.kind`` (Markdown, one phrase).
    uses : tuple of str
        The shared keys (see :mod:`ffcontrol.keys`) and other kinds' keys it takes, by key or table.
    tables : tuple of str
        The tables whose keys, when present in a scene without ``scene.kind``, make it this kind.
    infer_rank : int
        Order in which kinds claim a scene without ``scene.kind`` (lower first).
    tolerance : float
        Default ``verify.tolerance``: about three times the worst tracking error of its examples.
    animated : bool
        Whether it has an animation page (``--animate``).
    planned : bool
        Whether its scenes are planned (``ffcontrol plan``) rather than only simulated.
    linear_solvers : tuple of str
        The values of ``solver.linear_solver`` it accepts, if it takes that key.
    methods : tuple of str
        The values of ``solver.method`` it accepts, if it takes that key; the first is the default.
    motion_keys : tuple of str
        The keys of the prescribed motion's start and end (``ffcontrol fastest`` moves the end).
    perturbable : tuple of str
        The model parameters ``--perturb`` can scale in the forward check (:mod:`ffcontrol.perturb`).
    """

    name = ""
    summary = ""
    uses: tuple = ()
    tables: tuple = ()
    infer_rank = 100
    tolerance = 0.01
    animated = True
    planned = True
    linear_solvers = ("march", "direct")
    methods = ("stfem-recursive", "stfem", "moc")
    motion_keys = ("trajectory.t0", "trajectory.tf")
    perturbable: tuple = ()

    # -- the scene --------------------------------------------------------------------------------
    def keys(self):
        """Its own scene keys (:class:`ffcontrol.keys.Key`), in the order they are checked."""
        return []

    def takes(self, path):
        """Whether a shared key (or another kind's) applies to scenes of this kind.

        Parameters
        ----------
        path : str
            Dotted key path, e.g. ``"time.elements"``.

        Returns
        -------
        bool
            True if ``path`` matches one of :attr:`uses`.
        """
        # one str.startswith for all patterns: the scene schema asks this for every key and kind
        return (path + ".").startswith(_tables_of(tuple(self.uses)))

    def claims(self, data, flat):
        """Whether a scene without ``scene.kind`` is of this kind.

        Parameters
        ----------
        data : dict
            The scene as read, nested by table.
        flat : dict
            The same scene flattened to dotted keys.

        Returns
        -------
        bool
            True if the scene is of this kind; the default: it has a key in one of :attr:`tables`.
        """
        return any(k.startswith(t + ".") for t in self.tables for k in flat)

    def fields(self, flat):
        """Fields per node (the length of a position vector of the scene).

        Parameters
        ----------
        flat : dict
            The scene flattened to dotted keys.

        Returns
        -------
        int
            The default: the length of ``gravity``, 2 without it.
        """
        g = flat.get("gravity")
        return len(g) if isinstance(g, list) else 2

    def validate(self, scene):
        """Checks across keys, after each key was checked on its own.

        Parameters
        ----------
        scene : Scene
            The loaded scene.

        Raises
        ------
        SceneError
            Naming the key that does not fit the others; the default checks nothing.
        """

    # -- planning ----------------------------------------------------------------------------------
    def refuse_plan(self, scene):
        """Refuse to plan a scene of a kind that is not planned.

        Parameters
        ----------
        scene : Scene
            The loaded scene.

        Raises
        ------
        SceneError
            If scenes of this kind are not planned (:attr:`planned` is false).
        """
        if not self.planned:
            raise SceneError(f"scene.kind: a {self.name} scene has nothing to plan; run `ffcontrol simulate` on it")

    def plan(self, scene, workers=None, executor=None, **options):
        """The plan of a scene.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        workers : int, optional
            How many independent solves may run at once; kinds with one solve ignore it.
        executor : concurrent.futures.Executor, optional
            Where independent solves run; kinds with one solve ignore it.
        **options
            The kind planner's own options (see :func:`ffcontrol.plan`).

        Returns
        -------
        Plan
            An object with the members of :class:`ffcontrol.plan_protocol.Plan`.

        Raises
        ------
        SceneError
            The default: a scene of this kind has nothing to plan.
        """
        raise SceneError(f"scene.kind: a {self.name} scene has nothing to plan")

    def report(self, plan, scene):
        """Lines the command line prints about a plan.

        Parameters
        ----------
        plan : Plan
            The plan of ``scene``.
        scene : Scene
            The scene it was planned from.

        Returns
        -------
        iterable of str
            The lines, without line ends; the default prints none.
        """
        return []

    def perturbed(self, plan, scene):
        """The plan's actuation on the model of another scene, for the forward check (``--perturb``).

        Parameters
        ----------
        plan : Plan
            A plan of this kind.
        scene : ffcontrol.scene.Scene
            The scene with perturbed model parameters (:func:`ffcontrol.perturb.perturbed_scene`).

        Returns
        -------
        Plan
            A copy whose forward check simulates the perturbed model.

        Raises
        ------
        ffcontrol.errors.InputError
            The default: this kind's forward check has no perturbed model.
        """
        from ffcontrol.errors import InputError

        raise InputError(f"--perturb: a {self.name} plan has no perturbed forward check")

    def limit_measures(self, plan):
        """What the scene's ``[limits]`` bound in a plan of this kind (:mod:`ffcontrol.limits`).

        A kind that takes a limit key (in :attr:`uses`) returns at least one measure for it.

        Parameters
        ----------
        plan : Plan

        Returns
        -------
        list of ffcontrol.limits.Measure
        """
        return []

    def check(self, scene, estimate):
        """Lines ``ffcontrol check`` prints; builds nothing of the size of the plan.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        estimate : dict
            The memory estimate of its plan (see :mod:`ffcontrol.footprint`).

        Returns
        -------
        iterable of str
            The lines, without line ends.
        """
        from ffcontrol.memory import describe

        return [f"scene {scene['scene.name']}: valid ({self.name})", f"  {describe(estimate)}"]

    def simulate(self, scene, steps=None):
        """A forward simulation without actuation (``ffcontrol simulate``); most kinds have none.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        steps : int, optional
            Number of time steps; None takes the scene's.

        Returns
        -------
        object
            The simulation result of the kind.

        Raises
        ------
        SceneError
            The default: scenes of this kind are not simulated.
        """
        raise SceneError(
            f"scene.kind: only a pendulum scene is simulated (got {self.name!r}; "
            "verify a plan with `ffcontrol plan --verify`)"
        )

    # -- memory --------------------------------------------------------------------------------------
    def mesh_keys(self, scene):
        """The mesh sizes the memory of a plan grows with.

        Parameters
        ----------
        scene : Scene
            The loaded scene.

        Returns
        -------
        list of str
            The dotted keys of those mesh sizes.
        """
        return ["time.elements"]

    def parallel(self, scene, workers=None, executor=None):
        """Independent solves that run at once.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        workers : int, optional
            How many solves may run at once.
        executor : concurrent.futures.Executor, optional
            Where they run.

        Returns
        -------
        int or None
            How many solves run at once; None (the default) if the plan is one solve.
        """
        return None

    def footprint(self, scene, sizes, parallel=None):
        """The memory estimate of a plan with other mesh sizes than the scene's.

        Parameters
        ----------
        scene : Scene
            The loaded scene.
        sizes : dict
            Mesh sizes by dotted key (those of :meth:`mesh_keys`), in place of the scene's.
        parallel : int, optional
            Independent solves that run at once (see :meth:`parallel`).

        Returns
        -------
        dict
            The estimate, see :mod:`ffcontrol.footprint`.

        Raises
        ------
        NotImplementedError
            The default: there is no estimate for this kind.
        """
        raise NotImplementedError(f"no memory estimate for a {self.name} plan")

    # -- verification --------------------------------------------------------------------------------
    def verify(self, plan, options):
        """Forward simulation of the plan's actuation, from what the plan holds (its ``problem``).

        Parameters
        ----------
        plan : Plan
            A plan of this kind.
        options : ffcontrol.verify.options.VerifyOptions
            The forward model's elements and steps (None: the kind's defaults) and its integrator's
            spectral radius.

        Returns
        -------
        ffcontrol.verify.Verification

        Raises
        ------
        NotImplementedError
            The default: there is no forward check for this kind.
        """
        raise NotImplementedError(f"no forward verification of a {self.name} plan")

    def verification_report(self, plan, verification):
        """Lines the command line prints about a finished forward check.

        Parameters
        ----------
        plan : Plan
            The plan that was checked.
        verification : ffcontrol.verify.Verification
            The result of :meth:`verify`.

        Returns
        -------
        list of str
            The lines, without line ends.
        """
        v = verification
        return [
            f"  verification ({v.settings.get('model', 'forward model')}, {v.runtime_s:.3f} s): tracking "
            f"error max {v.max_error:.3e} m, RMS {v.rms_error:.3e} m"
        ]

    # -- figures and page ----------------------------------------------------------------------------
    def write_figures(self, plan, directory, snapshots=9):
        """Write the figures of a plan as PNG files into ``directory``.

        The default draws a one-dimensional continuum (actuation, snapshots, stretch).

        Parameters
        ----------
        plan : Plan
            The plan to draw.
        directory : str or pathlib.Path
            Where the files go.
        snapshots : int, optional
            Number of configurations in the snapshot figure.

        Returns
        -------
        list of pathlib.Path
            The files written.
        """
        from ffcontrol.viz.plots import write_plots

        return write_plots(plan, directory, snapshots=snapshots)

    def write_page(self, plan, path):
        """Write the animation page (HTML) of a plan; the default shows a continuum.

        Parameters
        ----------
        plan : Plan
            The plan to animate.
        path : str or pathlib.Path
            The HTML file to write.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        from ffcontrol.viz.animation import write_animation

        return write_animation(plan, path)

    def refuse_animation(self):
        """Raise :class:`PlanError` before planning if ``--animate`` cannot be honoured."""
        if not self.animated:
            raise PlanError(f"--animate: there is no animation of a {self.name} plan; --plots draws it")

    # -- benchmarks ----------------------------------------------------------------------------------
    def bench_fields(self, plan, scene):
        """Solver figures of a plan for a row of ``ffcontrol bench``.

        Parameters
        ----------
        plan : Plan
            The plan that was timed.
        scene : Scene
            The scene it was planned from.

        Returns
        -------
        dict
            ``solve_s``, ``unknowns``, ``iterations`` and ``mesh`` (a description of the mesh).
        """
        # a typed record gives its summary form; a plugin's plan may keep a plain dict
        st = plan.stats.to_dict() if hasattr(plan.stats, "to_dict") else dict(plan.stats or {})
        return {
            "solve_s": st.get("solve_s"),
            "unknowns": st.get("unknowns"),
            "iterations": st.get("newton", {}).get("iterations"),
            "mesh": "",
        }

    actuation_field = "u"
    """The plan's attribute that holds its actuation at the time nodes."""
    figure_family = "ffcontrol.viz.continuum_figures"
    """The module that draws its figures (``figures``, ``actuation``, ``snapshots``, ``size``)."""
    page_family = "ffcontrol.viz.continuum_page"
    """The module that draws its animation page (``checked``, ``scene``, ``subtitle``, ``legend``)."""
    plan_modules: tuple = ()
    """Modules a plan imports when it runs (the bench imports them before it starts the clock)."""
    verify_modules: tuple = ("exudyn",)
    """Modules a forward check imports when it runs."""

    def __repr__(self):
        """The kind's name and the module that defines it."""
        return f"<kind {self.name} ({type(self).__module__})>"
