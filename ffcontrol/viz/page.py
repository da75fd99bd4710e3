"""The HTML page of an animation: template, inlined viewer script, playback timing, view and writing.

The page is built in-process: the scene is described with meshcat's
geometry, animation and command classes, each lowered command is packed
with ``umsgpack`` and embedded as base64 next to the inlined viewer script
``main.min.js``.  No meshcat server is started and the page loads nothing
from the network, so the file can be archived with the results and opened
offline.  Play, pause and a time scrubber come from meshcat's animation
controls; a caption at the bottom names the plan, explains the colours and
shows the plan time.

For automated checks the page records script errors (``window.onerror``,
unhandled promise rejections and ``console.error``) as a JSON list in
``document.body.dataset.errors``, sets ``document.body.dataset.ready`` to
``"1"`` once the viewer exists and every command is handled, and counts
animation frames in ``document.body.dataset.frames``.

meshcat is imported inside the functions, so importing this module does
not load it.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import pathlib
import tempfile
import warnings

import numpy as np

from ffcontrol.viz.geometry import translation
from ffcontrol.viz.primitives import ROOT

# Largest number of animation frames a page may hold; beyond it the file
# grows past what a browser loads comfortably.
MAX_FRAMES = 10_000

# meshcat's default perspective camera (vertical field of view [deg]).
_CAMERA_FOV = 75.0
# Width/height the view is fitted for: below the usual landscape window,
# because the opened control panel covers the right quarter of the page.
_FIT_ASPECT = 1.0
_FIT_MARGIN = 1.2
# Upward shift of the motion in the view (fraction of the view's height),
# clearing the caption at the bottom of the page.
_FIT_LIFT = 0.06


# -------------------------------------------------------------- meshcat


def import_meshcat():
    """The meshcat package, imported without its server's deprecation warning.

    Returns
    -------
    module
        :mod:`meshcat`.
    """
    with warnings.catch_warnings():
        # the package imports meshcat's zmq server module, which warns about
        # a deprecated pyzmq event loop; the page never uses that server
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat
    return meshcat


def _read_viewer_js():
    """meshcat's bundled viewer script, safe to inline in a ``<script>`` element."""
    meshcat = import_meshcat()
    root = pathlib.Path(meshcat.__file__).resolve().parent / "viewer" / "dist"
    js = (root / "main.min.js").read_text(encoding="utf-8")
    # a literal "</script" inside the inlined code would end the element
    return js.replace("</script", "<\\/script").replace("</SCRIPT", "<\\/SCRIPT")


# ------------------------------------------------------------- playback


def frame_count(span, fps, duration):
    """Number of animation frames for a plan of ``span`` seconds, checking the options.

    Parameters
    ----------
    span : float
        Plan time ``t[-1] - t[0]`` [s].
    fps : float
        Frames per second of the animation.
    duration : float or None
        Playback length [s]; ``None`` plays in real time.

    Returns
    -------
    int
        Number of frames, at least 2.

    Raises
    ------
    ValueError
        If ``fps`` or ``duration`` are not positive numbers or ask for more
        than :data:`MAX_FRAMES` frames.
    """
    if isinstance(fps, bool) or not isinstance(fps, (int, float, np.integer, np.floating)):
        raise ValueError(f"fps must be a number, got {fps!r}")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be finite and > 0, got {fps}")
    if duration is None:
        duration = span
    elif isinstance(duration, bool) or not isinstance(duration, (int, float, np.integer, np.floating)):
        raise ValueError(f"duration must be a number or None, got {duration!r}")
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be finite and > 0, got {duration}")
    frames = max(2, int(round(duration * fps)) + 1)
    if frames > MAX_FRAMES:
        raise ValueError(f"fps * duration gives {frames} frames, more than {MAX_FRAMES}; lower fps or duration")
    return frames


def playback(t, frames, fps):
    """Start time of the plan and plan seconds per second of playback.

    Parameters
    ----------
    t : ndarray (n_t + 1,)
        Time nodes of the plan.
    frames : int
        Number of animation frames.
    fps : float
        Frames per second.

    Returns
    -------
    dict
        ``t0`` and ``rate``, for the clock of the caption.
    """
    return dict(t0=float(t[0]), rate=float((t[-1] - t[0]) / ((frames - 1) / fps)))


# ----------------------------------------------------------------- view


def _camera_distance(corners, center, view, vfov_deg, aspect, margin):
    """Distance from ``center`` along unit ``view`` that frames ``corners``."""
    forward = -view
    right = np.cross(forward, [0.0, 0.0, 1.0])
    if np.linalg.norm(right) < 1e-9:
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan_v = math.tan(math.radians(vfov_deg) / 2.0)
    tan_h = aspect * tan_v
    q = corners - center
    lateral = np.maximum(np.abs(q @ right) / tan_h, np.abs(q @ up) / tan_v)
    return float(np.max(q @ view + margin * lateral))


def _view_commands(extent, d, size):
    """Commands placing the camera and the floor grid around ``extent``.

    Parameters
    ----------
    extent : ndarray (n, 3)
        Points (embedded coordinates) that must be in view.
    d : int
        Dimension of the plan (a planar plan is viewed from the front).
    size : float
        Scene size [m].

    Returns
    -------
    list
        meshcat command objects.
    """
    from meshcat.commands import SetProperty, SetTransform
    from meshcat.path import Path

    # meshcat 0.3.2's orbit controls always aim at the origin (a transform of
    # /Cameras/default moves the camera but not its target), so the plan's
    # root group is shifted to put the middle of the motion there
    lo, hi = extent.min(axis=0), extent.max(axis=0)
    center = 0.5 * (lo + hi)
    corners = np.array([[cx, cy, cz] for cx in (lo[0], hi[0]) for cy in (lo[1], hi[1]) for cz in (lo[2], hi[2])])
    # a planar plan lies in the x-z plane: look at it from the front, a bit
    # from above so the floor reads as a floor; a spatial one obliquely
    view = np.array([0.0, -1.0, 0.18]) if d < 3 else np.array([0.9, -1.5, 0.55])
    view /= np.linalg.norm(view)
    dist = max(_camera_distance(corners, center, view, _CAMERA_FOV, _FIT_ASPECT, _FIT_MARGIN), 0.05 * size)
    offset = dist * view
    center = center - [0.0, 0.0, _FIT_LIFT * 2.0 * dist * math.tan(math.radians(_CAMERA_FOV) / 2)]
    camera = Path(("Cameras", "default", "rotated", "<object>"))
    # the camera's frame is meshcat's turned back to three.js's y-up
    # convention, so a world offset (ox, oy, oz) reads (ox, oz, -oy) there
    commands = [
        SetTransform(translation(-center), Path((ROOT,))),
        SetProperty("position", [float(offset[0]), float(offset[2]), float(-offset[1])], camera),
        SetProperty("near", 1e-3 * dist, camera),
        SetProperty("far", 100.0 * (dist + size), camera),
    ]

    # the floor grid (0.5 m cells, 20 m wide) goes just below the motion,
    # shifted like the plan so its lines stay at round coordinates, and is
    # rescaled by powers of ten for scenes much larger or smaller than it
    grid_scale = 10.0 ** math.floor(math.log10(size / 2.0))
    grid = translation([-center[0], -center[1], lo[2] - 0.03 * size - center[2]])
    grid[:3, :3] *= grid_scale
    commands += [SetTransform(grid, Path(("Grid",))), SetProperty("visible", False, Path(("Axes",)))]
    if d == 1:
        # a bar has no gravity and no floor; seen edge-on the grid is clutter
        commands.append(SetProperty("visible", False, Path(("Grid",))))
    return commands


def finish(out, extent, d, size):
    """Place the camera, start the looping animation and lower the commands.

    Parameters
    ----------
    out : ffcontrol.viz.primitives.Commands
        The scene's commands and clips.
    extent : list of ndarray (3,)
        Points (embedded coordinates) that must be in view.
    d : int
        Dimension of the plan (a planar plan is viewed from the front, a
        bar without floor).
    size : float
        Scene size [m].

    Returns
    -------
    list of dict
        The lowered commands, ready to be packed.
    """
    from meshcat.animation import Animation
    from meshcat.commands import SetAnimation

    out.commands += _view_commands(np.array(extent), d, size)
    # loop forever: a one-shot clip would stop and jump back to t = 0
    out.append(SetAnimation(Animation(clips=out.clips), play=True, repetitions=math.inf))
    return [c.lower() for c in out.commands]


# ----------------------------------------------------------------- page

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
html, body {{ margin: 0; height: 100%; overflow: hidden; background: #191970; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#ffc-title {{ position: absolute; left: 0; bottom: 0; padding: 5px 10px; color: #fff;
  background: rgba(0, 0, 0, 0.45); font: 13px/1.4 sans-serif; pointer-events: none; }}
#ffc-title h1 {{ font-size: 15px; margin: 0; }}
#ffc-title .key {{ display: inline-block; width: 18px; height: 4px; margin: 0 5px 3px 0;
  vertical-align: middle; }}
</style>
</head>
<body>
<script>
(function () {{
  // errors land in the DOM so a headless browser run can check the page
  var errors = [];
  function record(message) {{
    errors.push(String(message));
    document.body.dataset.errors = JSON.stringify(errors);
  }}
  window.onerror = function (message, source, line, column) {{
    record(message + " (line " + line + ":" + column + ")");
  }};
  window.addEventListener("unhandledrejection", function (event) {{
    var r = event.reason;
    record("unhandled rejection: " + (r && r.message ? r.message : r));
  }});
  var consoleError = console.error;
  console.error = function () {{
    record("console.error: " + Array.prototype.join.call(arguments, " "));
    return consoleError.apply(console, arguments);
  }};
}})();
</script>
<div id="meshcat-pane"></div>
<div id="ffc-title">
<h1>{heading}</h1>
<div>{subtitle} &nbsp; <span id="ffc-time">t = {t0:.3f} s</span></div>
{legend}
</div>
<script>
{viewer_js}
</script>
<script>
(function () {{
  var commands = {commands};
  var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  window.viewer = viewer;
  commands.forEach(function (b64) {{
    var text = atob(b64);
    var bytes = new Uint8Array(text.length);
    for (var i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    viewer.handle_command_bytearray(bytes);
  }});
  // show the animation controls (play, pause, time scrubber) at once; the
  // long scene tree stays folded.  Cosmetic only, so a change of dat.gui's
  // internals must not break the page.
  try {{
    viewer.gui.open();
    viewer.gui.__folders["Scene"].close();
  }} catch (e) {{}}
  document.body.dataset.ready = "1";
  var frames = 0, clock = document.getElementById("ffc-time");
  function tick() {{
    frames += 1;
    document.body.dataset.frames = String(frames);
    var t = {t0!r} + {rate!r} * viewer.animator.time;
    clock.textContent = "t = " + t.toFixed(3) + " s";
    requestAnimationFrame(tick);
  }}
  requestAnimationFrame(tick);
}})();
</script>
</body>
</html>
"""


def key(color):
    """A colour swatch of the caption.

    Parameters
    ----------
    color : int
        The colour, ``0xRRGGBB``.

    Returns
    -------
    str
        An HTML ``<span>``.
    """
    return f'<span class="key" style="background:#{color:06x}"></span>'


def page_html(lowered, facts, heading, subtitle, legend):
    """The self-contained HTML page of a lowered scene.

    Parameters
    ----------
    lowered : list of dict
        Lowered meshcat commands (see :func:`finish`).
    facts : dict
        Holds ``t0`` and ``rate`` of :func:`playback`.
    heading : str
        Heading of the page (plain text).
    subtitle, legend : str
        Caption line and lines (HTML).

    Returns
    -------
    str
        The page.
    """
    import umsgpack

    packed = [base64.b64encode(umsgpack.packb(c)).decode("ascii") for c in lowered]
    return _PAGE.format(
        title=html.escape(f"{heading} - animation"),
        heading=html.escape(heading),
        subtitle=subtitle,
        legend=legend,
        t0=facts["t0"],
        rate=facts["rate"],
        viewer_js=_read_viewer_js(),
        commands=json.dumps(packed),
    )


def write_page(page, path):
    """Write an HTML page into a temporary file next to ``path`` that then replaces it.

    Parameters
    ----------
    page : str
        The page.
    path : str or os.PathLike
        File to write; its directory must exist.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = pathlib.Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(page)
        # mkstemp makes the file private; the page is a result meant to be shared
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path
