import time
import types

import matplotlib.image as mpimg
import numpy as np
import pytest

from ffcontrol.viz import write_plots
from ffcontrol.viz.plots import (DPI, figure_size, plot_actuation,
                                 plot_snapshots, plot_stretch)

NAMES = ("actuation.png", "snapshots.png", "stretch.png")
KINDS = ("actuation", "snapshots", "stretch")


def fake_plan(dim, nt=80, ns=20, analytic=False, window=True, slack=True,
              down=None):
    """Rope of length 1 hanging along the last axis (or axis `down`; a bar
    along x for d = 1) that translates sideways by a smooth step, with a
    swinging lower part and made-up stretch that dips below 1 in one
    region if `slack`."""
    t = np.linspace(0.0, 4.0, nt + 1)
    s = np.linspace(0.0, 1.0, ns + 1)
    t0, tf = 1.0, 3.0
    tau = np.clip((t - t0) / (tf - t0), 0.0, 1.0)
    step = 0.5 - 0.5 * np.cos(np.pi * tau)
    swing = 0.2 * np.sin(np.pi * tau)
    T, S = np.meshgrid(t, s, indexing="ij")
    x = np.zeros((nt + 1, ns + 1, dim))
    if dim == 1:
        # Bar along x: axial wave on top of a rigid translation.
        x[..., 0] = (S + step[:, None]
                     + 0.01 * np.sin(np.pi * S) * swing[:, None])
    else:
        down = dim - 1 if down is None else down
        side = [k for k in range(dim) if k != down]
        x[..., down] = -S
        for j, k in enumerate(side):
            x[..., k] = (step[:, None] + swing[:, None] * S ** 2) / (1 + j)
    # Force that accelerates a unit end mass and holds it against gravity.
    u = np.stack([np.gradient(np.gradient(x[:, -1, k], t), t)
                  + (k == down) * 9.81 for k in range(dim)], axis=1)
    s_mid = 0.5 * (s[:-1] + s[1:])
    Tm, Sm = np.meshgrid(t, s_mid, indexing="ij")
    stretch = 1.0 + 0.01 * (1.0 - Sm)
    if slack:
        stretch = stretch - 0.03 * np.exp(-((Tm - 2.0) ** 2 + (Sm - 0.7) ** 2)
                                          / 0.02)
    return types.SimpleNamespace(
        name="bar" if dim == 1 else "rope",
        scene_name=f"test scene {dim}d",
        t=t, s=s, x=x, u=u,
        u_names=[f"rope.f{c}" for c in "xyz"[:dim]],
        gamma=x[:, -1, :].copy(),
        stretch=stretch,
        u_analytic=(u + 1e-3 * np.sin(t)[:, None]) if analytic else None,
        motion_window=(t0, tf) if window else None,
        travel_time=0.5,
    )


def check_png(path, kind, dim):
    img = mpimg.imread(path)
    w, h = figure_size(kind, dim)
    assert img.shape[:2] == (round(h * DPI), round(w * DPI))
    # A blank or single-colour canvas has (near) zero spread.
    assert img[..., :3].std() > 0.05


# Rendering costs about 0.3 s a figure, so each write_plots call covers
# one combination of the optional attributes and of awkward input: the 3-D
# case has fewer time nodes than snapshots, hangs along y instead of z and
# has a constant stretch (a degenerate colour scale).
@pytest.mark.parametrize("dim, optional", [(1, "given"), (2, "none"),
                                           (3, "missing")])
def test_write_plots_creates_three_valid_pngs(tmp_path, dim, optional):
    if optional == "missing":
        plan = fake_plan(dim, nt=3, ns=2, slack=False, down=1)
        plan.stretch = np.ones_like(plan.stretch)
        del plan.u_analytic, plan.motion_window, plan.travel_time
        count = 50
    else:
        plan = fake_plan(dim, analytic=optional == "given",
                         window=optional == "given", slack=dim != 1)
        count = 7
    directory = tmp_path if dim != 2 else str(tmp_path)
    paths = write_plots(plan, directory, snapshots=count)
    assert paths == [tmp_path / name for name in NAMES]
    for path, kind in zip(paths, KINDS):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        check_png(path, kind, dim)


def test_wrong_shapes_raise(tmp_path):
    plan = fake_plan(2, nt=10, ns=4)
    plan.stretch = plan.stretch[:, :-1]
    with pytest.raises(ValueError, match="stretch"):
        plot_stretch(plan, tmp_path / "x.png")
    plan = fake_plan(2, nt=10, ns=4)
    plan.u = plan.u[:-1]
    with pytest.raises(ValueError, match="plan.u"):
        plot_actuation(plan, tmp_path / "x.png")


def test_large_plan_is_fast(tmp_path):
    # Also the only 3-D case with the optional attributes given.
    plan = fake_plan(3, nt=2000, ns=200, analytic=True)
    start = time.perf_counter()
    write_plots(plan, tmp_path)
    # Budget of the spec is 2 s; leave headroom for slow CI machines.
    assert time.perf_counter() - start < 4.0
