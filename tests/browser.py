"""Headless Chromium for the animation tests: run a page, read what its script wrote into ``<body>``."""

import re
import subprocess

import pytest

BROWSER_TIMEOUT = 60


def run_chromium(exe, tmp_path, page, *mode, window="1024,768", js_errors=False):
    """Run ``page`` in headless Chromium with ``mode`` (``--dump-dom``, ``--screenshot=...``); its stdout.

    With ``js_errors`` Chromium logs to stderr and an uncaught JavaScript error fails the test.
    """
    profile = tmp_path / f"profile-{len(list(tmp_path.iterdir()))}"
    logging = ["--enable-logging=stderr", "--v=0"] if js_errors else []
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu",
           "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--no-first-run", "--disable-quic", *logging,
           f"--user-data-dir={profile}", f"--window-size={window}",
           "--virtual-time-budget=3000", *mode, page.resolve().as_uri()]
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
