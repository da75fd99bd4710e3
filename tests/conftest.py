import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

try:
    from hypothesis import settings as _hypothesis_settings
except ImportError:  # the property tests that need it say so themselves
    pass
else:
    # the defaults of every Hypothesis test (a test's own @settings still win): no deadline, which
    # would be a wall-clock assertion, and the same examples on every run, so a test cannot flake
    _hypothesis_settings.register_profile("ffcontrol", deadline=None, derandomize=True, database=None)
    _hypothesis_settings.load_profile("ffcontrol")


@pytest.fixture
def example():
    """Path of an example scene by its stem."""
    return lambda stem: EXAMPLES / f"{stem}.toml"


@pytest.fixture(scope="session")
def chromium():
    """Path of the headless browser the animation tests render their pages in.

    Without ``chromium`` on PATH the browser tests are skipped with the install hint; with
    ``FFCONTROL_REQUIRE_BROWSER=1`` (set by ``.ci/run``) they fail instead, so that CI cannot
    pass without having rendered the pages.
    """
    exe = shutil.which("chromium")
    if exe is None:
        message = (
            "chromium is not on PATH; the browser tests need it to render the animation pages "
            "(Debian: apt-get install chromium)"
        )
        if os.environ.get("FFCONTROL_REQUIRE_BROWSER", "") not in ("", "0"):
            pytest.fail(message + " [FFCONTROL_REQUIRE_BROWSER is set]")
        pytest.skip(message)
    return exe


# The suite interprets the models' CasADi functions: compiling each model's C code in the background
# would compete with the tests for the machine's cores.  tests/test_native.py covers the compiled path.
os.environ.setdefault("FFCONTROL_COMPILE", "never")
