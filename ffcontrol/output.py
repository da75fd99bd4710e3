"""Result folders hold one run, whole: written beside the destination, then swapped in.

A folder that ffcontrol writes carries a marker file (:data:`MARKER`).  Replacing a
folder is only allowed when it carries the marker or is empty, so that ``--out`` pointed
at a folder of the user's own by mistake is refused instead of deleted.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path

from ffcontrol.errors import InputError

MARKER = ".ffcontrol-results"


def _refuse(option, path, why):
    raise InputError(f"{option}: {path} {why}")


def check_destination(directory, option="--out"):
    """Refuse, before any work, a result folder that cannot be (re)written as a whole.

    Parameters
    ----------
    directory : str or pathlib.Path
        Where the results will go.
    option : str
        The option or key that named it, for the message.

    Raises
    ------
    ffcontrol.errors.InputError
        ``directory`` is an existing file, a folder not written by ffcontrol that is not
        empty, or a place where no folder can be created.
    """
    directory = Path(directory)
    if directory.exists() or directory.is_symlink():
        if not directory.is_dir():
            _refuse(option, directory, "is an existing file, not a folder")
        if not (directory / MARKER).is_file() and any(directory.iterdir()):
            _refuse(
                option,
                directory,
                f"is a folder that ffcontrol did not write (no {MARKER} in it); choose a new or empty folder",
            )
    _probe(directory, option)


def _probe(path, option):
    """Refuse ``path`` unless its nearest existing ancestor is a folder one can create entries in.

    Nothing is left behind: the folders that would have to be created are not created here.
    """
    ancestor = path.absolute().parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        _refuse(option, path, f"cannot be written ({ancestor} is a file, not a folder)")
    try:
        Path(tempfile.mkdtemp(prefix=".ffcontrol-probe-", dir=ancestor)).rmdir()
    except OSError as exc:
        _refuse(option, path, f"cannot be written ({exc.strerror or exc} in {ancestor})")


def check_file_destination(path, option):
    """Refuse, before any work, a file that cannot be written (a folder, or an unwritable place).

    Parameters
    ----------
    path : str or pathlib.Path
        The file to be written later.
    option : str
        The option or key that named it, for the message.

    Raises
    ------
    ffcontrol.errors.InputError
        ``path`` is a folder, or no file can be created where it points.
    """
    path = Path(path)
    if path.is_dir():
        _refuse(option, path, "is a folder, not a file")
    _probe(path, option)


def write_text_atomic(path, text):
    """Write ``text`` to ``path`` through a sibling temporary file, so the file is whole or absent.

    Parameters
    ----------
    path : str or pathlib.Path
        The file; missing parent folders are created, an existing file is replaced.
    text : str
        The whole content.
    """
    path = Path(path)
    path.absolute().parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.absolute().parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_directory(directory, what="ffcontrol"):
    """Write a folder beside ``directory`` and swap it in whole when the block succeeds.

    Yields ``(tmp, written)``: write into ``tmp``; after the block ``written`` lists
    the final paths.  The old ``directory`` (which must carry the marker or be empty,
    see :func:`check_destination`) is replaced as a unit: no file of an earlier run
    survives beside the new ones.  If the block raises, ``directory`` is left as it was
    and the temporary folder is removed.

    Parameters
    ----------
    directory : str or pathlib.Path
        The folder to (re)write.
    what : str, optional
        Recorded as ``written_by`` in the folder's marker file.

    Yields
    ------
    tmp : pathlib.Path
        The temporary folder to write into.
    written : list of pathlib.Path
        Empty inside the block; afterwards the files of the new ``directory`` (without the marker).

    Raises
    ------
    ffcontrol.errors.InputError
        ``directory`` may not be replaced (see :func:`check_destination`).
    """
    directory = Path(directory)
    check_destination(directory)
    parent = directory.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{directory.name}.new-", dir=parent))
    written = []
    old = None
    try:
        yield tmp, written
        (tmp / MARKER).write_text(json.dumps({"written_by": what}) + "\n")
        # rename is atomic on one file system; the old folder is moved aside, never mixed
        if directory.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{directory.name}.old-", dir=parent))
            os.replace(directory, old / "run")
        os.replace(tmp, directory)
        written.extend(sorted(p for p in directory.iterdir() if p.name != MARKER))
    except BaseException:
        if old is not None and (old / "run").exists() and not directory.exists():
            os.replace(old / "run", directory)
        raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
