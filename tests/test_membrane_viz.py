"""Tests of the membrane plots (ffcontrol.viz.membrane) and the canvas animation page
(ffcontrol.viz.membrane_animation), on a coarse Ex. 4.31 (4 x 4 x 40 elements).

The page is rendered in headless Chromium; as in tests/test_animation.py, a
missing chromium skips the browser tests, or fails them under
``FFCONTROL_REQUIRE_BROWSER=1`` (CI).
"""

import dataclasses
import json
import re
import stat
import types
from html.parser import HTMLParser

import numpy as np
import pytest
from matplotlib.image import imread

from ffcontrol.membrane import plan_membrane
from ffcontrol.viz.membrane import edge_deviation, write_membrane_plots
from ffcontrol.viz.membrane_animation import (
    MAX_FRAMES,
    checked_membrane,
    membrane_animation_html,
    write_membrane_animation,
)

from browser import body_data, run_chromium
from membrane_problems import membrane_problem

PNGS = ["membrane_snapshots.png", "traction.png", "edge_deviation.png"]


@pytest.fixture(scope="module")
def plan():
    return plan_membrane(membrane_problem(4, 40))


@pytest.fixture(scope="module")
def page(plan, tmp_path_factory):
    return write_membrane_animation(plan, tmp_path_factory.mktemp("membrane_page") / "membrane.html")


def at_time(p, t, values):
    i = min(max(np.searchsorted(p.t, t, side="right") - 1, 0), p.t.size - 2)
    w = (t - p.t[i]) / (p.t[i + 1] - p.t[i])
    return (1 - w) * values[i] + w * values[i + 1]


def check_png(path):
    assert path.exists(), path
    assert path.stat().st_size > 10_000, f"{path.name} is only {path.stat().st_size} bytes"
    image = imread(path)[..., :3]
    colours = np.unique((image * 255).round().astype(np.int64).reshape(-1, 3) @ [65536, 256, 1])
    assert colours.size > 50 and image.std() > 0.02, f"{path.name} looks blank"


# ---------------------------------------------------------------- plots


def test_plots(plan, tmp_path):
    paths = write_membrane_plots(plan, tmp_path)
    assert [p.name for p in paths] == PNGS
    for p in paths:
        check_png(p)


def test_plots_with_verification(plan, tmp_path):
    ver = types.SimpleNamespace(
        t=plan.t, error=1e-3 * np.abs(np.sin(plan.t)), max_error=1e-3, settings={"model": "forward membrane"}
    )
    paths = write_membrane_plots(dataclasses.replace(plan, verification=ver), tmp_path, snapshots=4)
    assert [p.name for p in paths] == PNGS + ["tracking_error.png"]
    for p in paths:
        check_png(p)


def test_plots_of_a_plan_without_motion_window(plan, tmp_path):
    # trajectory without t0/tf: the snapshots cover the whole window
    assert checked_membrane(dataclasses.replace(plan, trajectory=None))["window"] == (plan.t[0], plan.t[-1])
    assert checked_membrane(plan)["window"] == (2.0, 4.0)
    paths = write_membrane_plots(dataclasses.replace(plan, trajectory=None), tmp_path, snapshots=1)
    assert len(paths) == 3


def test_edge_deviation_matches_stats(plan):
    worst, mean = edge_deviation(checked_membrane(plan))
    assert worst.shape == mean.shape == plan.t.shape
    assert np.all(mean <= worst + 1e-15)
    # the planner's statistic is the largest component, the plot the largest distance
    assert plan.stats.edge_deviation_max_m <= worst.max() <= np.sqrt(2) * plan.stats.edge_deviation_max_m


# ------------------------------------------------------------- the page


class _Scripts(HTMLParser):
    """The contents of the <script> elements by their id (None for those without)."""

    def __init__(self):
        super().__init__()
        self.scripts, self._current = [], None

    def handle_starttag(self, tag, attrs):
        if tag == "script":
            self._current = [dict(attrs), ""]

    def handle_data(self, data):
        if self._current is not None:
            self._current[1] += data

    def handle_endtag(self, tag):
        if tag == "script" and self._current is not None:
            self.scripts.append(tuple(self._current))
            self._current = None


def embedded_data(text):
    parser = _Scripts()
    parser.feed(text)
    data = [body for attrs, body in parser.scripts if attrs.get("id") == "membrane-data"]
    assert len(data) == 1 and len(parser.scripts) == 2
    assert [a.get("type") for a, _ in parser.scripts] == ["application/json", None]
    return json.loads(data[0])


def test_page_is_self_contained(page):
    text = page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert page.stat().st_size < 500_000
    assert not re.search(r"<(script|link|img|iframe)\b[^>]*\b(src|href)\s*=", text, re.I)
    assert not re.search(r"""(src|href|url)\s*[=(]\s*["']?\s*(https?:)?//""", text, re.I)
    assert "<canvas" in text and 'id="slider"' in text and 'id="play"' in text
    assert stat.S_IMODE(page.stat().st_mode) == 0o644
    assert [f.name for f in page.parent.iterdir()] == ["membrane.html"]


def test_embedded_data_matches_plan(plan, page):
    d = embedded_data(page.read_text(encoding="utf-8"))
    frames = 151  # 6 s in real time at 25 fps
    assert d["frames"] == frames and d["duration"] == 6.0
    assert (d["n1"], d["n2"]) == (5, 5)
    x = np.array(d["x"])
    assert x.shape == (frames, 5, 5, 2)
    assert np.array(d["traction"]).shape == (frames, 5, 2)
    assert np.array(d["target"]).shape == (frames, 5, 2)
    np.testing.assert_allclose(d["t"], np.linspace(0.0, 6.0, frames), atol=1e-5)
    for k in (0, 67, 100, frames - 1):
        t = d["t"][k]
        np.testing.assert_allclose(x[k], at_time(plan, t, plan.x), atol=1.01e-5)
        knots = at_time(plan, t, plan.traction)
        np.testing.assert_allclose(np.array(d["traction"])[k][[0, -1]], knots, atol=1.01e-5)
        np.testing.assert_allclose(
            np.array(d["target"])[k][:, 0], plan.s1[-1] + at_time(plan, t, plan.gamma)[0], atol=1.01e-5
        )
    # rounded to 1e-5
    assert np.allclose(x * 1e5, np.round(x * 1e5), atol=1e-6)
    assert d["window"] == [2.0, 4.0]


def test_frame_count_options(plan):
    assert embedded_data(membrane_animation_html(plan, fps=10, duration=2.0))["frames"] == 21
    assert embedded_data(membrane_animation_html(plan, fps=100))["frames"] == MAX_FRAMES
    text = membrane_animation_html(plan, title="My <membrane>")
    assert "My &lt;membrane&gt;" in text and "<membrane>" not in text


def test_write_replaces_existing_file(plan, tmp_path):
    target = tmp_path / "anim.html"
    target.write_text("old")
    assert write_membrane_animation(plan, target, fps=5) == target
    assert target.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert sorted(f.name for f in tmp_path.iterdir()) == ["anim.html"]


def test_invalid_plans_are_refused(plan, tmp_path):
    x_nan = plan.x.copy()
    x_nan[3, 1, 2, 0] = np.nan
    t_back = plan.t.copy()
    t_back[5] = t_back[4]
    cases = [
        (dict(x=x_nan), r"plan\.x contains non-finite"),
        (dict(x=plan.x[:, :-1]), r"plan\.x must have shape"),
        (dict(x=plan.x[..., 0]), r"plan\.x must have 4 dimensions"),
        (dict(traction=plan.traction[:-1]), r"plan\.traction must have shape"),
        (dict(traction_s2=plan.traction_s2[:1]), r"plan\.traction must have shape"),
        (dict(traction_s2=plan.traction_s2[::-1]), r"plan\.traction_s2 must be strictly increasing"),
        (dict(gamma=plan.gamma[:, :1]), r"plan\.gamma must have shape"),
        (dict(t=t_back), r"plan\.t must be strictly increasing"),
        (dict(t=plan.t[:, None]), r"plan\.t must have 1 dimensions"),
        (dict(s2=plan.s2[:-1]), r"plan\.x must have shape"),
        (dict(s1="abc"), r"plan\.s1 is not a numeric array"),
    ]
    for changes, message in cases:
        bad = dataclasses.replace(plan, **changes)
        with pytest.raises(ValueError, match=message):
            membrane_animation_html(bad)
        with pytest.raises(ValueError, match=message):
            write_membrane_plots(bad, tmp_path)
    with pytest.raises(ValueError, match="attribute 'traction'"):
        membrane_animation_html(types.SimpleNamespace(t=plan.t, s1=plan.s1, s2=plan.s2, x=plan.x))
    for kw, message in [
        ({"fps": 0}, "fps"),
        ({"fps": float("nan")}, "fps"),
        ({"fps": True}, "fps"),
        ({"duration": -1.0}, "duration"),
        ({"duration": "2"}, "duration"),
    ]:
        with pytest.raises(ValueError, match=message):
            membrane_animation_html(plan, **kw)
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------- the browser


def run_chromium_js(exe, tmp_path, page, *mode):
    # the membrane's page draws on a 2-D canvas: 3 s of its playback are cheap
    return run_chromium(exe, tmp_path, page, *mode, window="1024,900", js_errors=True, virtual_ms=3000)


def test_page_plays_in_chromium(page, chromium, tmp_path):
    data = body_data(run_chromium_js(chromium, tmp_path, page, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    assert data.get("ready") == "1", f"page did not get ready: {data}"
    # it plays on its own: 3 s of (virtual) time at 25 fps of a 6 s plan played in real time
    assert int(data["frames-drawn"]) > 50 and int(data["frame"]) > 50, data
    assert int(data["painted"]) > 20_000, f"the canvas is almost empty: {data}"


_PROBE = """<script>
window.addEventListener("load", function () {
  var slider = document.getElementById("slider");
  slider.value = "%(frame)d";
  slider.dispatchEvent(new Event("input"));
  document.body.dataset.probe = JSON.stringify({frame: Number(document.body.dataset.frame),
    button: document.getElementById("play").textContent, label: document.getElementById("time").textContent});
});
</script>
</body>"""


def test_scrubbed_frame_in_chromium(page, chromium, tmp_path):
    """Drag the slider to mid-motion: the frame stays (paused) and shows mesh, arrows and target."""
    k = 67  # t = 2.68 s, traction near its peak
    probe = tmp_path / "probe.html"
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", _PROBE % {"frame": k}), encoding="utf-8")
    data = body_data(run_chromium_js(chromium, tmp_path, probe, "--dump-dom"))
    assert json.loads(data.get("errors", "[]")) == []
    got = json.loads(data["probe"])
    assert got == {"frame": k, "button": "play", "label": "t = 2.680 s (edge moving)"}
    assert data["frame"] == str(k)  # paused: still there after the time budget

    png = tmp_path / "shot.png"
    run_chromium_js(chromium, tmp_path, probe, f"--screenshot={png}")
    image = imread(png)[..., :3]
    r, g, b = (image[..., c] for c in range(3))
    mesh = (b > 0.55) & (r < 0.3) & (g > 0.25) & (g < 0.5)  # #1f5fa8
    edge = (g > 0.45) & (r < 0.3) & (b < 0.35)  # #2a8a3a
    arrows = (r > 0.6) & (g < 0.35) & (b < 0.3)  # #c0392b
    dark = (r < 0.15) & (g < 0.15) & (b < 0.15)  # target edge and text
    assert mesh.sum() > 1000, f"mesh hardly visible ({mesh.sum()} blue pixels)"
    assert edge.sum() > 200, f"actuated edge hardly visible ({edge.sum()} green pixels)"
    assert arrows.sum() > 200, f"traction arrows hardly visible ({arrows.sum()} red pixels)"
    assert dark.sum() > 200
