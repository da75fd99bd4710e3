"""Where the independent solves of a plan run: the values ``solver.executor`` and ``--executor`` accept."""

from __future__ import annotations

import ipaddress
import json
import re
from pathlib import Path

from ffcontrol.errors import SceneError


_LABEL = r"[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?"
_HOSTNAME = re.compile(rf"(?=.{{1,253}}$){_LABEL}(?:\.{_LABEL})*")
EXECUTORS = "serial, process, dask://HOST:PORT or the path of an existing dask scheduler file"


def executor_problem(value):
    """Why ``value`` is not an executor (see ``solver.executor``), or None if it is one.

    Parameters
    ----------
    value : object
        A candidate for ``solver.executor`` or ``--executor``.

    Returns
    -------
    str or None
        The reason, phrased to follow the key's name; None for an accepted value.
    """
    if not isinstance(value, str):
        return f"must be {EXECUTORS} (got {value!r})"
    if value in ("serial", "process"):
        return None
    if value.startswith("dask://"):
        host, colon, port = value[len("dask://") :].rpartition(":")
        if not colon:
            return f"must be dask://HOST:PORT with a port (got {value!r})"
        if host.startswith("[") and host.endswith("]"):
            try:
                ipaddress.IPv6Address(host[1:-1])
            except ValueError:
                return f"{host} is not an IPv6 address (got {value!r})"
        elif re.fullmatch(r"[0-9.]+", host):
            try:
                ipaddress.IPv4Address(host)
            except ValueError:
                return f"{host!r} is not an IPv4 address (got {value!r})"
        elif not _HOSTNAME.fullmatch(host):
            return f"{host!r} is not a host name (got {value!r})"
        if not (port.isascii() and port.isdigit() and len(port) <= 5) or not 1 <= int(port) <= 65535:
            return f"the port must be an integer 1..65535 (got {value!r})"
        return None
    path = Path(value)
    try:
        found = "" if path.is_file() else ": a folder" if path.is_dir() else ": no such file"
    except (OSError, ValueError):  # a name too long, a NUL character
        found = ": not a file name"
    if not value or found:
        return f"must be {EXECUTORS} (got {value!r}{found if value else ''})"
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return f"{value} is not a dask scheduler file (cannot read it as JSON: {str(exc).splitlines()[0]})"
    if not isinstance(data, dict) or not isinstance(data.get("address"), str) or "://" not in data["address"]:
        return f'{value} is not a dask scheduler file (no "address" such as "tcp://HOST:PORT" in it)'
    return None


def check_executor(value, key="solver.executor"):
    """Refuse anything but an executor ``solver.executor`` accepts; returns ``value``.

    Parameters
    ----------
    value : str
        ``serial``, ``process``, ``dask://HOST:PORT`` (host name, IPv4 address or bracketed IPv6
        address; port 1..65535) or the path of an existing scheduler file (a JSON object with an
        ``address``).
    key : str
        The key or option the value came from, for the message.

    Raises
    ------
    SceneError
        Naming ``key``.
    """
    problem = executor_problem(value)
    if problem is not None:
        raise SceneError(f"{key}: {problem}")
    return value


def open_pool(options, jobs):
    """The pool for independent jobs: ``(executor or None for serial, description, close)``.

    Parameters
    ----------
    options : object
        With ``spec`` (``"serial"``, ``"process"``, ``"dask://HOST:PORT"``, a scheduler file, or an
        executor to use as it is, which is left open), ``workers`` (jobs at once), ``timeout``
        (seconds a dask scheduler has to answer) and ``key`` (where the spec came from, for the
        messages); :class:`ffcontrol.transport_problem.ExecutorOptions` is one.
    jobs : int
        How many jobs there are: more processes would only idle (and a fork per worker is not free).

    Returns
    -------
    executor : concurrent.futures.Executor or None
    description : str
    close : callable

    Raises
    ------
    SceneError
        dask is not installed, or no scheduler answers within the timeout, naming ``options.key``.
    """
    import concurrent.futures as cf

    spec, key = options.spec, options.key
    if not isinstance(spec, str):
        return spec, type(spec).__name__, lambda: None
    n = min(options.workers, jobs)
    if spec == "serial" or n == 1:
        return None, "serial", lambda: None
    if spec == "process":
        pool = cf.ProcessPoolExecutor(max_workers=n)
        return pool, f"process pool ({n} workers)", pool.shutdown
    try:
        from distributed import Client  # dask is optional: only a scene that asks for it needs it
    except ImportError:
        raise SceneError(f"{key}: {spec} needs dask.distributed (pip install 'ffcontrol[dask]')") from None
    if spec.startswith("dask://"):
        address = f"tcp://{spec[len('dask://') :]}"
    else:  # a scheduler file, checked when the scene was read; read it once, never wait for it
        try:
            address = json.loads(Path(spec).read_text())["address"]
        except (OSError, ValueError, KeyError, TypeError):
            raise SceneError(f"{key}: {spec} is no longer a readable dask scheduler file") from None
    timeout = options.timeout
    try:
        client = Client(address, timeout=timeout, set_as_default=False)
    except OSError:  # refused, unreachable, unknown host, or no answer in time
        hint = " (solver.executor_timeout)" if key == "solver.executor" else ""
        raise SceneError(f"{key}: no dask scheduler answers at {address} within {timeout:g} s{hint}") from None
    pool = client.get_executor()

    def close():
        pool.shutdown()
        client.close()

    return pool, f"dask ({spec})", close
