import types
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.quiver import Quiver
from matplotlib.text import Text

from ffcontrol import load_scene, plan
from ffcontrol.cascade import plan_transport
from ffcontrol.transport_problem import from_scene as transport_problem
from ffcontrol.viz import write_plots
from ffcontrol.viz.continuum_figures import plot_stretch, stretch_figure
from ffcontrol.viz.figure_tools import DPI
from ffcontrol.viz.plots import actuation_figure, figure_size, plot_actuation, plot_snapshots, snapshots_figure
from ffcontrol.viz.transport_figures import contact_figure, stress_figure, tensions_figure

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

NAMES = ("actuation.png", "snapshots.png", "stretch.png")
KINDS = ("actuation", "snapshots", "stretch")


def fake_plan(dim, nt=80, ns=20, analytic=False, window=True, slack=True, down=None):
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
        x[..., 0] = S + step[:, None] + 0.01 * np.sin(np.pi * S) * swing[:, None]
    else:
        down = dim - 1 if down is None else down
        side = [k for k in range(dim) if k != down]
        x[..., down] = -S
        for j, k in enumerate(side):
            x[..., k] = (step[:, None] + swing[:, None] * S**2) / (1 + j)
    # Force that accelerates a unit end mass and holds it against gravity.
    u = np.stack([np.gradient(np.gradient(x[:, -1, k], t), t) + (k == down) * 9.81 for k in range(dim)], axis=1)
    s_mid = 0.5 * (s[:-1] + s[1:])
    Tm, Sm = np.meshgrid(t, s_mid, indexing="ij")
    stretch = 1.0 + 0.01 * (1.0 - Sm)
    if slack:
        stretch = stretch - 0.03 * np.exp(-((Tm - 2.0) ** 2 + (Sm - 0.7) ** 2) / 0.02)
    return types.SimpleNamespace(
        name="bar" if dim == 1 else "rope",
        scene_name=f"test scene {dim}d",
        t=t,
        s=s,
        x=x,
        u=u,
        u_names=[f"rope.f{c}" for c in "xyz"[:dim]],
        gamma=x[:, -1, :].copy(),
        stretch=stretch,
        u_analytic=(u + 1e-3 * np.sin(t)[:, None]) if analytic else None,
        motion_window=(t0, tf) if window else None,
        travel_time=0.5,
    )


def check_png(path, kind, dim, body="rope"):
    img = mpimg.imread(path)
    w, h = figure_size(kind, dim, body)
    assert img.shape[:2] == (round(h * DPI), round(w * DPI))
    # A blank or single-colour canvas has (near) zero spread.
    assert img[..., :3].std() > 0.05


# Rendering costs about 0.3 s a figure, so each write_plots call covers
# one combination of the optional attributes and of awkward input: the 3-D
# case has fewer time nodes than snapshots, hangs along y instead of z and
# has a constant stretch (a degenerate colour scale).
@pytest.mark.parametrize("dim, optional", [(1, "given"), (2, "none"), (3, "missing")])
def test_write_plots_creates_three_valid_pngs(tmp_path, dim, optional):
    if optional == "missing":
        plan = fake_plan(dim, nt=3, ns=2, slack=False, down=1)
        plan.stretch = np.ones_like(plan.stretch)
        del plan.u_analytic, plan.motion_window, plan.travel_time
        count = 50
    else:
        plan = fake_plan(dim, analytic=optional == "given", window=optional == "given", slack=dim != 1)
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


def test_large_3d_plan_with_the_optional_attributes(tmp_path):
    # The only 3-D case with the optional attributes given, on a large plan (2001 x 201
    # nodes); how long it takes is for ``ffcontrol bench``, not asserted here.
    plan = fake_plan(3, nt=2000, ns=200, analytic=True)
    paths = write_plots(plan, tmp_path)
    assert paths == [tmp_path / name for name in NAMES]
    for path, kind in zip(paths, KINDS):
        check_png(path, kind, 3)


# ------------------------------------------------------------------ beams


@pytest.fixture(scope="module")
def beam_plans():
    """Real beam plans (10 x 50 elements, < 0.2 s each): the quarter circle
    with all of x, y, theta enforced, and the straight line with only x, y
    enforced and the torque not actuated."""
    return {
        "circle": plan(load_scene(EXAMPLES / "ex4_29_beam_circle.toml")),
        "line": plan(
            load_scene(EXAMPLES / "ex4_30_beam_line.toml", ['beam.servo=["x", "y"]', 'beam.actuation=["fx", "fy"]'])
        ),
    }


def texts(fig):
    """Every text of a figure: titles, axis labels, legend entries."""
    return [t.get_text() for t in fig.findobj(Text) if t.get_text()]


def test_beam_write_plots_creates_three_valid_pngs(tmp_path, beam_plans):
    p = beam_plans["circle"]
    assert p.kind == "beam"
    paths = write_plots(p, tmp_path)
    assert paths == [tmp_path / name for name in NAMES]
    for path, kind in zip(paths, KINDS):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        check_png(path, kind, 2, body="beam")


def test_beam_actuation_has_force_and_torque_panels(beam_plans):
    fig = actuation_figure(beam_plans["circle"])
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["applied force $u_x$ [N]", "applied force $u_y$ [N]", "applied torque $m$ [N m]"]
    assert "u = −n(0,t), m = −m(0,t)" in fig.get_suptitle()
    # the torque curve is the plan's third column, not a force
    line = fig.axes[2].get_lines()[0]
    np.testing.assert_array_equal(line.get_ydata(), beam_plans["circle"].u[:, 2])
    assert not any("not actuated" in t for t in texts(fig))

    fig = actuation_figure(beam_plans["line"])
    assert "beam.m (not actuated)" in texts(fig)
    assert "beam.fx (not actuated)" not in texts(fig)


def test_beam_snapshots_draw_directors_and_orientation(beam_plans):
    p = beam_plans["circle"]
    fig = snapshots_figure(p, count=5)
    ax = fig.axes[0]
    assert ax.get_aspect() == 1.0
    (directors,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    segments = np.array(directors.get_segments())
    # 11 nodes, all drawn: 5 configurations x 11 directors
    assert segments.shape == (5 * 11, 2, 2)
    # each director is centred on a node of the centre line, along
    # d1 = (-sin θ, cos θ) of that node
    idx = np.rint(np.linspace(0, p.t.size - 1, 5)).astype(int)
    centre = p.x[idx, :, :2].reshape(-1, 2)
    theta = p.x[idx, :, 2].ravel()
    np.testing.assert_allclose(segments.mean(axis=1), centre, atol=1e-12)
    d = segments[:, 1] - segments[:, 0]
    d1 = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    np.testing.assert_allclose(d / np.linalg.norm(d, axis=1)[:, None], d1, atol=1e-9)
    # prescribed orientation: a few arrows along d3 of gamma
    (arrows,) = [c for c in ax.collections if isinstance(c, Quiver)]
    assert 2 <= arrows.N <= 5
    uv = np.stack([arrows.U, arrows.V], axis=1)
    angle = np.arctan2(uv[:, 1], uv[:, 0])
    assert angle.min() == pytest.approx(0.0, abs=1e-9)
    assert angle.max() == pytest.approx(np.pi / 2, abs=1e-9)
    assert "prescribed path γ of s = L" in texts(fig)

    # theta not enforced: no orientation arrows; a finer mesh: every other
    # node gets a director, the end included
    q = beam_plans["line"]
    fine = types.SimpleNamespace(
        **{k: getattr(q, k) for k in ("name", "scene_name", "t", "u", "u_names", "gamma", "stretch", "kind", "stats")}
    )
    fine.s = np.linspace(0.0, 1.0, 41)
    fine.x = (
        np.stack([np.interp(fine.s, q.s, q.x[k, :, j]) for k in range(q.t.size) for j in range(3)])
        .reshape(q.t.size, 3, -1)
        .transpose(0, 2, 1)
    )
    fine.stretch = np.ones((q.t.size, 40))
    fig = snapshots_figure(fine, count=3)
    ax = fig.axes[0]
    assert not [c for c in ax.collections if isinstance(c, Quiver)]
    (directors,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    centres = np.array(directors.get_segments()).mean(axis=1)
    np.testing.assert_allclose(centres[:21], fine.x[0, ::2, :2], atol=1e-12)


def test_beam_stretch_is_axial_and_marks_zero_only_if_reached(beam_plans):
    p = beam_plans["line"]
    fig = stretch_figure(p)
    found = texts(fig)
    assert "axial stretch γ$_3$ [-]" in found
    assert fig.axes[0].get_title() == "axial stretch γ$_3$"
    assert not any("slack" in t for t in found)
    assert not any("= 0" in t for t in found)
    # shifted so that the most compressed element passes γ3 = 0
    shifted = types.SimpleNamespace(
        **{k: getattr(p, k) for k in ("name", "scene_name", "t", "s", "x", "u", "gamma", "kind", "motion_window")}
    )
    shifted.stretch = p.stretch - p.stretch.min() - 0.1
    found = texts(stretch_figure(shifted))
    assert "γ$_3$ = 0 (limit γ$_3$ > 0)" in found


def test_beam_figure_size_and_bad_kind(tmp_path, beam_plans):
    assert figure_size("actuation", 2, "beam") == figure_size("actuation", 3)
    assert figure_size("snapshots", 2, "beam") == figure_size("snapshots", 2)
    with pytest.raises(ValueError, match="planar"):
        figure_size("actuation", 3, "beam")
    with pytest.raises(ValueError, match="kind"):
        figure_size("actuation", 2, "shell")
    bad = fake_plan(2, nt=10, ns=4)
    bad.kind = "shell"
    with pytest.raises(ValueError, match="plan.kind"):
        plot_actuation(bad, tmp_path / "x.png")
    # a beam needs (x, y, theta) per node
    bad = fake_plan(2, nt=10, ns=4)
    bad.kind = "beam"
    with pytest.raises(ValueError, match="theta"):
        plot_snapshots(bad, tmp_path / "x.png")


# -------------------------------------------------------------- transport

TRANSPORT_NAMES = ("actuation.png", "contact.png", "tensions.png", "stress.png", "snapshots.png")
TRANSPORT_KINDS = ("actuation", "contact", "tensions", "stress", "snapshots")


@pytest.fixture(scope="module")
def transport():
    """Ex. 5.3 on a small mesh (4 ropes of 5 elements, 60 steps, < 0.2 s)."""
    scene = load_scene(EXAMPLES / "ex5_3_cooperative.toml", ["rope.elements=5", "time.elements=60"])
    return plan_transport(transport_problem(scene, executor="serial"))


def test_transport_write_plots_creates_five_valid_pngs(tmp_path, transport):
    assert transport.kind == "transport"
    paths = write_plots(transport, tmp_path, snapshots=5)
    assert paths == [tmp_path / name for name in TRANSPORT_NAMES]
    assert sorted(f.name for f in tmp_path.iterdir()) == sorted(TRANSPORT_NAMES)
    for path, kind in zip(paths, TRANSPORT_KINDS):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        check_png(path, kind, 3, body="transport")


def test_transport_force_panels_show_every_rope(transport):
    p = transport
    fig = actuation_figure(p)
    assert p.scene_name in fig.get_suptitle()
    assert "u$^k$ = −n$^k$(0,t)" in fig.get_suptitle()
    assert [ax.get_ylabel() for ax in fig.axes] == [f"applied force $u^k_{c}$ [N]" for c in "xyz"]
    # one line per rope and component, on the plan's values
    for c, ax in enumerate(fig.axes):
        lines = ax.get_lines()
        assert [ln.get_label() for ln in lines[:4]] == ["rope1", "rope2", "rope3", "rope4"]
        for k, line in enumerate(lines[:4]):
            np.testing.assert_array_equal(line.get_ydata(), p.ropes[k].u[:, c])
    # the vertical force holds the weight, far from zero: no zero line
    # squeezes its curves
    assert fig.axes[2].get_ylim()[0] > 5.0
    assert ["rope1", "rope2", "rope3", "rope4"] == [t for t in texts(fig) if t.startswith("rope")][:4]

    fig = contact_figure(p)
    assert "contact forces" in fig.get_suptitle()
    for c, ax in enumerate(fig.axes):
        for k, line in enumerate(ax.get_lines()[:4]):
            np.testing.assert_array_equal(line.get_ydata(), p.contact[:, k, c])


def test_transport_tensions_mark_the_least_pull(transport):
    p = transport
    fig = tensions_figure(p)
    top, end = fig.axes
    for ax, tension in (
        (top, np.linalg.norm(p.u.reshape(-1, 4, 3), axis=-1)),
        (end, np.linalg.norm(p.contact, axis=-1)),
    ):
        lines = ax.get_lines()
        for k in range(4):
            np.testing.assert_allclose(lines[k].get_ydata(), tension[:, k])
        # the marker sits on the least tension of all ropes and times
        (least,) = [ln for ln in lines if ln.get_label().startswith("least")]
        j, k = np.unravel_index(np.argmin(tension), tension.shape)
        assert least.get_xdata()[0] == pytest.approx(p.t[j])
        assert least.get_ydata()[0] == pytest.approx(tension[j, k])
        assert f"rope{k + 1}" in least.get_label()
    # a rope hangs from its top: the least pull is at the body
    assert end.get_lines()[-1].get_ydata()[0] < top.get_lines()[-1].get_ydata()[0]


def test_transport_stress_has_six_components(transport):
    fig = stress_figure(transport)
    labels = [ln.get_label() for ax in fig.axes for ln in ax.get_lines()]
    assert labels == [f"Λ$_{{{c}}}$" for c in ("11", "22", "33", "12", "13", "23")]
    data = np.array([ln.get_ydata() for ax in fig.axes for ln in ax.get_lines()]).T
    np.testing.assert_array_equal(data, transport.stress)
    # a constant, all-zero shear panel still gets a readable range
    lo, hi = fig.axes[1].get_ylim()
    assert hi - lo > 0.05


def test_transport_snapshots_draw_boxes_and_ropes(transport):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    p = transport
    fig = snapshots_figure(p, count=4)
    ax = fig.axes[0]
    assert ax.name == "3d"
    assert "4 configurations" in fig.get_suptitle()
    (boxes,) = [c for c in ax.collections if isinstance(c, Line3DCollection)]
    segments = np.array(boxes._segments3d)
    assert segments.shape == (4 * 12, 2, 3)
    idx = np.rint(np.linspace(0, p.t.size - 1, 4)).astype(int)
    # each box: edges of the body's side lengths along its directors,
    # around the centre
    for n, j in enumerate(idx):
        box = segments[12 * n : 12 * (n + 1)]
        edge = box[:, 1] - box[:, 0]
        lengths = np.sort(np.linalg.norm(edge, axis=1))
        np.testing.assert_allclose(lengths, np.repeat(np.sort(p.body.box), 4))
        np.testing.assert_allclose(box.reshape(-1, 3).mean(axis=0), p.pose[j, :3], atol=1e-12)
        directors = p.pose[j, 3:].reshape(3, 3)
        cosines = np.abs(edge @ directors.T) / np.linalg.norm(edge, axis=1)[:, None]
        np.testing.assert_allclose(np.sort(cosines, axis=1)[:, -1], 1.0)
    # the four ropes at the same times, ending at the attachment points
    # (up to the servo error of the coarse rope mesh)
    rope_lines = [ln for ln in ax.get_lines() if len(ln.get_data_3d()[0]) == p.ropes[0].s.size]
    assert len(rope_lines) == 4 * 4
    drawn = np.array([ln.get_data_3d() for ln in rope_lines])
    np.testing.assert_array_equal(drawn, np.concatenate([r.x[idx].transpose(0, 2, 1) for r in p.ropes]))
    expected = p.body.attachment_points(p.pose[idx]).transpose(1, 0, 2)
    np.testing.assert_allclose(drawn[:, :, -1], expected.reshape(-1, 3), atol=1e-2)
    assert "prescribed path of the centre x̄" in texts(fig)

    # a body given by its inertia: the box around the attachment points
    no_box = types.SimpleNamespace(
        **{k: getattr(p, k) for k in ("kind", "scene_name", "t", "pose", "contact", "stress", "ropes")}
    )
    no_box.body = types.SimpleNamespace(attachments=p.body.attachments, box=None)
    fig = snapshots_figure(no_box, count=2)
    (boxes,) = [c for c in fig.axes[0].collections if isinstance(c, Line3DCollection)]
    corners = np.array(boxes._segments3d).reshape(-1, 3)
    np.testing.assert_allclose(
        np.unique(np.round(corners[: corners.shape[0] // 2] - p.pose[0, :3], 9), axis=0),
        [[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)],
    )


def test_transport_refuses_bad_input(transport, tmp_path):
    with pytest.raises(ValueError, match="plan.kind"):
        stretch_figure(transport)
    with pytest.raises(ValueError, match="kind"):
        figure_size("stretch", 3, "transport")
    with pytest.raises(ValueError, match="spatial"):
        figure_size("actuation", 2, "transport")
    bad = types.SimpleNamespace(
        **{k: getattr(transport, k) for k in ("kind", "scene_name", "t", "pose", "contact", "stress", "body")}
    )
    bad.ropes = transport.ropes[:3]
    with pytest.raises(ValueError, match="4 rope plans"):
        write_plots(bad, tmp_path)
    bad.ropes = transport.ropes
    bad.contact = transport.contact[:, :3]
    with pytest.raises(ValueError, match="plan.contact"):
        write_plots(bad, tmp_path)
    # checked before anything is written
    assert list(tmp_path.iterdir()) == []


# -------------------------------------------------------------------- arm

ARM_NAMES = (
    "torques.png",
    "joint_angles.png",
    "arm_snapshots.png",
    "beam_actuation.png",
    "beam_snapshots.png",
    "beam_stretch.png",
)
ARM_KINDS = (
    ("torques", "arm"),
    ("joint_angles", "arm"),
    ("snapshots", "arm"),
    ("actuation", "beam"),
    ("snapshots", "beam"),
    ("stretch", "beam"),
)


@pytest.fixture(scope="module")
def arm():
    """The arm of Sec. 5.2 on a small mesh (4 beam elements, 30 steps,
    planned in about 0.1 s)."""
    from ffcontrol.arm import plan_arm
    from ffcontrol.arm_problem import from_scene

    return plan_arm(from_scene(load_scene(EXAMPLES / "ex5_arm.toml", ["beam.elements=4", "time.elements=30"])))


@pytest.mark.slow
def test_arm_write_plots_creates_six_valid_pngs(tmp_path, arm):
    assert arm.kind == "arm" and arm.verification is None
    paths = write_plots(arm, tmp_path, snapshots=5)
    assert paths == [tmp_path / name for name in ARM_NAMES]
    assert sorted(f.name for f in tmp_path.iterdir()) == sorted(ARM_NAMES)
    for path, (kind, body) in zip(paths, ARM_KINDS):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        check_png(path, kind, 2, body=body)


def test_arm_torques_are_the_plans_with_convention_and_window(arm):
    from ffcontrol.viz.arm_figures import torques_figure

    fig = torques_figure(arm)
    # reached through the generic actuation figure as well
    assert actuation_figure(arm).get_suptitle() == fig.get_suptitle()
    assert "distal body, counter-clockwise positive" in fig.get_suptitle()
    (ax,) = fig.axes
    assert ax.get_ylabel() == "motor torque m [N m]"
    assert ax.get_xlabel() == "time t [s]"
    lines = ax.get_lines()
    for k, name in enumerate(arm.u_names):
        assert lines[k].get_label().startswith(f"{name}: ")
        np.testing.assert_array_equal(lines[k].get_ydata(), arm.u[:, k])
    # the motion window of the tool is dashed, the phases of the beam's
    # wave travel before and after it shaded
    window = [ln.get_xdata()[0] for ln in lines if ln.get_linestyle() == "--"]
    assert window == list(arm.beam.motion_window)
    labels = texts(fig)
    assert {"pre-actuation", "post-actuation", "motion window of P"} <= set(labels)


def test_arm_joint_angles_are_the_plans(arm):
    from ffcontrol.viz.arm_figures import joint_angles_figure

    fig = joint_angles_figure(arm)
    angles, rates = fig.axes[:2]
    assert angles.get_ylabel() == "joint angle q [rad]"
    assert rates.get_ylabel() == "joint rate dq/dt [rad/s]"
    for ax, values in ((angles, arm.q), (rates, arm.qd)):
        for k in range(3):
            np.testing.assert_array_equal(ax.get_lines()[k].get_ydata(), values[:, k])
    assert "[deg]" in texts(fig)


def test_arm_snapshots_draw_links_beam_and_paths(arm):
    from ffcontrol.viz.arm_figures import arm_snapshots_figure

    fig = snapshots_figure(arm, count=5)
    ax = fig.axes[0]
    assert ax.get_aspect() == 1.0
    assert "5 configurations" in fig.get_suptitle()
    lines = ax.get_lines()
    links = [ln for ln in lines if ln.get_linewidth() == 5.0]
    assert len(links) == 5
    drawn = np.array([ln.get_xydata() for ln in links])  # (5, 3, 2)
    # each configuration is the plan's A-B-C at one time node, the first
    # at rest where the motion starts, the last where it has arrived
    idx = [int(np.flatnonzero(np.all(np.isclose(arm.joints, d), axis=(1, 2)))[0]) for d in drawn]
    assert idx == sorted(idx) and len(set(idx)) == 5
    # (up to the creep of the space-time solution while the arm rests)
    np.testing.assert_allclose(drawn[0], arm.joints[0], atol=1e-3)
    np.testing.assert_allclose(drawn[-1], arm.joints[-1], atol=1e-3)
    lo, hi = arm.beam.motion_window
    assert arm.t[idx[0]] <= lo and arm.t[idx[-1]] >= hi - 0.5
    # the beam of each configuration runs from C to the tool P
    beams = [ln for ln in lines if ln.get_linewidth() == 1.8]
    for k, ln in zip(idx, beams):
        np.testing.assert_array_equal(ln.get_xydata(), arm.beam.x[k, :, :2])
        np.testing.assert_allclose(ln.get_xydata()[0], arm.joints[k, 2], atol=1e-12)
    by_label = {ln.get_label(): ln for ln in lines}
    np.testing.assert_array_equal(by_label["prescribed tool path γ of P"].get_xydata(), arm.gamma[:, :2])
    np.testing.assert_array_equal(by_label["path of C"].get_xydata(), arm.joints[:, 2])
    # the time of each configuration is written next to its tool
    assert [f"{arm.t[k]:.3g} s" for k in idx] == [t for t in texts(fig) if t.endswith(" s") and t[0].isdigit()]
    assert not any("simulated" in t for t in texts(fig))

    # a verified plan: the simulated tool path drawn over the prescribed
    offset = np.array([0.01, -0.02])
    verified = types.SimpleNamespace(
        **{
            k: getattr(arm, k)
            for k in ("kind", "name", "scene_name", "t", "u", "u_names", "q", "qd", "joints", "gamma", "beam")
        }
    )
    verified.verification = types.SimpleNamespace(
        simulated=arm.gamma[:, :2] + offset, error=np.full(arm.t.size, np.hypot(*offset))
    )
    fig = arm_snapshots_figure(verified, count=3)
    (sim,) = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("simulated tool path")]
    np.testing.assert_array_equal(sim.get_xydata(), arm.gamma[:, :2] + offset)
    assert "max error 0.022 m" in sim.get_label()


def test_arm_refuses_bad_input(arm, tmp_path):
    with pytest.raises(ValueError, match="plan.kind"):
        stretch_figure(arm)
    with pytest.raises(ValueError, match="kind"):
        figure_size("stretch", 2, "arm")
    with pytest.raises(ValueError, match="planar"):
        figure_size("torques", 3, "arm")
    bad = types.SimpleNamespace(
        **{k: getattr(arm, k) for k in ("kind", "name", "scene_name", "t", "u", "u_names", "q", "qd", "gamma", "beam")}
    )
    bad.joints = arm.joints[:, :2]
    with pytest.raises(ValueError, match="plan.joints"):
        write_plots(bad, tmp_path)
    bad.joints = arm.joints
    bad.beam = types.SimpleNamespace(
        **{k: getattr(arm.beam, k) for k in ("kind", "name", "scene_name", "s", "x", "u", "gamma", "stretch")}
    )
    bad.beam.t = arm.t + 1.0
    with pytest.raises(ValueError, match="time grid"):
        write_plots(bad, tmp_path)
    # checked before anything is written
    assert list(tmp_path.iterdir()) == []
