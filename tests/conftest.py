import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture
def example():
    """Path of an example scene by its stem."""
    return lambda stem: EXAMPLES / f"{stem}.toml"


@pytest.fixture(scope="session")
def chromium():
    """Path of the headless browser the animation tests render their pages in."""
    exe = shutil.which("chromium")
    if exe is None:
        pytest.fail("chromium is not on PATH; the animation tests need it to render the page "
                    "(Debian: apt-get install chromium)")
    return exe
