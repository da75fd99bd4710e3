"""The spatial beam's animation page (ffcontrol.viz.beam3d_page): a self-contained file, captioned with its
scales, whose scene drawn in headless Chromium is the plan's centre line and cross-section frames.

Two browser runs only (software WebGL is slow here): a screenshot at a small window, and a DOM dump of the
page with a probe that scrubs the animation and reads the scene back."""

import json
import re
import stat
import types
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from ffcontrol import load_scene, plan
from ffcontrol.viz.animation import animation_html
from ffcontrol.viz.beam3d_page import MAX_SECTIONS, frame_nodes, quaternion_of_rotation_vector
from ffcontrol.viz.geometry import matrix
from flexible.models.beam3d import rotation_matrix

from browser import body_data, run_chromium

# The spatial maneuver (it moves in x, y, z and turns 1.2 rad about a tilted axis, a 0.2 kg end body) on a
# small mesh: 8 x 32 elements, planned in about a second
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SETS = ["beam.elements=8", "time.elements=32"]
FPS = 30.0


@pytest.fixture(scope="module")
def spatial():
    return plan(load_scene(EXAMPLES / "beam3d_spatial.toml", SETS))


@pytest.fixture(scope="module")
def page(spatial, tmp_path_factory):
    # through the result folder, as `ffcontrol plan --animate` writes it: the kind names its page
    out = tmp_path_factory.mktemp("beam3d_page") / "result"
    written = spatial.write(out, animate=True)
    assert out / "animation.html" in written
    return out / "animation.html"


def _at(p, t, values):
    """``values`` (first axis the plan's time) linearly interpolated at ``t``, as the page resamples."""
    i = min(max(np.searchsorted(p.t, t, side="right") - 1, 0), p.t.size - 2)
    w = (t - p.t[i]) / (p.t[i + 1] - p.t[i])
    return (1 - w) * values[i] + w * values[i + 1]


def test_quaternions_of_rotation_vectors_are_the_rotations():
    """Every rotation vector below a full turn (and the zero one, and a tiny one) gives R = exp(psi x), and a
    rotation vector moving across half a turn and on to near a full turn gives quaternions without a jump."""
    rng = np.random.default_rng(5)
    psi = np.vstack([rng.normal(size=(30, 3)), [[0.0, 0.0, 0.0], [1e-9, -2e-9, 0.0], [0.0, 3.0, 4.0]]])
    q = quaternion_of_rotation_vector(psi)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    for qk, pk in zip(q, psi):
        np.testing.assert_allclose(matrix(qk, np.zeros(3))[:3, :3], rotation_matrix(pk), atol=1e-13)
    path = np.linspace(0.0, 1.95 * np.pi, 200)[:, None] * np.array([1.0, -2.0, 2.0]) / 3.0
    q = quaternion_of_rotation_vector(path)
    assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0.99)


def test_frames_are_drawn_at_both_ends_and_at_most_twelve_nodes():
    for n in (2, 5, 12, 13, 21, 101):
        nodes = frame_nodes(n)
        assert nodes[0] == 0 and nodes[-1] == n - 1
        assert len(nodes) == min(n, MAX_SECTIONS) and np.all(np.diff(nodes) > 0)


def test_page_is_self_contained_and_captioned(spatial, page):
    text = page.read_text(encoding="utf-8")
    assert page.stat().st_size < 5 * 1024 * 1024
    assert stat.S_IMODE(page.stat().st_mode) == 0o644
    assert not re.search(r"<(script|link|img|iframe)\b[^>]*\b(src|href)\s*=", text, re.I)
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", text, re.I)
    assert text.count("<script") == text.count("</script>") == 3
    assert "<h1>beam3d_spatial</h1>" in text
    assert "spatial beam &lsquo;beam&rsquo;, 8 elements, frames at 9 nodes; end body 0.2 kg" in text
    assert "enforced at s = L: x, y, z, psi_x, psi_y, psi_z; actuated at s = 0: fx, fy, fz, mx, my, mz" in text
    # each arrow on its own scale: a quarter of the scene size at the peak over the frames
    grid = np.linspace(spatial.t[0], spatial.t[-1], int(round((spatial.t[-1] - spatial.t[0]) * FPS)) + 1)
    u = np.array([_at(spatial, t, spatial.u) for t in grid])
    f_max, m_max = (np.linalg.norm(u[:, c], axis=1).max() for c in (slice(0, 3), slice(3, 6)))
    assert f"|f| &le; {f_max:.3g} N" in text and f"|m| &le; {m_max:.3g} N m" in text
    scales = re.search(r"arrow ([\d.e+-]+) m/N, .*right-hand rule \(([\d.e+-]+) m/\(N m\)", text)
    assert float(scales[1]) * f_max == pytest.approx(float(scales[2]) * m_max, rel=2e-3)
    for shape in ("director d3", "prescribed path &gamma; of s = L", "prescribed frame of s = L", "end body"):
        assert shape in text


def test_invalid_plans_are_refused(spatial):
    fields = ("kind", "name", "scene_name", "t", "x", "u", "gamma", "end_mass", "field_names", "stats")
    good = {k: getattr(spatial, k) for k in fields}

    def bad(**changes):
        return types.SimpleNamespace(**{**good, **changes})

    cases = [
        (bad(x=spatial.x[..., :3]), r"\(x, y, z, psi_x, psi_y, psi_z\) per node"),
        (bad(u=spatial.u[:, :3]), r"plan\.u must have shape"),
        (bad(gamma=spatial.gamma[:-1]), r"plan\.gamma must have shape"),
        (bad(x=spatial.x[:, :1]), "at least two nodes"),
        (bad(end_mass=-0.1), r"plan\.end_mass"),
    ]
    for obj, message in cases:
        with pytest.raises(ValueError, match=message):
            animation_html(obj)
    # a duck-typed plan without statistics is drawn with all of its fields enforced and actuated
    plain = types.SimpleNamespace(**{k: v for k, v in good.items() if k not in ("stats", "field_names")})
    assert "actuated at s = 0: fx, fy, fz, mx, my, mz" in animation_html(plain, fps=2)


def test_round_off_is_not_drawn_as_a_full_arrow():
    """A pure twist needs a moment only: its force is round-off (about 1e-14 N), which its own scale would
    draw a quarter of the scene long in no particular direction; the page leaves it out and says so."""
    from ffcontrol.viz import beam3d_page

    p = plan(load_scene(EXAMPLES / "beam3d_twist.toml", ["beam.elements=4", "time.elements=16"]))
    assert 0 < np.abs(p.u[:, :3]).max() < 1e-9 * np.abs(p.u[:, 3]).max()
    data = beam3d_page.checked(p)
    lowered, facts = beam3d_page.scene(data, 5, 2.0)
    paths = {c.get("path", "") for c in lowered}
    assert not any(path.startswith("/plan/force") for path in paths)
    assert {"/plan/moment/shaft", "/plan/moment/head", "/plan/moment/head2"} <= paths
    assert facts["force_scale"] == 0 and facts["moment_scale"] > 0
    assert "force f: negligible, not drawn (|f| &le; " in beam3d_page.legend(data, facts)


@pytest.mark.slow
def test_page_renders_in_chromium(page, chromium, tmp_path):
    png = tmp_path / "shot.png"
    run_chromium(chromium, tmp_path, page, f"--screenshot={png}", window="640,480", js_errors=True)
    image = imread(png)[..., :3]
    assert image.shape[:2] == (480, 640)
    colours = np.unique((image * 255).round().astype(np.int64).reshape(-1, 3) @ [65536, 256, 1])
    assert image.std() > 0.05 and colours.size > 300, "the screenshot looks blank"
    # the orange centre line and the yellow d2 bars are in the view (the caption at the bottom, with the
    # legend in the same colours, left out)
    r, g, b = (image[:-120, :, k] for k in range(3))
    beam = (r > 0.7) & (g > 0.2) & (g < 0.75) & (b < 0.35)
    d2 = (r > 0.85) & (g > 0.75) & (b < 0.55)
    assert beam.sum() > 80, f"beam hardly visible ({beam.sum()} orange pixels)"
    assert d2.sum() > 20, f"cross-section frames hardly visible ({d2.sum()} yellow pixels)"


_PROBE = """<script>
window.addEventListener("load", function () {
  setTimeout(function () {
    var THREE = MeshCat.THREE, a = viewer.animator;
    a.pause();
    a.seek(%(tau)r);
    function node(path) { return viewer.scene_tree.find(path).object; }
    function along(o, x, y, z) { return new THREE.Vector3(x, y, z).applyQuaternion(o.quaternion).toArray(); }
    function children(path) {
      var n = viewer.scene_tree.find(path);
      return Object.keys(n.children).sort().map(function (k) { return n.children[k].object; });
    }
    // a child's centre in the plan's frame: turned and moved with its group
    function centre(group, name) {
      var o = viewer.scene_tree.find(group).children[name].object;
      var g = node(group);
      return o.position.clone().applyQuaternion(g.quaternion).add(g.position).toArray();
    }
    function pose(o) { return [o.position.toArray(), along(o, 1, 0, 0), along(o, 0, 1, 0), along(o, 0, 0, 1)]; }
    function arrow(path) {
      var head = node(path.concat(["head"])), cone = node(path.concat(["head", "<object>"]));
      var length = node(path.concat(["shaft"])).scale.y + cone.geometry.parameters.height * head.scale.y;
      return [node(path).position.toArray(), along(node(path), 0, 1, 0), length];
    }
    var ends = children(["plan", "beam"]).map(function (o) {
      var h = new THREE.Vector3(0, 1, 0).applyQuaternion(o.quaternion).multiplyScalar(0.5 * o.scale.y);
      return [o.position.clone().sub(h).toArray(), o.position.clone().add(h).toArray()];
    });
    var names = Object.keys(viewer.scene_tree.find(["plan", "frames"]).children).sort();
    var frames = names.map(function (k) {
      var path = ["plan", "frames", k];
      return pose(node(path)).concat([centre(path, "d2"), centre(path, "d3")]);
    });
    var probe = {
      time: a.time, ends: ends, names: names, frames: frames,
      mass: pose(node(["plan", "end_mass"])), target: pose(node(["plan", "gamma", "target"])),
      force: arrow(["plan", "force"]), moment: arrow(["plan", "moment"]),
      second_head: node(["plan", "moment", "head2"]).position.y};
    document.body.dataset.probe = JSON.stringify(probe);
  }, 100);
});
</script>
</body>"""


def test_scrubbed_frame_matches_plan(spatial, page, chromium, tmp_path):
    """Seek the animation mid-maneuver and compare the drawn beam, frames, end body, target and arrows with
    the plan at that time (the rotation matrices from the model's own ``rotation_matrix``)."""
    p = spatial
    span = p.t[-1] - p.t[0]
    frames = int(round(span * FPS)) + 1
    k = frames // 2  # t = 2 s: mid-maneuver, the tip turned by about half its 1.2 rad
    probe = tmp_path / "probe.html"
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", _PROBE % {"tau": k / FPS}), encoding="utf-8")
    data = body_data(run_chromium(chromium, tmp_path, probe, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    assert data.get("ready") == "1", f"viewer did not get ready: {data}"
    assert int(data.get("frames", "0")) > 0, "no animation frame was rendered"
    got = json.loads(data["probe"])

    t = p.t[0] + span * k / (frames - 1)
    fields = _at(p, t, p.x)  # (n_s + 1, 6)
    x, R = fields[:, :3], rotation_matrix(fields[:, 3:])
    size = np.linalg.norm(np.ptp(np.concatenate([p.x[..., :3].reshape(-1, 3), p.gamma[:, :3]]), axis=0))
    tol = 1e-4 * size
    assert np.abs(fields[-1, 3:]).max() > 0.2, "pick a frame where the tip has turned"

    ends = np.array(got["ends"])
    assert ends.shape == (x.shape[0] - 1, 2, 3)
    np.testing.assert_allclose(ends[:, 0], x[:-1], atol=tol)
    np.testing.assert_allclose(ends[:, 1], x[1:], atol=tol)

    # 9 nodes: a frame on every one, its axes the directors d1, d2, d3 (the columns of R), the d2 and d3 bars
    # reaching out from the node along +d2 and +d3
    assert got["names"] == [f"n{j:03d}" for j in range(9)]
    for j, (at, d1, d2, d3, bar2, bar3) in enumerate(got["frames"]):
        np.testing.assert_allclose(at, x[j], atol=tol)
        np.testing.assert_allclose(np.array([d1, d2, d3]).T, R[j], atol=1e-4)
        for bar, d in ((bar2, d2), (bar3, d3)):
            out = np.subtract(bar, at)
            np.testing.assert_allclose(out / np.linalg.norm(out), d, atol=1e-4)

    # the end body turns with the tip; the target is the prescribed tip pose
    np.testing.assert_allclose(got["mass"][0], x[-1], atol=tol)
    np.testing.assert_allclose(np.array(got["mass"][1:]).T, R[-1], atol=1e-4)
    gamma = _at(p, t, p.gamma)
    np.testing.assert_allclose(got["target"][0], gamma[:3], atol=tol)
    np.testing.assert_allclose(np.array(got["target"][1:]).T, rotation_matrix(gamma[3:]), atol=1e-4)

    # force and moment at s = 0 along their vectors, each scaled by its own peak over the frames
    grid = np.linspace(p.t[0], p.t[-1], frames)
    u_frames = np.array([_at(p, tk, p.u) for tk in grid])
    u = _at(p, t, p.u)
    lengths = []
    for (at, direction, length), c in ((got["force"], slice(0, 3)), (got["moment"], slice(3, 6))):
        vec = u[c]
        np.testing.assert_allclose(at, x[0], atol=tol)
        np.testing.assert_allclose(direction, vec / np.linalg.norm(vec), atol=1e-4)
        lengths.append(length / (np.linalg.norm(vec) / np.linalg.norm(u_frames[:, c], axis=1).max()))
        assert 0.05 * size < length < 0.3 * size
    assert lengths[0] == pytest.approx(lengths[1], rel=1e-4)
    # the moment's second head sits below its first: within the arrow, past the middle
    assert 0.5 * got["moment"][2] < got["second_head"] < got["moment"][2]
