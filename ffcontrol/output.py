"""Result files appear completely or not at all."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path


@contextlib.contextmanager
def atomic_directory(directory):
    """Write files into a temporary directory; move them into ``directory`` on success.

    Yields ``(tmp, written)``: write into ``tmp``; after the block ``written``
    lists the final paths.  If the block raises, nothing reaches ``directory``
    and the temporary directory is removed.
    """
    directory = Path(directory)
    directory.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".ffcontrol-", dir=directory.parent))
    written = []
    try:
        yield tmp, written
        directory.mkdir(parents=True, exist_ok=True)
        for f in sorted(tmp.iterdir()):
            os.replace(f, directory / f.name)
            written.append(directory / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
