from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture
def example():
    """Path of an example scene by its stem."""
    return lambda stem: EXAMPLES / f"{stem}.toml"
