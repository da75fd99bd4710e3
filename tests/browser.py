"""Headless Chromium for the animation tests: run a page, read what its script wrote into ``<body>``."""

import re
import subprocess

import pytest

# A guard against a hung browser only, not a performance limit: on a loaded machine one software-WebGL
# run of a meshcat page has taken 100 s (Chromium's virtual time does not bound the frames it renders).
BROWSER_TIMEOUT = 300
# The window a DOM dump renders in: what is read back is the page's state, not its pixels, and software
# WebGL costs in proportion to the pixels of every frame (measured 6-7 s here against 15-100 s at 1024 x 768).
DOM_WINDOW = "480,360"


def run_chromium(exe, tmp_path, page, *mode, window=None, js_errors=False, virtual_ms=1000):
    """Run ``page`` in headless Chromium with ``mode`` (``--dump-dom``, ``--screenshot=...``); its stdout.

    ``window`` defaults to 1024 x 768 for a screenshot and to the small ``DOM_WINDOW`` otherwise.
    ``virtual_ms`` is the page's (virtual) time before the dump: a WebGL page renders in software
    here, frame by frame in real time, so a second is enough to be ready and draw frames.
    With ``js_errors`` Chromium logs to stderr and an uncaught JavaScript error fails the test.
    """
    if window is None:
        window = "1024,768" if any(m.startswith("--screenshot") for m in mode) else DOM_WINDOW
    profile = tmp_path / f"profile-{len(list(tmp_path.iterdir()))}"
    logging = ["--enable-logging=stderr", "--v=0"] if js_errors else []
    cmd = [
        exe,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--disable-quic",
        *logging,
        f"--user-data-dir={profile}",
        f"--window-size={window}",
        f"--virtual-time-budget={virtual_ms}",
        *mode,
        page.resolve().as_uri(),
    ]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=BROWSER_TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.fail(f"chromium did not finish within {BROWSER_TIMEOUT} s: {' '.join(cmd)}")
    assert proc.returncode == 0, f"chromium failed ({proc.returncode}):\n{proc.stderr[-3000:]}"
    if js_errors:
        console = [line for line in proc.stderr.splitlines() if "CONSOLE" in line and "Uncaught" in line]
        assert console == [], "JavaScript errors:\n" + "\n".join(console)
    return proc.stdout


def body_data(dom):
    """The data-* attributes of <body> in a dumped DOM."""
    m = re.search(r"<body([^>]*)>", dom)
    assert m, "no <body> in the dumped DOM"
    attrs = dict(re.findall(r'data-([\w-]+)="([^"]*)"', m.group(1)))
    return {k: v.replace("&quot;", '"').replace("&amp;", "&") for k, v in attrs.items()}
