"""Self-contained HTML animation of a membrane plan (:mod:`ffcontrol.membrane`, thesis Ex. 4.31).

The page draws the deformed mesh on a 2-D ``<canvas>`` with plain
JavaScript: no viewer library, no network access.  The data are embedded
as JSON (``<script type="application/json" id="membrane-data">``): the
frame times, the nodal positions resampled (linearly in time) to at most
:data:`MAX_FRAMES` frames and rounded to :data:`DECIMALS` decimals, the
traction at the nodes of the actuated edge ``s_1 = s1[0]`` (linear in
``s_2`` between the knots) and the target of the prescribed edge
``s_1 = s1[-1]`` (reference edge + gamma).  The traction is drawn as
arrows starting at the edge nodes, the target edge as a dashed line.

For automated checks the page writes into ``<body>``: ``data-errors``
(the script errors, JSON, only if there are any), ``data-ready="1"`` once
set up, ``data-frames-drawn`` (number of frames drawn), ``data-frame``
(index of the frame shown) and ``data-painted`` (pixels of the canvas
that differ from the background after the last draw).
"""

from __future__ import annotations

import html
import json
import math

import numpy as np

from ffcontrol.viz.page import write_page
from ffcontrol.viz.plan_arrays import plan_array

MAX_FRAMES = 300
DECIMALS = 5


# ---------------------------------------------------------------- inputs


def checked_membrane(plan):
    """The arrays of a membrane plan after checking their shapes and values.

    Parameters
    ----------
    plan : object
        A :class:`ffcontrol.membrane.MembranePlan` or any object with its arrays (see
        :func:`write_membrane_animation`).

    Returns
    -------
    dict
        ``t``, ``s1``, ``s2``, ``x``, ``traction``, ``traction_s2``, ``gamma``, ``scene_name`` and
        ``window`` (the motion window ``(t0, tf)`` of ``plan.trajectory`` clipped to ``t``, the
        whole of ``t`` where unknown).

    Raises
    ------
    ValueError
        If an array is missing, not numeric, non-finite or of the wrong shape,
        or if ``t``, ``s1``, ``s2`` or ``traction_s2`` are not strictly increasing.
    """
    t = plan_array(plan, "t", 1)
    s1 = plan_array(plan, "s1", 1)
    s2 = plan_array(plan, "s2", 1)
    x = plan_array(plan, "x", 4)
    traction = plan_array(plan, "traction", 3)
    knots = plan_array(plan, "traction_s2", 1)
    gamma = plan_array(plan, "gamma", 2)
    if t.size < 2:
        raise ValueError(f"plan.t needs at least two time nodes, got {t.size}")
    for name, a in (("t", t), ("s1", s1), ("s2", s2), ("traction_s2", knots)):
        if a.size < (1 if name == "traction_s2" else 2):
            raise ValueError(f"plan.{name} is too short ({a.size} entries)")
        if not np.all(np.diff(a) > 0):
            raise ValueError(f"plan.{name} must be strictly increasing")
    shape = (t.size, s1.size, s2.size, 2)
    if x.shape != shape:
        raise ValueError(f"plan.x must have shape (len(t), len(s1), len(s2), 2) = {shape}, got {x.shape}")
    if traction.shape != (t.size, knots.size, 2):
        raise ValueError(
            f"plan.traction must have shape (len(t), len(traction_s2), 2) = "
            f"{(t.size, knots.size, 2)}, got {traction.shape}"
        )
    if gamma.shape != (t.size, 2):
        raise ValueError(f"plan.gamma must have shape (len(t), 2) = {(t.size, 2)}, got {gamma.shape}")
    traj = getattr(plan, "trajectory", None)
    t0, tf = getattr(traj, "t0", None), getattr(traj, "tf", None)
    t0 = t[0] if t0 is None else min(max(float(t0), t[0]), t[-1])
    tf = t[-1] if tf is None else min(max(float(tf), t0), t[-1])
    if tf <= t0:
        t0, tf = t[0], t[-1]
    return dict(
        t=t,
        s1=s1,
        s2=s2,
        x=x,
        traction=traction,
        traction_s2=knots,
        gamma=gamma,
        scene_name=str(getattr(plan, "scene_name", "") or getattr(plan, "name", "membrane")),
        window=(float(t0), float(tf)),
    )


def edge_traction(traction, knots, s2):
    """Traction at the edge nodes ``s2``, linear between the knots.

    Parameters
    ----------
    traction : ndarray (N, len(knots), 2)
        Traction at the knots [N/m].
    knots : ndarray
        Increasing ``s_2`` of the knots [m]; one knot means a uniform traction.
    s2 : ndarray
        ``s_2`` of the edge nodes [m].

    Returns
    -------
    ndarray (N, len(s2), 2)
    """
    if knots.size == 1:
        return np.repeat(traction, s2.size, axis=1)
    w = np.stack([np.interp(s2, knots, np.eye(knots.size)[k]) for k in range(knots.size)], axis=1)
    return np.einsum("jk,tkc->tjc", w, traction)


def target_edge(data):
    """Target position of the prescribed edge ``s1[-1]``: reference + gamma.

    Parameters
    ----------
    data : dict
        From :func:`checked_membrane` (its ``s1``, ``s2`` and ``gamma``).

    Returns
    -------
    ndarray (N, len(s2), 2)
        Positions [m].
    """
    ref = np.stack([np.full_like(data["s2"], data["s1"][-1]), data["s2"]], axis=1)
    return ref[None] + data["gamma"][:, None, :]


def resample(t, values, times):
    """Linear interpolation in time of ``values`` at ``times``.

    Parameters
    ----------
    t : ndarray (N,)
        Strictly increasing time nodes, at least two.
    values : ndarray (N, ...)
        Values at the nodes.
    times : ndarray (K,)
        Instants; outside ``[t[0], t[-1]]`` the first or last interval is extrapolated.

    Returns
    -------
    ndarray (K, ...)
    """
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, t.size - 2)
    w = ((times - t[i]) / (t[i + 1] - t[i])).reshape((-1,) + (1,) * (values.ndim - 1))
    return (1.0 - w) * values[i] + w * values[i + 1]


def _number(name, value, allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a number{' or None' if allow_none else ''}, got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be finite and > 0, got {value}")
    return value


def _rounded(a):
    return np.round(np.asarray(a, float), DECIMALS).tolist()


# ---------------------------------------------------------------- page


def membrane_animation_data(plan, fps=25, duration=None):
    """The JSON-ready dict embedded in the page (see the module docstring).

    Parameters
    ----------
    plan : object
        A membrane plan (see :func:`write_membrane_animation`).
    fps : float, optional
        Frames per second of the playback.
    duration : float, optional
        Playback length [s]; None plays the plan in real time.

    Returns
    -------
    dict
        The frames (times, positions, traction, target edge), the mesh and the caption's numbers.

    Raises
    ------
    ValueError
        As :func:`write_membrane_animation`.
    """
    data = checked_membrane(plan)
    fps = _number("fps", fps)
    t = data["t"]
    span = float(t[-1] - t[0])
    duration = _number("duration", duration, allow_none=True) or span
    frames = int(min(MAX_FRAMES, max(2, round(duration * fps) + 1)))
    times = np.linspace(t[0], t[-1], frames)
    x = resample(t, data["x"], times)
    f = resample(t, edge_traction(data["traction"], data["traction_s2"], data["s2"]), times)
    target = resample(t, target_edge(data), times)
    knots = resample(t, data["traction"], times)
    return {
        "scene": data["scene_name"],
        "frames": frames,
        "duration": duration,
        "n1": int(data["s1"].size),
        "n2": int(data["s2"].size),
        "s1": _rounded(data["s1"]),
        "s2": _rounded(data["s2"]),
        "window": [round(w, DECIMALS) for w in data["window"]],
        "t": _rounded(times),
        "x": _rounded(x),  # (frames, n1, n2, 2)
        "traction": _rounded(f),  # (frames, n2, 2) at the actuated edge's nodes
        "traction_knots": _rounded(knots),  # (frames, p + 1, 2) at traction_s2
        "traction_s2": _rounded(data["traction_s2"]),
        "target": _rounded(target),  # (frames, n2, 2)
        "peak_traction": float(np.abs(data["traction"]).max()),
    }


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
  body {{ font-family: sans-serif; margin: 12px; color: #222; background: #fff; }}
  h1 {{ font-size: 1.2em; margin: 0 0 4px 0; }}
  #caption {{ font-size: 0.85em; color: #555; margin-bottom: 6px; }}
  #controls {{ display: flex; align-items: center; gap: 10px; margin: 6px 0; font-size: 0.9em; }}
  #slider {{ flex: 1; max-width: 640px; }}
  #time {{ font-family: monospace; min-width: 9em; }}
  canvas {{ border: 1px solid #ccc; display: block; }}
  .key {{ display: inline-block; width: 1.6em; height: 0; vertical-align: middle; margin: 0 4px 0 10px; }}
</style>
</head>
<body>
<h1>{heading}</h1>
<div id="caption">{caption}<br>
  <span class="key" style="border-top: 2px solid #1f5fa8"></span>deformed mesh
  <span class="key" style="border-top: 3px solid #2a8a3a"></span>actuated edge
  <span class="key" style="border-top: 3px solid #c0392b"></span>traction (arrow length &prop; force per length)
  <span class="key" style="border-top: 2px dashed #000"></span>target of the prescribed edge
</div>
<div id="controls">
  <button id="play" type="button">pause</button>
  <input id="slider" type="range" min="0" max="{last}" step="1" value="0">
  <span id="time"></span>
</div>
<canvas id="view" width="800" height="600"></canvas>
<script type="application/json" id="membrane-data">{data}</script>
<script>
(function () {{
  "use strict";
  // script errors land in the DOM so a headless browser run can check the page
  var errors = [];
  window.addEventListener("error", function (e) {{
    errors.push(String(e.message));
    document.body.dataset.errors = JSON.stringify(errors);
  }});
  var D = JSON.parse(document.getElementById("membrane-data").textContent);
  var canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  var slider = document.getElementById("slider"), button = document.getElementById("play");
  var label = document.getElementById("time");
  var BG = [255, 255, 255];

  // world box over all frames: mesh, target edge and traction arrows
  var scale = D.peak_traction > 0 ? 0.4 * Math.max(D.s1[D.n1 - 1] - D.s1[0], D.s2[D.n2 - 1] - D.s2[0]) /
                                    D.peak_traction : 0;
  var lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
  function grow(p) {{
    for (var c = 0; c < 2; c++) {{ lo[c] = Math.min(lo[c], p[c]); hi[c] = Math.max(hi[c], p[c]); }}
  }}
  for (var k = 0; k < D.frames; k++) {{
    for (var i = 0; i < D.n1; i++) for (var j = 0; j < D.n2; j++) grow(D.x[k][i][j]);
    for (var j = 0; j < D.n2; j++) {{
      grow(D.target[k][j]);
      var p = D.x[k][0][j], f = D.traction[k][j];
      grow([p[0] + scale * f[0], p[1] + scale * f[1]]);
    }}
  }}
  var pad = 0.06 * Math.max(hi[0] - lo[0], hi[1] - lo[1], 1e-9);
  lo = [lo[0] - pad, lo[1] - pad]; hi = [hi[0] + pad, hi[1] + pad];
  var margin = 46, unit = 1;
  function layout() {{
    var w = Math.max(320, Math.min(window.innerWidth - 30, 1000));
    unit = (w - 2 * margin) / (hi[0] - lo[0]);
    var h = Math.round(unit * (hi[1] - lo[1]) + 2 * margin);
    if (h > 760) {{
      unit *= (760 - 2 * margin) / (h - 2 * margin);
      h = 760;
      w = Math.round(unit * (hi[0] - lo[0]) + 2 * margin);
    }}
    canvas.width = Math.round(w); canvas.height = h;
  }}
  function X(p) {{ return margin + unit * (p[0] - lo[0]); }}
  function Y(p) {{ return canvas.height - margin - unit * (p[1] - lo[1]); }}

  function niceStep(span) {{
    var raw = span / 6, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    var r = raw / mag;
    return mag * (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10);
  }}
  function axes() {{
    ctx.strokeStyle = "#eee"; ctx.fillStyle = "#777"; ctx.lineWidth = 1; ctx.font = "11px sans-serif";
    var step = niceStep(Math.max(hi[0] - lo[0], hi[1] - lo[1]));
    ctx.textAlign = "center"; ctx.textBaseline = "top";
    for (var v = Math.ceil(lo[0] / step) * step; v <= hi[0]; v += step) {{
      var px = X([v, 0]);
      ctx.beginPath(); ctx.moveTo(px, Y([0, lo[1]])); ctx.lineTo(px, Y([0, hi[1]])); ctx.stroke();
      ctx.fillText(v.toFixed(2), px, Y([0, lo[1]]) + 4);
    }}
    ctx.textAlign = "right"; ctx.textBaseline = "middle";
    for (var v = Math.ceil(lo[1] / step) * step; v <= hi[1]; v += step) {{
      var py = Y([0, v]);
      ctx.beginPath(); ctx.moveTo(X([lo[0], 0]), py); ctx.lineTo(X([hi[0], 0]), py); ctx.stroke();
      ctx.fillText(v.toFixed(2), X([lo[0], 0]) - 4, py);
    }}
    ctx.textAlign = "left"; ctx.textBaseline = "bottom";
    ctx.fillText("x [m]", canvas.width - margin + 4, canvas.height - margin + 16);
    ctx.fillText("y [m]", 4, margin - 8);
  }}
  function polyline(points) {{
    ctx.beginPath();
    for (var n = 0; n < points.length; n++) {{
      if (n === 0) ctx.moveTo(X(points[n]), Y(points[n])); else ctx.lineTo(X(points[n]), Y(points[n]));
    }}
    ctx.stroke();
  }}
  function arrow(p, f) {{
    var q = [p[0] + scale * f[0], p[1] + scale * f[1]];
    var x0 = X(p), y0 = Y(p), x1 = X(q), y1 = Y(q), len = Math.hypot(x1 - x0, y1 - y0);
    if (len < 0.5) return;
    var head = Math.min(10, 0.4 * len), ux = (x1 - x0) / len, uy = (y1 - y0) / len;
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - head * ux + 0.45 * head * uy, y1 - head * uy - 0.45 * head * ux);
    ctx.lineTo(x1 - head * ux - 0.45 * head * uy, y1 - head * uy + 0.45 * head * ux);
    ctx.closePath(); ctx.fill();
  }}

  var frame = 0, drawn = 0;
  function draw(k) {{
    frame = Math.max(0, Math.min(D.frames - 1, k | 0));
    var x = D.x[frame];
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "rgb(" + BG.join(",") + ")"; ctx.fillRect(0, 0, canvas.width, canvas.height);
    axes();
    // reference configuration, faint
    ctx.strokeStyle = "#ddd"; ctx.lineWidth = 1; ctx.setLineDash([]);
    polyline([[D.s1[0], D.s2[0]], [D.s1[D.n1 - 1], D.s2[0]], [D.s1[D.n1 - 1], D.s2[D.n2 - 1]],
              [D.s1[0], D.s2[D.n2 - 1]], [D.s1[0], D.s2[0]]]);
    // membrane: a faint fill of the cells, then the grid lines of the nodes
    ctx.fillStyle = "rgba(31, 95, 168, 0.08)";
    for (var i = 0; i + 1 < D.n1; i++) for (var j = 0; j + 1 < D.n2; j++) {{
      var c = [x[i][j], x[i + 1][j], x[i + 1][j + 1], x[i][j + 1]];
      ctx.beginPath(); ctx.moveTo(X(c[0]), Y(c[0]));
      for (var n = 1; n < 4; n++) ctx.lineTo(X(c[n]), Y(c[n]));
      ctx.closePath(); ctx.fill();
    }}
    ctx.strokeStyle = "#1f5fa8"; ctx.lineWidth = 1.2;
    for (var i = 0; i < D.n1; i++) polyline(x[i]);
    for (var j = 0; j < D.n2; j++) {{
      var line = [];
      for (var i = 0; i < D.n1; i++) line.push(x[i][j]);
      polyline(line);
    }}
    ctx.strokeStyle = "#2a8a3a"; ctx.lineWidth = 3; polyline(x[0]);
    ctx.strokeStyle = "#1f5fa8"; ctx.lineWidth = 2.5; polyline(x[D.n1 - 1]);
    // target of the prescribed edge
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1.5; ctx.setLineDash([6, 4]);
    polyline(D.target[frame]);
    ctx.setLineDash([]);
    // traction on the actuated edge
    ctx.strokeStyle = "#c0392b"; ctx.fillStyle = "#c0392b"; ctx.lineWidth = 2;
    for (var j = 0; j < D.n2; j++) arrow(x[0][j], D.traction[frame][j]);
    // time and the peak traction of this frame
    var peak = 0;
    for (var j = 0; j < D.n2; j++) peak = Math.max(peak, Math.hypot(D.traction[frame][j][0], D.traction[frame][j][1]));
    var t = D.t[frame];
    var moving = t >= D.window[0] && t <= D.window[1] ? " (edge moving)" : "";
    label.textContent = "t = " + t.toFixed(3) + " s" + moving;
    ctx.fillStyle = "#222"; ctx.font = "13px sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "top";
    ctx.fillText("t = " + t.toFixed(3) + " s" + moving + ",  max |traction| = " + peak.toFixed(3) + " N/m",
                 margin, 8);
    slider.value = String(frame);
    drawn += 1;
    document.body.dataset.frame = String(frame);
    document.body.dataset.framesDrawn = String(drawn);
  }}
  function painted() {{
    var img = ctx.getImageData(0, 0, canvas.width, canvas.height).data, n = 0;
    for (var q = 0; q < img.length; q += 4) {{
      if (img[q] !== BG[0] || img[q + 1] !== BG[1] || img[q + 2] !== BG[2]) n++;
    }}
    document.body.dataset.painted = String(n);
  }}

  // playback on timers (not requestAnimationFrame, which headless browsers may not run): the frame
  // shown follows the clock, so slow drawing skips frames instead of slowing the motion down
  var playing = false, start = null, startFrame = 0, timer = null;
  var per = D.duration / Math.max(D.frames - 1, 1);             // seconds of playback per frame
  function now() {{ return window.performance && performance.now ? performance.now() : Date.now(); }}
  function tick() {{
    timer = null;
    if (!playing) return;
    var k = startFrame + Math.floor((now() - start) / 1000 / per + 1e-9);
    if (k >= D.frames) {{ start = now(); startFrame = 0; k = 0; }}   // loop
    if (k !== frame) {{ draw(k); painted(); }}
    timer = window.setTimeout(tick, Math.max(4, 1000 * per));
  }}
  function setPlaying(on) {{
    if (timer !== null) {{ window.clearTimeout(timer); timer = null; }}
    playing = on; button.textContent = on ? "pause" : "play";
    if (on) {{
      if (frame >= D.frames - 1) {{ draw(0); painted(); }}
      start = now(); startFrame = frame;
      timer = window.setTimeout(tick, Math.max(4, 1000 * per));
    }}
  }}
  button.addEventListener("click", function () {{ setPlaying(!playing); }});
  slider.addEventListener("input", function () {{
    setPlaying(false); draw(parseInt(slider.value, 10)); painted();
  }});
  window.addEventListener("resize", function () {{ layout(); draw(frame); painted(); }});
  // for scripted checks: show frame k, paused
  window.membraneSeek = function (k) {{ setPlaying(false); draw(k); painted(); return frame; }};

  layout();
  draw(0); painted();
  document.body.dataset.ready = "1";
  setPlaying(true);
}})();
</script>
</body>
</html>
"""


def membrane_animation_html(plan, fps=25, duration=None, title=None):
    """The self-contained HTML page animating a membrane plan.

    Parameters
    ----------
    plan : object
        A membrane plan.
    fps : float, optional
        Frames per second of the playback.
    duration : float, optional
        Playback length [s]; None plays the plan in real time.
    title : str, optional
        Heading of the page; the scene name by default.

    Returns
    -------
    str
        The HTML text.

    Raises
    ------
    ValueError
        As :func:`write_membrane_animation`.
    """
    d = membrane_animation_data(plan, fps, duration)
    heading = str(title) if title is not None else (d["scene"] or "membrane")
    p = len(d["traction_s2"]) - 1
    caption = (
        f"plane-stress membrane, {d['n1'] - 1} x {d['n2'] - 1} elements; traction applied on the edge "
        f"s<sub>1</sub> = {d['s1'][0]:g} (linear in s<sub>2</sub>, {p} piece{'s' * (p != 1)}), "
        f"edge s<sub>1</sub> = {d['s1'][-1]:g} prescribed; peak |t<sub>x</sub>|, |t<sub>y</sub>| = "
        f"{d['peak_traction']:.3g} N/m; {d['frames']} frames over {d['t'][-1] - d['t'][0]:g} s of plan "
        f"time, played in {d['duration']:g} s"
    )
    # "</" inside the JSON must not close the script element
    text = json.dumps(d, separators=(",", ":")).replace("</", "<\\/")
    return _PAGE.format(
        title=html.escape(f"{heading} - membrane animation"),
        heading=html.escape(heading),
        caption=caption,
        last=d["frames"] - 1,
        data=text,
    )


def write_membrane_animation(plan, path, fps=25, duration=None, title=None):
    """Write the animation page of a membrane plan to one self-contained HTML file.

    Parameters
    ----------
    plan : object
        A :class:`ffcontrol.membrane.MembranePlan` or any object with ``t``,
        ``s1``, ``s2``, ``x``, ``traction``, ``traction_s2``, ``gamma`` and
        optionally ``trajectory`` (its ``t0``, ``tf``) and ``scene_name``.
    path : str or os.PathLike
        File to write; its directory must exist.  Written to a temporary
        file next to it that then replaces it in one step.
    fps : float
        Frames per second of the playback; the plan is resampled linearly
        in time to ``duration * fps + 1`` frames, at most :data:`MAX_FRAMES`.
    duration : float, optional
        Playback length of the whole plan [s]; ``None`` plays it in real time.
    title : str, optional
        Heading of the page; the scene name by default.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        If an array of the plan is missing, non-finite or of the wrong
        shape, or ``fps`` or ``duration`` are not positive numbers.
    """
    return write_page(membrane_animation_html(plan, fps, duration, title), path)
