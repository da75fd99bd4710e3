"""Tests of the self-contained meshcat animation page (ffcontrol.viz.animation).

The page is rendered in headless Chromium (SwiftShader WebGL).  Without
``chromium`` on PATH the browser tests are skipped with the install hint;
CI sets ``FFCONTROL_REQUIRE_BROWSER=1``, under which they fail instead, since
a skipped test there would hide that the page was never rendered
(tests/conftest.py).
"""

import json
import re
import stat
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from ffcontrol import load_scene, plan
from ffcontrol.cascade import plan_transport
from ffcontrol.transport_problem import from_scene as transport_problem
from ffcontrol.viz.animation import animation_html, write_animation

from browser import body_data, run_chromium

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
MAX_BYTES = 5 * 1024 * 1024

# (example, overrides): a planar string with end mass and a spatial helix
CASES = {
    "ex4_25": ("ex4_25_string_mass", ["rope.elements=10", "time.elements=60"]),
    "ex4_26": ("ex4_26_string_helix", ["rope.elements=8", "time.elements=60"]),
}


@pytest.fixture(scope="module")
def plans():
    return {key: plan(load_scene(EXAMPLES / f"{stem}.toml", overrides)) for key, (stem, overrides) in CASES.items()}


@pytest.fixture(scope="module")
def pages(plans, tmp_path_factory):
    out = tmp_path_factory.mktemp("animation")
    return {key: write_animation(p, out / f"{key}.html") for key, p in plans.items()}


def embedded(a):
    """The page's z-up embedding of d-dimensional points."""
    d = a.shape[-1]
    if d == 3:
        return a
    out = np.zeros(a.shape[:-1] + (3,))
    out[..., 0] = a[..., 0]
    if d == 2:
        out[..., 2] = a[..., 1]
    return out


def at_time(p, t, values):
    i = min(max(np.searchsorted(p.t, t, side="right") - 1, 0), p.t.size - 2)
    w = (t - p.t[i]) / (p.t[i + 1] - p.t[i])
    return (1 - w) * values[i] + w * values[i + 1]


# ------------------------------------------------------------ the file


@pytest.mark.parametrize("key", CASES)
def test_page_is_self_contained(pages, key):
    page = pages[key]
    text = page.read_text(encoding="utf-8")
    assert page.stat().st_size < MAX_BYTES
    # nothing is loaded from elsewhere: no external scripts, styles or frames
    assert not re.search(r"<(script|link|img|iframe)\b[^>]*\b(src|href)\s*=", text, re.I)
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", text, re.I)
    assert "new MeshCat.Viewer(" in text
    assert text.count("<script") == text.count("</script>") == 3
    # written atomically with ordinary permissions, no temporary file left over
    assert [f.name for f in page.parent.iterdir() if f.name.startswith(".")] == []
    assert stat.S_IMODE(page.stat().st_mode) == 0o644


def test_title_and_options(plans):
    p = plans["ex4_25"]
    text = animation_html(p, fps=10, duration=2.0, title="My <rope>")
    assert "My &lt;rope&gt;" in text and "<rope>" not in text
    assert "applied force u = &minus;n(0,t)" in text
    assert "end mass 1 kg" in text
    # 2 s at 10 fps: 21 frames, each showing 4 s / 2 s of plan time per second
    assert "0.0 + 2.0 * viewer.animator.time" in text


def test_write_replaces_existing_file(plans, tmp_path):
    target = tmp_path / "anim.html"
    target.write_text("old")
    assert write_animation(plans["ex4_25"], target, fps=5) == target
    assert target.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert sorted(f.name for f in tmp_path.iterdir()) == ["anim.html"]


def test_invalid_plans_are_refused(plans):
    p = plans["ex4_25"]
    good = {k: getattr(p, k) for k in ("name", "scene_name", "t", "x", "u", "gamma", "end_mass")}

    def bad(**changes):
        return types.SimpleNamespace(**{**good, **changes})

    x_nan = p.x.copy()
    x_nan[3, 2, 0] = np.nan
    t_back = p.t.copy()
    t_back[5] = t_back[4]
    cases = [
        (bad(x=p.x[:, :, :1].repeat(4, axis=2)), r"plan\.x .*1, 2 or 3"),
        (bad(x=x_nan), r"plan\.x contains non-finite"),
        (bad(u=p.u[:-1]), r"plan\.u must have shape"),
        (bad(gamma=p.gamma[:, :1]), r"plan\.gamma must have shape"),
        (bad(x=p.x[:-1]), r"plan\.x has \d+ time levels"),
        (bad(t=t_back), r"plan\.t must be strictly increasing"),
        (bad(t=p.t[:, None]), r"plan\.t must have 1 dimensions"),
        (bad(end_mass=-1.0), r"plan\.end_mass"),
        (types.SimpleNamespace(**{k: v for k, v in good.items() if k != "u"}), r"attribute 'u'"),
    ]
    for obj, message in cases:
        with pytest.raises(ValueError, match=message):
            animation_html(obj)
    for kw, message in [
        ({"fps": 0}, "fps"),
        ({"fps": float("nan")}, "fps"),
        ({"duration": -1.0}, "duration"),
        ({"fps": 1e4, "duration": 10.0}, "frames"),
    ]:
        with pytest.raises(ValueError, match=message):
            animation_html(p, **kw)


def test_import_does_not_load_meshcat(tmp_path):
    # run outside the checkout, so that it is the installed package that is imported
    code = "import sys, ffcontrol, ffcontrol.viz.animation; sys.exit('meshcat' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], cwd=tmp_path, timeout=60).returncode == 0


# --------------------------------------------------------- the browser


@pytest.mark.parametrize("key", CASES)
@pytest.mark.slow
def test_page_renders_in_chromium(pages, chromium, tmp_path, key):
    page = pages[key]
    data = body_data(run_chromium(chromium, tmp_path, page, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    assert data.get("ready") == "1", f"viewer did not get ready: {data}"
    assert int(data.get("frames", "0")) > 0, "no animation frame was rendered"

    png = tmp_path / "shot.png"
    run_chromium(chromium, tmp_path, page, f"--screenshot={png}")
    image = imread(png)[..., :3]
    colours = np.unique((image * 255).round().astype(np.int64).reshape(-1, 3) @ [65536, 256, 1])
    assert image.std() > 0.05 and colours.size > 500, "the screenshot looks blank"
    # the orange rope and the red force arrow are in the view (the caption at
    # the bottom, with the legend in the same colours, is left out)
    r, g, b = (image[:-100, :, k] for k in range(3))
    rope = (r > 0.7) & (g > 0.2) & (g < 0.75) & (b < 0.35)
    arrow = (r > 0.6) & (g < 0.2) & (b < 0.2)
    assert rope.sum() > 200, f"rope hardly visible ({rope.sum()} orange pixels)"
    assert arrow.sum() > 50, f"force arrow hardly visible ({arrow.sum()} red pixels)"


_PROBE = """<script>
window.addEventListener("load", function () {
  setTimeout(function () {
    var THREE = MeshCat.THREE, a = viewer.animator;
    a.pause();
    a.seek(%(tau)r);
    function node(path) { return viewer.scene_tree.find(path).object; }
    function axis(o) { return new THREE.Vector3(0, 1, 0).applyQuaternion(o.quaternion); }
    var rope = viewer.scene_tree.find(["plan", "rope"]), ends = [];
    Object.keys(rope.children).sort().forEach(function (k) {
      var o = rope.children[k].object, h = axis(o).multiplyScalar(0.5 * o.scale.y);
      ends.push([o.position.clone().sub(h).toArray(), o.position.clone().add(h).toArray()]);
    });
    var force = node(["plan", "force"]), shaft = node(["plan", "force", "shaft"]);
    document.body.dataset.probe = JSON.stringify({
      time: a.time, ends: ends,
      mass: node(["plan", "end_mass"]).position.toArray(),
      force_at: force.position.toArray(), force_dir: axis(force).toArray(),
      shaft: shaft.scale.y});
  }, 100);
});
</script>
</body>"""


@pytest.mark.parametrize("key", CASES)
def test_scrubbed_frame_matches_plan(plans, pages, chromium, tmp_path, key):
    """Seek the animation in the browser and compare the drawn rope with the plan."""
    p, page = plans[key], pages[key]
    fps = 30.0
    span = p.t[-1] - p.t[0]
    frames = int(round(span * fps)) + 1
    k = (2 * frames) // 3  # mid-motion, on a key frame
    tau = k / fps
    probe = tmp_path / "probe.html"
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", _PROBE % {"tau": tau}), encoding="utf-8")
    data = body_data(run_chromium(chromium, tmp_path, probe, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    got = json.loads(data["probe"])

    t = p.t[0] + span * k / (frames - 1)
    x = embedded(at_time(p, t, p.x))
    size = np.linalg.norm(np.ptp(embedded(p.x).reshape(-1, 3), axis=0))
    ends = np.array(got["ends"])
    assert ends.shape == (x.shape[0] - 1, 2, 3)
    tol = 1e-4 * size
    np.testing.assert_allclose(ends[:, 0], x[:-1], atol=tol)
    np.testing.assert_allclose(ends[:, 1], x[1:], atol=tol)
    np.testing.assert_allclose(got["mass"], x[-1], atol=tol)
    u = embedded(at_time(p, t, p.u))
    np.testing.assert_allclose(got["force_at"], x[0], atol=tol)
    np.testing.assert_allclose(got["force_dir"], u / np.linalg.norm(u), atol=1e-4)
    assert got["shaft"] > 0


# ----------------------------------------------------------------- beams

# Ex. 4.29 as given (10 x 50 elements, quarter circle, all of x, y, theta
# enforced and fx, fy, m actuated), and with a rigid end body
BEAM = EXAMPLES / "ex4_29_beam_circle.toml"
BEAM_CASES = {"plain": [], "mass": ["beam.end.mass=0.5", "beam.end.inertia=0.05"]}


@pytest.fixture(scope="module")
def beam_plans():
    return {key: plan(load_scene(BEAM, overrides)) for key, overrides in BEAM_CASES.items()}


@pytest.fixture(scope="module")
def beam_pages(beam_plans, tmp_path_factory):
    out = tmp_path_factory.mktemp("beam_animation")
    return {key: write_animation(p, out / f"{key}.html") for key, p in beam_plans.items()}


def test_beam_page_is_self_contained(beam_pages):
    page = beam_pages["plain"]
    text = page.read_text(encoding="utf-8")
    assert page.stat().st_size < MAX_BYTES
    assert not re.search(r"<(script|link|img|iframe)\b[^>]*\b(src|href)\s*=", text, re.I)
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", text, re.I)
    assert text.count("<script") == text.count("</script>") == 3
    assert stat.S_IMODE(page.stat().st_mode) == 0o644
    assert "applied force u and torque m" in text
    assert "planar beam &lsquo;beam&rsquo;, 10 elements; end body none" in text
    assert "ring around s = 0" in text and "counter-clockwise: m &gt; 0" in text
    assert "prescribed orientation of s = L" in text
    assert "end body 0.5 kg" in beam_pages["mass"].read_text(encoding="utf-8")


def test_beam_caption_follows_servo_and_actuation(beam_plans):
    p = beam_plans["plain"]
    fields = ("name", "scene_name", "t", "x", "u", "gamma", "end_mass", "kind")
    partial = types.SimpleNamespace(**{k: getattr(p, k) for k in fields})
    partial.u = p.u.copy()
    partial.u[:, 2] = 0.0
    partial.stats = {"servo": ["x", "y"], "actuation": ["fx", "fy"]}
    text = animation_html(partial, fps=5)
    assert "torque m = &minus;m(0,t): zero" in text
    assert "prescribed orientation" not in text
    assert "enforced at s = L: x, y; actuated: fx, fy" in text
    # kinds are checked, and a beam needs (x, y, theta) per node
    with pytest.raises(ValueError, match=r"plan\.kind"):
        animation_html(types.SimpleNamespace(**{**vars(partial), "kind": "shell"}))
    with pytest.raises(ValueError, match="theta"):
        animation_html(
            types.SimpleNamespace(**{**vars(partial), "x": p.x[..., :2], "u": p.u[:, :2], "gamma": p.gamma[:, :2]})
        )


@pytest.mark.slow
def test_beam_page_renders_in_chromium(beam_pages, chromium, tmp_path):
    page = beam_pages["plain"]
    data = body_data(run_chromium(chromium, tmp_path, page, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    assert data.get("ready") == "1", f"viewer did not get ready: {data}"
    assert int(data.get("frames", "0")) > 0, "no animation frame was rendered"

    png = tmp_path / "shot.png"
    run_chromium(chromium, tmp_path, page, f"--screenshot={png}")
    image = imread(png)[..., :3]
    colours = np.unique((image * 255).round().astype(np.int64).reshape(-1, 3) @ [65536, 256, 1])
    assert image.std() > 0.05 and colours.size > 500, "the screenshot looks blank"
    # the orange centre line and the yellow directors are in the view (the
    # caption at the bottom, with the legend in the same colours, left out)
    r, g, b = (image[:-100, :, k] for k in range(3))
    beam = (r > 0.7) & (g > 0.2) & (g < 0.75) & (b < 0.35)
    directors = (r > 0.85) & (g > 0.75) & (b < 0.55)
    assert beam.sum() > 200, f"beam hardly visible ({beam.sum()} orange pixels)"
    assert directors.sum() > 200, f"directors hardly visible ({directors.sum()} yellow pixels)"


_BEAM_PROBE = """<script>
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
    var ends = children(["plan", "beam"]).map(function (o) {
      var h = new THREE.Vector3(0, 1, 0).applyQuaternion(o.quaternion).multiplyScalar(0.5 * o.scale.y);
      return [o.position.clone().sub(h).toArray(), o.position.clone().add(h).toArray()];
    });
    var directors = children(["plan", "directors"]).map(function (o) {
      return [o.position.toArray(), along(o, 0, 0, 1)];
    });
    var mass = node(["plan", "end_mass"]), target = node(["plan", "gamma", "orientation"]);
    var force = node(["plan", "force"]), torque = node(["plan", "torque"]);
    var ring = node(["plan", "torque", "ring", "<object>"]);
    var probe = {
      ends: ends, directors: directors,
      mass: [mass.position.toArray(), along(mass, 0, 0, 1)],
      target: [target.position.toArray(), along(target, 0, 0, 1)],
      force_at: force.position.toArray(), force_dir: along(force, 0, 1, 0),
      torque_at: torque.position.toArray(), torque_scale: torque.scale.toArray(),
      torque_gap: along(torque, 1, 0, 0), torque_normal: along(torque, 0, 1, 0),
      ring: [ring.geometry.type, ring.geometry.parameters.arc]};
    a.seek(%(tau_other)r);
    probe.other_normal = along(torque, 0, 1, 0);
    document.body.dataset.probe = JSON.stringify(probe);
  }, 100);
});
</script>
</body>"""


def test_beam_scrubbed_frame_matches_plan(beam_plans, beam_pages, chromium, tmp_path):
    """Seek the beam animation in the browser and compare what is drawn with the plan."""
    p, page = beam_plans["mass"], beam_pages["mass"]
    fps = 30.0
    span = p.t[-1] - p.t[0]
    frames = int(round(span * fps)) + 1
    k = (2 * frames) // 3  # end of the motion, on a key frame
    k_other = frames // 3  # its start, where m has the other sign
    probe = tmp_path / "probe.html"
    probe.write_text(
        page.read_text(encoding="utf-8").replace("</body>", _BEAM_PROBE % {"tau": k / fps, "tau_other": k_other / fps}),
        encoding="utf-8",
    )
    data = body_data(run_chromium(chromium, tmp_path, probe, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    got = json.loads(data["probe"])

    t = p.t[0] + span * k / (frames - 1)
    pose = at_time(p, t, p.x)  # (n_s + 1, 3): x, y, theta
    x, theta = embedded(pose[:, :2]), pose[:, 2]
    size = np.linalg.norm(np.ptp(embedded(p.x[..., :2]).reshape(-1, 3), axis=0))
    tol = 1e-4 * size

    def d1(angle):  # cross-section director, embedded
        return np.stack([-np.sin(angle), np.zeros_like(angle), np.cos(angle)], axis=-1)

    ends = np.array(got["ends"])
    assert ends.shape == (x.shape[0] - 1, 2, 3)
    np.testing.assert_allclose(ends[:, 0], x[:-1], atol=tol)
    np.testing.assert_allclose(ends[:, 1], x[1:], atol=tol)
    # 11 nodes: a director on every one, turned with theta
    directors = np.array(got["directors"])
    np.testing.assert_allclose(directors[:, 0], x, atol=tol)
    np.testing.assert_allclose(directors[:, 1], d1(theta), atol=1e-4)
    np.testing.assert_allclose(got["mass"][0], x[-1], atol=tol)
    np.testing.assert_allclose(got["mass"][1], d1(theta[-1]), atol=1e-4)
    gamma = at_time(p, t, p.gamma)
    np.testing.assert_allclose(got["target"][0], embedded(gamma[:2]), atol=tol)
    np.testing.assert_allclose(got["target"][1], d1(gamma[2]), atol=1e-4)

    u = embedded(at_time(p, t, p.u)[:2])
    np.testing.assert_allclose(got["force_at"], x[0], atol=tol)
    np.testing.assert_allclose(got["force_dir"], u / np.linalg.norm(u), atol=1e-4)
    # torque ring: at s = 0, its gap along d3, scaled with |m| relative to
    # the largest |m| over the animation's frames, mirrored (normal along
    # -y instead of +y) for m < 0
    m = at_time(p, t, p.u)[2]
    m_max = np.abs(np.interp(np.linspace(p.t[0], p.t[-1], frames), p.t, p.u[:, 2])).max()
    assert abs(m) > 0.2 * m_max, "pick a frame with a clear torque"
    np.testing.assert_allclose(got["torque_at"], x[0], atol=tol)
    np.testing.assert_allclose(got["torque_scale"], [abs(m) / m_max] * 3, rtol=1e-4)
    np.testing.assert_allclose(got["torque_gap"], [np.cos(theta[0]), 0.0, np.sin(theta[0])], atol=1e-4)
    np.testing.assert_allclose(got["torque_normal"], [0.0, np.sign(m), 0.0], atol=1e-4)
    m_other = at_time(p, p.t[0] + span * k_other / (frames - 1), p.u)[2]
    assert m_other * m < 0
    np.testing.assert_allclose(got["other_normal"], [0.0, np.sign(m_other), 0.0], atol=1e-4)
    assert got["ring"][0] == "TorusGeometry"
    assert got["ring"][1] == pytest.approx(1.5 * np.pi)


# ------------------------------------------------------------- transport

# Ex. 5.3, a cube on four ropes, on a small mesh (5 elements per rope, 60
# steps of 0.2 s, planned in < 0.2 s)
TRANSPORT = (EXAMPLES / "ex5_3_cooperative.toml", ["rope.elements=5", "time.elements=60"])


@pytest.fixture(scope="module")
def transport():
    return plan_transport(transport_problem(load_scene(*TRANSPORT), executor="serial"))


@pytest.fixture(scope="module")
def transport_page(transport, tmp_path_factory):
    return write_animation(transport, tmp_path_factory.mktemp("transport") / "animation.html")


def test_transport_page_is_self_contained(transport_page):
    text = transport_page.read_text(encoding="utf-8")
    assert transport_page.stat().st_size < MAX_BYTES
    assert not re.search(r"<(script|link|img|iframe)\b[^>]*\b(src|href)\s*=", text, re.I)
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", text, re.I)
    assert text.count("<script") == text.count("</script>") == 3
    assert stat.S_IMODE(transport_page.stat().st_mode) == 0o644
    assert "<h1>ex5_3_cooperative</h1>" in text
    assert (
        "cooperative transport: body &lsquo;body&rsquo; (box 2 &times; 2 &times; 2 m, 1 kg) "
        "on 4 ropes of 5 elements each"
    ) in text
    # the caption lists the ropes and gives the force scale
    for k in range(1, 5):
        assert re.search(rf"rope{k} [\d.]+&ndash;[\d.]+ / [\d.]+&ndash;[\d.]+", text)
    assert re.search(r"arrows [\d.]+ m/N", text)
    assert "contact forces n<sup>k</sup> on the body" in text
    assert "prescribed path of the centre" in text


def test_transport_caption_without_contact_arrows_or_box(transport):
    p = transport
    text = animation_html(p, fps=5, contact=False)
    assert "contact forces" not in text
    assert "applied forces u<sup>k</sup> = &minus;n<sup>k</sup>(0,t)" in text
    # a body given by its inertia is drawn as the box around its attachments
    fields = ("kind", "name", "scene_name", "t", "pose", "contact", "ropes")
    no_box = types.SimpleNamespace(**{k: getattr(p, k) for k in fields})
    no_box.body = types.SimpleNamespace(attachments=p.body.attachments, box=None, mass=1.0)
    assert "drawn as the box around its attachment points" in animation_html(no_box, fps=5)
    # shapes and the number of ropes are checked
    with pytest.raises(ValueError, match=r"plan\.ropes must hold 4"):
        animation_html(types.SimpleNamespace(**{**vars(no_box), "ropes": p.ropes[:3]}))
    with pytest.raises(ValueError, match=r"plan\.pose must have shape"):
        animation_html(types.SimpleNamespace(**{**vars(no_box), "pose": p.pose[:, :9]}))
    with pytest.raises(ValueError, match=r"plan\.contact must have shape"):
        animation_html(types.SimpleNamespace(**{**vars(no_box), "contact": p.contact[:-1]}))


@pytest.mark.slow
def test_transport_page_renders_in_chromium(transport_page, chromium, tmp_path):
    data = body_data(run_chromium(chromium, tmp_path, transport_page, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    assert data.get("ready") == "1", f"viewer did not get ready: {data}"
    assert int(data.get("frames", "0")) > 0, "no animation frame was rendered"

    png = tmp_path / "shot.png"
    run_chromium(chromium, tmp_path, transport_page, f"--screenshot={png}")
    image = imread(png)[..., :3]
    colours = np.unique((image * 255).round().astype(np.int64).reshape(-1, 3) @ [65536, 256, 1])
    assert image.std() > 0.05 and colours.size > 500, "the screenshot looks blank"
    # the green box, the orange ropes and the red arrows are in the view (the
    # caption at the bottom, with the legend in the same colours, left out)
    r, g, b = (image[:-150, :, k] for k in range(3))
    box = (g > 0.55) & (g > r + 0.25) & (g > b + 0.1)
    ropes = (r > 0.7) & (g > 0.2) & (g < 0.75) & (b < 0.35)
    arrows = (r > 0.6) & (g < 0.2) & (b < 0.2)
    assert box.sum() > 500, f"body hardly visible ({box.sum()} green pixels)"
    assert ropes.sum() > 800, f"ropes hardly visible ({ropes.sum()} orange pixels)"
    assert arrows.sum() > 200, f"force arrows hardly visible ({arrows.sum()} red pixels)"


_TRANSPORT_PROBE = """<script>
window.addEventListener("load", function () {
  setTimeout(function () {
    var THREE = MeshCat.THREE, a = viewer.animator;
    a.pause();
    a.seek(%(tau)r);
    function node(path) { return viewer.scene_tree.find(path).object; }
    function along(o, x, y, z) { return new THREE.Vector3(x, y, z).applyQuaternion(o.quaternion).toArray(); }
    var probe = {ropes: [], force: [], contact: []};
    for (var k = 1; k <= 4; k++) {
      var rope = viewer.scene_tree.find(["plan", "rope" + k]), ends = [];
      Object.keys(rope.children).sort().forEach(function (key) {
        var o = rope.children[key].object;
        var h = new THREE.Vector3(0, 1, 0).applyQuaternion(o.quaternion).multiplyScalar(0.5 * o.scale.y);
        ends.push([o.position.clone().sub(h).toArray(), o.position.clone().add(h).toArray()]);
      });
      probe.ropes.push(ends);
      [["force", probe.force], ["contact", probe.contact]].forEach(function (f) {
        var o = node(["plan", f[0], "rope" + k]);
        f[1].push([o.position.toArray(), along(o, 0, 1, 0),
                   node(["plan", f[0], "rope" + k, "shaft"]).scale.y]);
      });
    }
    var body = node(["plan", "body"]);
    probe.body = [body.position.toArray(), along(body, 1, 0, 0), along(body, 0, 1, 0),
                  along(body, 0, 0, 1)];
    probe.box = node(["plan", "body", "box", "solid", "<object>"]).geometry.parameters;
    document.body.dataset.probe = JSON.stringify(probe);
  }, 100);
});
</script>
</body>"""


@pytest.mark.slow
def test_transport_scrubbed_frame_matches_plan(transport, transport_page, chromium, tmp_path):
    """Seek the transport animation in the browser and compare what is drawn with the plan."""
    p = transport
    fps = 30.0
    span = p.t[-1] - p.t[0]
    frames = int(round(span * fps)) + 1
    # a frame on a time node of the plan in the second half of the motion,
    # where the body has turned by neither 0 nor a multiple of pi / 2
    j = int(np.searchsorted(p.t, 6.0))
    k = int(round((p.t[j] - p.t[0]) / span * (frames - 1)))
    assert abs(p.t[0] + span * k / (frames - 1) - p.t[j]) < 1e-9
    probe = tmp_path / "probe.html"
    probe.write_text(
        transport_page.read_text(encoding="utf-8").replace("</body>", _TRANSPORT_PROBE % {"tau": k / fps}),
        encoding="utf-8",
    )
    data = body_data(run_chromium(chromium, tmp_path, probe, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    got = json.loads(data["probe"])

    size = np.linalg.norm(np.ptp(np.concatenate([r.x.reshape(-1, 3) for r in p.ropes]), axis=0))
    tol = 1e-4 * size
    directors = p.pose[j, 3:].reshape(3, 3)
    assert abs(directors[0, 0]) < 0.95 and abs(directors[0, 1]) > 0.3, "pick a turned pose"
    np.testing.assert_allclose(got["body"][0], p.pose[j, :3], atol=tol)
    np.testing.assert_allclose(got["body"][1:], directors, atol=1e-4)
    assert (got["box"]["width"], got["box"]["height"], got["box"]["depth"]) == (2.0, 2.0, 2.0)
    for r, ends, force, contact, n in zip(p.ropes, got["ropes"], got["force"], got["contact"], p.contact[j]):
        ends = np.array(ends)
        assert ends.shape == (r.x.shape[1] - 1, 2, 3)
        np.testing.assert_allclose(ends[:, 0], r.x[j, :-1], atol=tol)
        np.testing.assert_allclose(ends[:, 1], r.x[j, 1:], atol=tol)
        # applied force at the top, contact force at the lower end, both
        # drawn with one scale
        np.testing.assert_allclose(force[0], r.x[j, 0], atol=tol)
        np.testing.assert_allclose(force[1], r.u[j] / np.linalg.norm(r.u[j]), atol=1e-4)
        np.testing.assert_allclose(contact[0], r.x[j, -1], atol=tol)
        np.testing.assert_allclose(contact[1], n / np.linalg.norm(n), atol=1e-4)
        assert 0 < contact[2] < force[2]


def test_body_quaternions_reproduce_the_directors():
    """Every branch of the matrix-to-quaternion conversion (the largest of
    x, y, z or w), and no sign flip between neighbouring poses."""
    from ffcontrol.viz.geometry import matrix
    from ffcontrol.viz.transport_page import quaternion_of_directors

    rng = np.random.default_rng(3)
    axes = np.vstack([np.eye(3), rng.normal(size=(40, 3))])
    angles = np.concatenate([np.full(3, np.pi - 1e-3), rng.uniform(-np.pi, np.pi, 40)])
    rotations = []
    for axis, angle in zip(axes, angles):
        axis = axis / np.linalg.norm(axis)
        cross = np.cross(np.eye(3), axis)
        rotations.append(np.cos(angle) * np.eye(3) + np.sin(angle) * cross + (1 - np.cos(angle)) * np.outer(axis, axis))
    rotations = np.array(rotations)
    # pose rows (x, d1, d2, d3) with the directors the columns of R
    pose = np.concatenate([np.zeros((len(rotations), 3)), rotations.transpose(0, 2, 1).reshape(-1, 9)], axis=1)
    q = quaternion_of_directors(pose)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0)
    for qk, rk in zip(q, rotations):
        np.testing.assert_allclose(matrix(qk, np.zeros(3))[:3, :3], rk, atol=1e-12)
    # a slow turn by 2 pi: neighbours stay on the same side
    angle = np.linspace(0.0, 2 * np.pi, 50)
    turn = np.zeros((50, 12))
    turn[:, 3], turn[:, 4], turn[:, 6], turn[:, 7], turn[:, 11] = (
        np.cos(angle),
        np.sin(angle),
        -np.sin(angle),
        np.cos(angle),
        1.0,
    )
    q = quaternion_of_directors(turn)
    assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0.9)


# ------------------------------------------------------------------- arm

# The arm of Sec. 5.2 on a small mesh (4 beam elements, 30 steps of 0.2 s,
# planned in about 0.1 s)
ARM = (EXAMPLES / "ex5_arm_horizontal.toml", ["beam.elements=4", "time.elements=30"])


@pytest.fixture(scope="module")
def arm():
    from ffcontrol.arm import plan_arm
    from ffcontrol.arm_problem import from_scene

    return plan_arm(from_scene(load_scene(*ARM)))


@pytest.fixture(scope="module")
def arm_page(arm, tmp_path_factory):
    return write_animation(arm, tmp_path_factory.mktemp("arm") / "animation.html")


def test_arm_page_is_self_contained(arm, arm_page):
    text = arm_page.read_text(encoding="utf-8")
    assert arm_page.stat().st_size < MAX_BYTES
    assert not re.search(r"<(script|link|img|iframe)\b[^>]*\b(src|href)\s*=", text, re.I)
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", text, re.I)
    assert text.count("<script") == text.count("</script>") == 3
    assert stat.S_IMODE(arm_page.stat().st_mode) == 0o644
    assert "<h1>ex5_arm_horizontal</h1>" in text
    assert (
        "rotational arm: rigid links A&ndash;B 0.6 m and B&ndash;C 0.6 m from A = (0.3, 0.3) m, "
        "flexible beam &lsquo;beam&rsquo; C&ndash;P of 4 elements; tool body at P 0.2 kg"
    ) in text
    # the sign convention of the motor torques and their peaks
    assert "each applied to the distal body" in text and "counter-clockwise: m &gt; 0" in text
    for name, peak in zip(arm.u_names, np.abs(arm.u).max(axis=0)):
        assert f"{name} {peak:.3g}" in text
    assert "prescribed tool path &gamma; of P" in text and "path of C" in text
    # the hub's force on the beam is internal to the arm: no arrow for it
    assert "applied force u" not in text
    # arrays are checked
    fields = ("kind", "name", "scene_name", "t", "u", "u_names", "q", "joints", "beam")
    good = {k: getattr(arm, k) for k in fields}
    with pytest.raises(ValueError, match=r"plan\.joints must have shape"):
        animation_html(types.SimpleNamespace(**{**good, "joints": arm.joints[:, :2]}))
    with pytest.raises(ValueError, match=r"plan\.q must have shape"):
        animation_html(types.SimpleNamespace(**{**good, "q": arm.q[:-1]}))
    with pytest.raises(ValueError, match="time grid"):
        animation_html(types.SimpleNamespace(**{**good, "t": arm.t * 1.5}))


@pytest.mark.slow
def test_arm_page_renders_in_chromium(arm_page, chromium, tmp_path):
    data = body_data(run_chromium(chromium, tmp_path, arm_page, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    assert data.get("ready") == "1", f"viewer did not get ready: {data}"
    assert int(data.get("frames", "0")) > 0, "no animation frame was rendered"

    png = tmp_path / "shot.png"
    run_chromium(chromium, tmp_path, arm_page, f"--screenshot={png}")
    image = imread(png)[..., :3]
    colours = np.unique((image * 255).round().astype(np.int64).reshape(-1, 3) @ [65536, 256, 1])
    assert image.std() > 0.05 and colours.size > 500, "the screenshot looks blank"
    # the orange beam and its yellow directors are in the view (the caption
    # at the bottom, with the legend in the same colours, left out); the
    # links and rings are checked by position in the probe below, since
    # their shading is too near the sky's and the rings' size depends on
    # the moment of the screenshot
    r, g, b = (image[:-150, :, k] for k in range(3))
    beam = (r > 0.7) & (g > 0.2) & (g < 0.75) & (b < 0.35)
    directors = (r > 0.85) & (g > 0.75) & (b < 0.55)
    assert beam.sum() > 200, f"beam hardly visible ({beam.sum()} orange pixels)"
    assert directors.sum() > 100, f"directors hardly visible ({directors.sum()} yellow pixels)"


_ARM_PROBE = """<script>
window.addEventListener("load", function () {
  setTimeout(function () {
    var THREE = MeshCat.THREE, a = viewer.animator;
    function node(path) { return viewer.scene_tree.find(path).object; }
    function along(o, x, y, z) { return new THREE.Vector3(x, y, z).applyQuaternion(o.quaternion).toArray(); }
    function ends(path) {
      var n = viewer.scene_tree.find(path);
      return Object.keys(n.children).sort().map(function (k) {
        var o = n.children[k].object;
        var h = new THREE.Vector3(0, 1, 0).applyQuaternion(o.quaternion).multiplyScalar(0.5 * o.scale.y);
        return [o.position.clone().sub(h).toArray(), o.position.clone().add(h).toArray()];
      });
    }
    function rings() {
      return ["A", "B", "C"].map(function (k) {
        var o = node(["plan", "torques", k]);
        return [o.position.toArray(), o.scale.toArray(), along(o, 1, 0, 0), along(o, 0, 1, 0)];
      });
    }
    a.pause();
    a.seek(%(tau)r);
    var probe = {links: ends(["plan", "links"]), beam: ends(["plan", "beam"]),
                 joints: ["A", "B", "C"].map(function (k) {
                   return node(["plan", "joints", k]).position.toArray(); }),
                 rings: rings()};
    a.seek(%(tau_other)r);
    probe.other = rings();
    document.body.dataset.probe = JSON.stringify(probe);
  }, 100);
});
</script>
</body>"""


def test_arm_scrubbed_frame_matches_plan(arm, arm_page, chromium, tmp_path):
    """Seek the arm animation in the browser and compare links, joints, beam and rings with the plan."""
    p = arm
    fps = 30.0
    span = p.t[-1] - p.t[0]
    frames = int(round(span * fps)) + 1
    k, k_other = 105, 75  # t = 3.5 s (all torques < 0) and 2.5 s (all > 0)
    probe = tmp_path / "probe.html"
    probe.write_text(
        arm_page.read_text(encoding="utf-8").replace(
            "</body>", _ARM_PROBE % {"tau": k / fps, "tau_other": k_other / fps}
        ),
        encoding="utf-8",
    )
    data = body_data(run_chromium(chromium, tmp_path, probe, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    got = json.loads(data["probe"])

    t = p.t[0] + span * k / (frames - 1)
    joints = embedded(at_time(p, t, p.joints))  # (3, 3): A, B, C
    centre = embedded(at_time(p, t, p.beam.x)[:, :2])
    size = np.linalg.norm(
        np.ptp(np.concatenate([embedded(p.joints).reshape(-1, 3), embedded(p.beam.x[..., :2]).reshape(-1, 3)]), axis=0)
    )
    tol = 1e-4 * size
    # two links, A-B and B-C, ending on the joints; the beam from C to P
    links = np.array(got["links"])
    assert links.shape == (2, 2, 3)
    np.testing.assert_allclose(links[:, 0], joints[:-1], atol=tol)
    np.testing.assert_allclose(links[:, 1], joints[1:], atol=tol)
    np.testing.assert_allclose(got["joints"], joints, atol=tol)
    np.testing.assert_allclose(got["joints"][0], embedded(p.chain.base), atol=tol)
    ends = np.array(got["beam"])
    np.testing.assert_allclose(ends[:, 0], centre[:-1], atol=tol)
    np.testing.assert_allclose(ends[:, 1], centre[1:], atol=tol)
    np.testing.assert_allclose(ends[0, 0], joints[2], atol=tol)

    # rings at the joints, one scale for the three motors, the gap along
    # the distal body and mirrored (normal along -y) for m < 0
    grid = np.linspace(p.t[0], p.t[-1], frames)
    m_max = max(np.abs(np.interp(grid, p.t, p.u[:, j])).max() for j in range(3))
    for kk, rings in ((k, got["rings"]), (k_other, got["other"])):
        tk = p.t[0] + span * kk / (frames - 1)
        m = at_time(p, tk, p.u)
        angle = np.cumsum(at_time(p, tk, p.q))
        assert np.all(np.abs(m) > 0.05 * m_max), "pick a frame with clear torques"
        assert np.all(np.sign(m) == (-1 if kk == k else 1))
        for j, (at, scale, gap, normal) in enumerate(rings):
            np.testing.assert_allclose(at, embedded(at_time(p, tk, p.joints))[j], atol=tol)
            np.testing.assert_allclose(scale, [abs(m[j]) / m_max] * 3, rtol=1e-4)
            np.testing.assert_allclose(gap, [np.cos(angle[j]), 0.0, np.sin(angle[j])], atol=1e-4)
            np.testing.assert_allclose(normal, [0.0, np.sign(m[j]), 0.0], atol=1e-4)
