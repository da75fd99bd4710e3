"""Compiled C code of the pointwise CasADi functions, built in the background and kept on disk.

CasADi evaluates a ``Function`` in its virtual machine, one instruction at a time; the C code
CasADi generates for the same function, compiled, runs the same operations in the same order about
ten times faster (a spatial beam's tangent: 3200 instructions per point).  Compiling it costs about a
second, so :func:`native_function` never waits for the compiler unless asked to:

* the shared library is looked up in the cache under a key made of the function's serialised
  expression graph, CasADi's version and the compiler flags, so the same model (the same
  parameters) finds it in every later process;
* if it is missing, the C file is written and the compiler started as a detached process, which
  moves the library into the cache when it is done; meanwhile, and if no compiler exists, the
  interpreted function is used.  :class:`~flexible.models.pointwise.PointwiseFunction` switches to the
  library at the first call after it appeared.

The compiler flags keep floating-point contraction off, so the library computes bit for bit what
the interpreter computes.

The environment variable ``FFCONTROL_COMPILE`` selects the behaviour: ``auto`` (the default, as
above), ``wait`` (compile before the first use and wait for it), ``never`` (always interpret).
``FFCONTROL_CACHE`` names the cache folder (default ``$XDG_CACHE_HOME/ffcontrol``, else
``~/.cache/ffcontrol``); ``CC`` the compiler (default ``gcc``).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

MODES = ("auto", "wait", "never")
# -O1: half the compile time of -O2 for a 10 % slower tangent
FLAGS = ("-O1", "-fPIC", "-shared", "-ffp-contract=off")
#: functions this small run as fast in the interpreter as the call around them costs
MIN_INSTRUCTIONS = 64


class CompileModeError(ValueError):
    """``FFCONTROL_COMPILE`` holds a value that is not one of :data:`MODES`."""


def mode():
    """The compile mode from ``FFCONTROL_COMPILE``: ``"auto"``, ``"wait"`` or ``"never"``.

    Raises
    ------
    CompileModeError
        Any other value.
    """
    value = os.environ.get("FFCONTROL_COMPILE", "auto").strip().lower() or "auto"
    if value not in MODES:
        raise CompileModeError(f"FFCONTROL_COMPILE must be one of {', '.join(MODES)} (got {value!r})")
    return value


def cache_dir():
    """The folder of the compiled libraries (``FFCONTROL_CACHE``, else the user's cache folder)."""
    if os.environ.get("FFCONTROL_CACHE"):
        return Path(os.environ["FFCONTROL_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "ffcontrol"


def compiler():
    """Path of the C compiler (``CC``, default ``gcc``), or None if there is none."""
    return shutil.which(os.environ.get("CC", "gcc"))


def library_path(function, extra="", name=None):
    """Where the library of ``function`` is cached: a name that changes with anything it depends on.

    Parameters
    ----------
    function : casadi.Function or list of casadi.Function
        May be empty for a library of ``extra`` alone.
    extra : str, optional
        C code compiled with the functions.
    name : str, optional
        The library's name (default the function's).

    Returns
    -------
    pathlib.Path
    """
    functions = function if isinstance(function, (list, tuple)) else [function]
    key = hashlib.sha256()
    parts = [f.serialize() for f in functions]
    if functions:  # generated code changes with CasADi's version; code of ours alone does not
        import casadi as ca

        parts.append(ca.__version__)
    for part in parts + [extra, " ".join(FLAGS), sys.platform]:
        key.update(part.encode())
    return cache_dir() / f"{name or functions[0].name()}-{key.hexdigest()[:24]}.so"


class NativeBuild:
    """The compiled twin of CasADi functions: looked up, built in the background, loaded.

    Parameters
    ----------
    function : casadi.Function or list of casadi.Function
        A function of one point, or several that ``extra`` calls by their names, or none (an empty
        list) for a library of ``extra`` alone.
    extra : str, optional
        C code of ours appended to the generated file.
    name : str, optional
        The library's name in the cache (default the first function's; required without functions).

    Attributes
    ----------
    path : pathlib.Path or None
        The cached library (None: the functions are interpreted, see :func:`mode`).
    """

    def __init__(self, function, extra="", name=None):
        functions = function if isinstance(function, (list, tuple)) else [function]
        if not functions and not (extra and name):
            raise ValueError("a library without CasADi functions needs its C code and a name")
        self.name = name or functions[0].name()
        self.path = None
        self._process = None
        chosen = mode()
        # a lone small function runs as fast in the interpreter as the call around it costs
        if chosen == "never" or (not extra and functions[0].n_instructions() < MIN_INSTRUCTIONS):
            return
        path = library_path(functions, extra, name)
        if path.with_suffix(".so.failed").exists():
            return  # this compiler failed on this code before: do not retry in every process
        if not path.exists():
            cc = compiler()
            if cc is None or not _writable(path.parent):
                return  # no compiler or no cache: the interpreter it is
            self._process = _start(functions, path, cc, extra)
            if chosen == "wait":
                self._process.wait()
                self._process = None
        self.path = path

    def _ready(self):
        """The library's path once it exists, else None (still compiling, or failed)."""
        if self.path is None:
            return None
        if self._process is not None:
            if self._process.poll() is None:
                return None  # not yet: ask again at the next call
            self._process = None
        if not self.path.exists():
            self.path = None  # the compiler failed: interpret from now on
            return None
        return self.path

    def load(self):
        """The compiled function once its library exists, else None (still compiling, or failed).

        Returns
        -------
        casadi.Function or None
        """
        path = self._ready()
        if path is None:
            return None
        import casadi as ca

        return ca.external(self.name, str(path))

    def load_library(self):
        """The loaded shared library once it exists, else None (for code of ours called through ctypes).

        Returns
        -------
        ctypes.CDLL or None
        """
        path = self._ready()
        if path is None:
            return None
        import ctypes

        return ctypes.CDLL(str(path))

    def __getstate__(self):
        """The picklable state: without the compiler's process handle."""
        # the receiving process finds the library in the cache
        state = self.__dict__.copy()
        state["_process"] = None
        return state


def _writable(folder):
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK)


def _start(function, path, cc, extra=""):
    """Write the C file and start the compiler, detached: it finishes even if this process ends first."""
    functions = function if isinstance(function, (list, tuple)) else [function]
    work = Path(tempfile.mkdtemp(prefix="build-", dir=path.parent))
    source = work / f"{path.stem.rsplit('-', 1)[0]}.c"
    if functions:
        import casadi as ca

        generator = ca.CodeGenerator(source.name, {"with_header": False})
        for f in functions:
            generator.add(f)
        generator.generate(f"{work}{os.sep}")
    if extra:
        with open(source, "a") as out:
            out.write(extra)
    # the library appears under its final name only when complete (os.replace is atomic): a second
    # process compiling the same function at the same time writes the same bytes
    script = (
        f'if "$0" {" ".join(FLAGS)} "$1" -o "$2/lib.so" -lm 2>/dev/null; then mv -f "$2/lib.so" "$3"; '
        'else : > "$3.failed"; fi; rm -rf "$2"'
    )
    # one compiler at a time on the machine (a lock in the cache), at low priority: the plan keeps its core
    serial = ["flock", str(path.parent / ".compile.lock")] if shutil.which("flock") else []
    nice = ["nice", "-n", "15"] if shutil.which("nice") else []
    return subprocess.Popen(
        [*nice, *serial, "sh", "-c", script, cc, str(source), str(work), str(path)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
