"""What ``ffcontrol bench`` measures: the target cases, the studies' example scenes, meshes and
methods, the published values it compares with, and the sections of its report."""

from __future__ import annotations

# case -> (example stem, overrides, target wall time [s], what is timed: plan, verify, command or an executor)
CASES = {
    # the default solver (recursive space stepping) against the simultaneous Newton
    "ex4_24_50x150": ("ex4_24_string_line", [], 0.2, "plan"),
    # what a user waits for: the whole `ffcontrol plan` process (interpreter, imports, scene, plan, files)
    "ex4_24_50x150_command": ("ex4_24_string_line", [], 0.4, "command"),
    "ex4_24_50x150_simultaneous": ("ex4_24_string_line", ["solver.method='stfem'"], 1.0, "plan"),
    "ex4_26_15x149": ("ex4_26_string_helix", [], 1.0, "plan"),
    "bar_80x400": ("ex4_23_bar", ["rope.elements=80", "time.elements=400"], 0.2, "plan"),
    # the method of characteristics on a tiny mesh: its cost beyond the nodes, its modules' import included
    "moc_fixed_cost": ("ex4_23_bar", ["solver.method='moc'", "rope.elements=4", "time.elements=8"], 0.03, "plan"),
    "bar_80x400_simultaneous": (
        "ex4_23_bar",
        ["rope.elements=80", "time.elements=400", "solver.method='stfem'"],
        2.0,
        "plan",
    ),
    "ex4_24_verify": ("ex4_24_string_line", [], 2.0, "verify"),
    "ex4_29_10x50": ("ex4_29_beam_circle", [], 0.5, "plan"),
    "ex4_29_40x200": ("ex4_29_beam_circle", ["beam.elements=40", "time.elements=200"], 5.0, "plan"),
    "ex5_3_serial": ("ex5_3_cooperative", [], 5.0, "serial"),
    "ex5_3_2workers": ("ex5_3_cooperative", [], 5.0, "process"),
    "ex5_3_optimal_2workers": ("ex5_3_cooperative_optimal", [], 5.0, "process"),
    "ex5_3_verify": ("ex5_3_cooperative", [], 5.0, "verify"),
    "ex5_arm_20x120": ("ex5_arm", [], 2.0, "plan"),
    "ex5_arm_40x480": ("ex5_arm", ["beam.elements=40", "time.elements=480"], 2.0, "plan"),
    "ex5_arm_verify": ("ex5_arm", [], 2.0, "verify"),
    # a finer mesh shows what the parallel rope solves gain once they outweigh starting the workers
    "ex5_3_40x480_serial": ("ex5_3_cooperative", ["rope.elements=40", "time.elements=480"], 10.0, "serial"),
    "ex5_3_40x480_2workers": ("ex5_3_cooperative", ["rope.elements=40", "time.elements=480"], 10.0, "process"),
    # the membrane of Ex. 4.31 at the thesis's mesh (its default solver, and a new sparse LU at every
    # Newton step) and its forward check
    "ex4_31_10x10x80": ("ex4_31_membrane", [], 30.0, "plan"),
    "ex4_31_10x10x80_direct": ("ex4_31_membrane", ["solver.linear_solver='direct'"], 30.0, "plan"),
    # the membrane's space march, where it applies: a nodal traction on a strip short along s1
    "ex4_31_strip_march": (
        "ex4_31_membrane",
        ["membrane.traction_elements=10", "membrane.size=[0.05, 0.5]"],
        30.0,
        "plan",
    ),
    "ex4_31_verify": ("ex4_31_membrane", [], 30.0, "verify"),
    # the spatial beam under gravity at its example's mesh, and its forward check
    "beam3d_spatial_20x100": ("beam3d_spatial", [], 1.0, "plan"),
    "beam3d_spatial_verify": ("beam3d_spatial", [], 5.0, "verify"),
    # the same plan with its model's CasADi functions interpreted, not compiled (FFCONTROL_COMPILE=never)
    "beam3d_spatial_20x100_interpreted": ("beam3d_spatial", [], 1.0, "plan"),
    # the discrete examples of Ch. 3
    "ex3_17_crane": ("ex3_17_crane", [], 1.0, "plan"),
    "ex3_15_carriage": ("ex3_15_carriage", [], 2.0, "plan"),
}
# cases whose workers run with this FFCONTROL_COMPILE (the others: as the bench itself)
CASE_COMPILE = {"beam3d_spatial_20x100_interpreted": "never"}
MEMORY_TARGET_MB = 1024
MEMORY_TARGETS_MB = {"ex4_31_10x10x80": 4096, "ex4_31_10x10x80_direct": 4096, "ex4_31_verify": 4096}
# a quick run (a first look, and the tests) times one case of each kind of call: a plan, a forward
# check, a beam, a discrete example; each costs a fresh process
QUICK_TARGETS = ("ex4_24_50x150", "ex4_24_verify", "ex4_29_10x50", "ex3_17_crane")
QUICK_SKIP = tuple(c for c in CASES if c not in QUICK_TARGETS)

SMOOTH = ["trajectory.profile='polynomial'", "trajectory.smoothness=5"]
# study case -> example, mesh levels (n_s, n_t), reference mesh, methods, error kind; optionally the
# scene overrides of the case and those of its reference plan
STUDY = {
    "bar": dict(
        stem="ex4_23_bar",
        levels=[(5, 20), (10, 40), (20, 80), (40, 160), (80, 320)],
        reference=None,
        methods=("recursive", "march", "direct", "moc", "extrapolated"),
        error="analytic (2.22)",
    ),
    "ex4_24": dict(
        stem="ex4_24_string_line",
        levels=[(12, 36), (25, 75), (50, 150)],
        reference=(150, 450),
        methods=("recursive", "march", "direct", "moc", "extrapolated"),
        error="fine-mesh reference",
    ),
    "ex4_26": dict(
        stem="ex4_26_string_helix",
        levels=[(8, 75), (15, 149), (30, 298)],
        reference=(60, 596),
        methods=("recursive", "march", "direct", "extrapolated"),
        error="fine-mesh reference",
    ),
    "ex4_29": dict(
        stem="ex4_29_beam_circle",
        levels=[(5, 25), (10, 50), (20, 100), (40, 200)],
        reference=(80, 400),
        methods=("recursive", "march", "direct", "extrapolated"),
        error="fine-mesh reference",
    ),
    # the examples on a smooth path (a polynomial step of smoothness 5), where the extrapolation is of order 4
    "bar smooth": dict(
        stem="ex4_23_bar",
        overrides=SMOOTH,
        levels=[(5, 20), (10, 40), (20, 80), (40, 160), (80, 320), (160, 640)],
        reference=None,
        methods=("recursive", "extrapolated"),
        error="analytic (2.22)",
    ),
    "ex4_26 smooth": dict(
        stem="ex4_26_string_helix",
        overrides=SMOOTH,
        levels=[(8, 75), (16, 150), (32, 300), (64, 600)],
        reference=(128, 1200),
        reference_overrides=["solver.extrapolate=true"],  # of order 4: far below the rows' errors
        forward=False,  # the forward comparison is the ex4_26 case's
        methods=("recursive", "extrapolated"),
        error="fine-mesh reference (extrapolated)",
    ),
}
# a small version of every section that exercises every step (for tests and a first look)
QUICK_STUDY = {
    "bar": dict(STUDY["bar"], levels=[(5, 20), (10, 40)]),
    "ex4_24": dict(STUDY["ex4_24"], levels=[(12, 36), (25, 75)], reference=(50, 150)),
}
# run time against nodes on larger meshes (16x and more the nodes), without the accuracy study
SCALING = {
    "bar": dict(
        stem="ex4_23_bar", levels=[(40, 160), (80, 320), (160, 640), (320, 1280)], methods=("recursive", "march", "moc")
    ),
    "ex4_24": dict(
        stem="ex4_24_string_line",
        levels=[(25, 75), (50, 150), (100, 300), (200, 600)],
        methods=("recursive", "march", "moc"),
    ),
}
QUICK_SCALING = {"bar": dict(SCALING["bar"], levels=[(10, 40), (20, 80)], methods=("recursive",))}
DIRECT_MAX_UNKNOWNS = 25_000  # the whole-matrix LU fills badly; beyond this it only costs time
BASELINE_MAX_ELEMENTS = 20  # the optimal control takes minutes beyond 20 x 80
# study method -> scene overrides and row label
METHODS = {
    "recursive": (["solver.method='stfem-recursive'"], "stfem-recursive"),
    "march": (["solver.method='stfem'", "solver.linear_solver='march'"], "stfem-march"),
    "direct": (["solver.method='stfem'", "solver.linear_solver='direct'"], "stfem-direct"),
    "moc": (["solver.method='moc'"], "moc"),
    # the same plan on the mesh refined twice, Richardson-extrapolated (solver.extrapolate)
    "extrapolated": (["solver.method='stfem-recursive'", "solver.extrapolate=true"], "stfem-extrapolated"),
    # the sequential routes of docs/why_spacetime.md (bar only)
    "sequential": ([], "sequential-dae"),
    "ocp": ([], "optimal-control"),
}
BASELINES = ("sequential", "ocp")
FORWARD_FACTORS = (1, 2, 4, 8, 16)
FORWARD_REFERENCE = (8, 16)  # the accurate forward model: 8x the plan's elements, 16x its steps

# stability suite (docs/why_spacetime.md): name -> (example, overrides, noise-free reference overrides or None)
_S = ["rope.elements=10", "time.elements=100", "trajectory.profile='composite_step'"]
STABILITY = {
    "stiff EA/rhoA = 1e4": ("ex4_25_string_mass", _S + ["rope.EA=1e4"], None),
    "stiff EA/rhoA = 1e6": ("ex4_25_string_mass", _S + ["rope.EA=1e6"], None),
    "heavy end mass M/(rhoA L) = 1e3": ("ex4_25_string_mass", _S + ["rope.end.mass=1000.0"], None),
    "fast: tf - t0 = 1.06 travel times": ("ex4_25_string_mass", _S + ["trajectory.tf=1.5"], None),
    "long: 100 travel times": (
        "ex4_25_string_mass",
        ["rope.elements=10", "time.end=48", "time.elements=1800", "trajectory.profile='composite_step'"],
        None,
    ),
    "noise 0.01": ("ex4_25_string_mass", _S + ["trajectory.noise.amplitude=0.01"], _S),
    "noise 0.05": ("ex4_25_string_mass", _S + ["trajectory.noise.amplitude=0.05"], _S),
    "noisy helix of Rem. 4.28 (Ex. 4.28 scene)": ("ex4_28_helix_noise", [], ["trajectory.noise.amplitude=0.0"]),
    "stiff free end EA/rhoA = 1e5": (
        "ex4_24_string_line",
        ["rope.EA=1e5", "rope.elements=10", "time.elements=60"],
        None,
    ),
}

# the membrane's self-convergence: (n, n_t) meshes of n x n elements, space and time refined together
MEMBRANE_LEVELS = [(2, 20), (4, 40), (8, 80)]
QUICK_MEMBRANE_LEVELS = [(2, 20), (4, 40)]
MEMBRANE_TARGET = "ex4_31_10x10x80"  # the thesis's mesh: the target case is the study's finest row
DISCRETE_STEPS = (200, 400, 800)
QUICK_DISCRETE_STEPS = (100, 200)
ROUTES = {
    "minimal_extension": "BDF2 on the minimal extension",
    "index5": "BDF2 on the original DAE",
    "bdf2": "BDF2 on the DAE",
}
# one linear solve of a Newton step: case -> (example, n_s, n_t)
MARCH = {"Ex. 4.24": ("ex4_24_string_line", 50, 150), "bar (Ex. 4.23)": ("ex4_23_bar", 80, 400)}
QUICK_MARCH = {"Ex. 4.24": ("ex4_24_string_line", 12, 36), "bar (Ex. 4.23)": ("ex4_23_bar", 20, 80)}
# the bar's convergence: meshes n_s x 4 n_s on [0, 4] s (c h_t / h_s = 1)
ACCURACY_LEVELS = (5, 10, 20, 40, 80)
QUICK_ACCURACY_LEVELS = (5, 10, 20)
# space-time elements of higher degree (flexible.spacetime.lagrange) on the analytic bar: (space, time)
# degrees, and the meshes n x 3 n on [0, 6] s (c h_t / h_s = 2 with the element sizes)
DEGREES = ((1, 1), (2, 1), (2, 2), (2, 3))
DEGREE_LEVELS = (10, 20, 40)
QUICK_DEGREES = ((1, 1), (2, 2))
QUICK_DEGREE_LEVELS = (5, 10)
PROFILES = {
    "composite step (4.105), C3": ["trajectory.profile='composite_step'"],
    "smooth step (4.101), C1": ["trajectory.profile='smooth_step'"],
    "polynomial step, smoothness 3 (C3)": ["trajectory.profile='polynomial'", "trajectory.smoothness=3"],
    "polynomial step, smoothness 5 (C5)": SMOOTH,
}
THESIS_BAR_MESH = (10, 50)
_COMPOSITE = ["trajectory.profile='composite_step'"]
# reverse Courant condition: (label, example, n_s, n_t, overrides)
COURANT = [
    ("bar, composite step", "ex4_23_bar", 40, 320, _COMPOSITE),
    ("bar, composite step", "ex4_23_bar", 10, 100, _COMPOSITE),
    ("bar, composite step", "ex4_23_bar", 20, 200, _COMPOSITE),
    ("Ex. 4.24", "ex4_24_string_line", 50, 150, []),
    ("Ex. 4.24", "ex4_24_string_line", 50, 300, []),
    ("Ex. 4.24", "ex4_24_string_line", 20, 240, []),
    ("Ex. 4.24", "ex4_24_string_line", 50, 450, []),
    ("Ex. 4.26", "ex4_26_string_helix", 15, 1200, []),
]
QUICK_COURANT = COURANT[:3]
# a second plan in the same process, same model and mesh, another path:
# label -> (example, overrides of both plans, overrides that give the second its path)
REPEAT = {
    "Ex. 4.24": ("ex4_24_string_line", [], ["trajectory.displacement=[0.8, 1.2]"]),
    "Ex. 4.26": ("ex4_26_string_helix", [], ["trajectory.radius=0.8"]),
    "Ex. 4.29": ("ex4_29_beam_circle", [], ["trajectory.sweep=1.2"]),
    "spatial beam": ("beam3d_spatial", [], ["pose.angle=0.8"]),
}
QUICK_REPEAT = {"Ex. 4.24": ("ex4_24_string_line", ["rope.elements=12", "time.elements=36"], REPEAT["Ex. 4.24"][2])}
REPEAT_TARGET = 0.4  # the second plan's wall time at most this fraction of the first's
# static equilibrium and travel time: (label, example, elements)
EQUILIBRIA = [
    ("Ex. 4.23 (bar)", "ex4_23_bar", 10),
    ("Ex. 4.24", "ex4_24_string_line", 50),
    ("Ex. 4.25", "ex4_25_string_mass", 50),
    ("Ex. 4.26", "ex4_26_string_helix", 15),
]
# published values the measurements are compared with (Ex. 4.24-4.26 of the thesis)
THESIS_LENGTH = {"ex4_24_string_line": 9.985, "ex4_25_string_mass": 3.258, "ex4_26_string_helix": 3.258}
# unknown counts the thesis gives: (label, example, n_s, n_t, thesis count, the thesis's convention)
UNKNOWN_COUNTS = [
    ("Ex. 4.23 (bar)", "ex4_23_bar", 5, 15, 195, "velocities kept"),
    ("Ex. 4.23 (bar)", "ex4_23_bar", 10, 50, 1150, "velocities kept"),
    ("Ex. 4.24", "ex4_24_string_line", 50, 150, 15600, "velocities eliminated"),
]

#: section name -> heading in ``bench.md`` (and the marker ``<!-- bench:NAME -->`` of ``--docs``)
SECTIONS = {
    "machine": "Machine and run",
    "targets": "Targets",
    "hardware": "Distance to the hardware",
    "work-precision": "Work-precision: error against run time",
    "scaling": "Growth of run time and memory with the mesh",
    "stability": "Stability suite",
    "forward": "Inverse plan against forward simulation",
    "membrane-solve": "The membrane of Ex. 4.31",
    "discrete": "The discrete examples of Ch. 3",
    "march": "Why it is fast: the space march",
    "repeat": "Repeat plans: another path in the same process",
    "accuracy": "Accuracy: convergence of the actuation for the linear bar (Ex. 4.23)",
    "courant": "The reverse Courant condition",
    "degree": "Space-time elements of higher degree",
    "values": "Other measured values",
}
TARGET_SECTIONS = ("machine", "targets", "hardware")  # what --targets-only produces
PLOT = "error_vs_runtime.png"


def _load(stem, overrides):
    """The shipped example scene ``stem`` with the dotted-key ``overrides`` of a case."""
    from ffcontrol.scene import examples_dir
    from ffcontrol.scene import load_scene

    return load_scene(examples_dir() / f"{stem}.toml", overrides)
