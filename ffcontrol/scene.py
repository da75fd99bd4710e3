"""Scene files: the whole problem in one TOML file, validated key by key.

A scene is flattened into dotted keys (``rope.EA``, ``time.end`` ...).  The
schema below is the single source of truth for keys, types, units,
defaults and which keys apply to which kinds; ``docs/scenes.md`` lists it
(:func:`schema_markdown` generates its table).  Every error is a
:class:`SceneError` whose one-line message starts with the offending key.
"""

from __future__ import annotations

import dataclasses
import difflib
import tomllib
from pathlib import Path

from ffcontrol import kinds
from ffcontrol.errors import SceneError
from ffcontrol.keys import HEAD, TAIL, UNIVERSAL, Key, check_value, LARGEST, SMALLEST

__all__ = [
    "Scene",
    "SceneError",
    "examples_dir",
    "load_scene",
    "parse_value",
    "scene_from_dict",
    "schema",
    "schema_markdown",
]

_BUILT = {}


def _kind_key(registered):
    return Key(
        "scene.kind",
        "choice",
        None,
        "What the scene describes: " + "; ".join(k.summary for k in registered) + "; default from the tables present.",
        choices=tuple(k.name for k in registered),
    )


def schema():
    """Every scene key, in the order they are checked: the shared keys around each kind's own.

    A key applies to the kinds that define it or take it (:attr:`ffcontrol.kinds.Kind.uses`);
    its ``when`` says so.  The schema follows the registry: a kind registered later adds its keys.
    """
    registered = kinds.kinds()
    names = tuple(k.name for k in registered)
    if _BUILT.get("names") != names:
        own = [(k, key) for k in registered for key in k.keys()]
        keys = [*HEAD[:2], _kind_key(registered), *HEAD[2:], *(key for _, key in own), *TAIL]
        owner = {key.path: k for k, key in own}
        out = []
        universal = tuple(u + "." for u in UNIVERSAL)  # as keys.matches, one startswith for all of them
        for key in keys:
            if key.path != "scene.kind" and not (key.path + ".").startswith(universal):
                taking = tuple(k.name for k in registered if k is owner.get(key.path) or k.takes(key.path))
                key = dataclasses.replace(key, when={"scene.kind": taking, **key.when})
            out.append(key)
        by_path = {k.path: k for k in out}
        tables = {p.rsplit(".", 1)[0] for p in by_path if "." in p} | {
            ".".join(p.split(".")[:i]) for p in by_path for i in range(1, p.count(".") + 1)
        }
        _BUILT.update(names=names, schema=out, keys=by_path, tables=tables)
    return _BUILT["schema"]


def __getattr__(name):
    # SCHEMA, KEYS and TABLES follow the registry of kinds, so they are computed when asked for
    if name in ("SCHEMA", "KEYS", "TABLES"):
        schema()
        return _BUILT[{"SCHEMA": "schema", "KEYS": "keys", "TABLES": "tables"}[name]]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _flatten(table, prefix=""):
    out = {}
    for name, value in table.items():
        path = f"{prefix}{name}"
        if isinstance(value, dict) and not (path in _BUILT["keys"] and _BUILT["keys"][path].kind == "table"):
            if path not in _BUILT["tables"]:
                raise SceneError(_unknown(path, "table"))
            out.update(_flatten(value, path + "."))
        else:
            out[path] = value
    return out


def _unknown(path, what="key"):
    close = difflib.get_close_matches(path, list(_BUILT["keys"]) + sorted(_BUILT["tables"]), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"{path}: unknown {what}{hint}"


def parse_value(text):
    """Value of ``--set KEY=VALUE``: a TOML value, else the plain string.

    Parameters
    ----------
    text : str
        The ``VALUE`` part.

    Returns
    -------
    object
        The parsed TOML value (number, boolean, string, list ...), or ``text`` itself when it is
        not valid TOML (so ``--set rope.name=a`` needs no quotes).
    """
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


class Scene(dict):
    """Validated scene: a dict of every applicable dotted key to its value.

    Use :func:`load_scene` or :func:`scene_from_dict` to build one.
    """

    @property
    def dim(self):
        """Fields per node: the spatial dimension of a rope, 3 for a planar beam (the kind says)."""
        return kinds.get(self["scene.kind"]).fields(self)

    def get(self, key, default=None):
        """The value of ``key``, or ``default`` if the scene has no such key.

        Parameters
        ----------
        key : str
            A dotted key.
        default : object, optional
            Returned for a key that does not apply to the scene (may be given by keyword).

        Returns
        -------
        object
        """
        return super().get(key, default)


def scene_from_dict(data, overrides=(), name=None):
    """Validate a nested dict (a parsed TOML document) and apply overrides.

    Parameters
    ----------
    data : dict
        Nested tables as read from TOML.
    overrides : iterable of str
        ``KEY=VALUE`` items; ``KEY`` is a dotted key, ``VALUE`` a TOML value.
    name : str, optional
        Default for ``scene.name``.

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
    """
    known = schema()
    flat = _flatten(data)
    for item in overrides:
        if "=" not in item:
            raise SceneError(f"{item}: an override must look like KEY=VALUE")
        k, v = item.split("=", 1)
        k = k.strip()
        table, _, entry = k.rpartition(".")
        keys = _BUILT["keys"]
        if k not in keys and table in keys and keys[table].kind == "table" and entry:
            # one entry of a table: --set rope.law_parameters.c=2.0
            current = flat.get(table)
            flat[table] = {**(current if isinstance(current, dict) else {}), entry: parse_value(v.strip())}
            continue
        if k not in keys:
            raise SceneError(_unknown(k))
        flat[k] = parse_value(v.strip())
    for k in flat:
        if k not in _BUILT["keys"]:
            raise SceneError(_unknown(k))
    if "scene.kind" not in flat:
        flat["scene.kind"] = min((k for k in kinds.kinds() if k.claims(data, flat)), key=lambda k: k.infer_rank).name
    # vectors have one component per field: the spatial dimension for a rope, (x, y, theta) for a beam
    value = flat["scene.kind"]
    kind = kinds.get(value) if isinstance(value, str) and value in kinds.names() else None
    dim = (
        kind.fields(flat)
        if kind is not None
        else (len(flat["gravity"]) if isinstance(flat.get("gravity"), list) else 2)
    )
    scene = Scene()
    # keys in schema order so that `when` conditions see their controlling key first
    for key in known:
        applies = all(scene.get(ctrl) in allowed for ctrl, allowed in key.when.items())
        if key.path in flat:
            if not applies:
                ctrl = ", ".join(f"{c} = {scene.get(c)!r}" for c in key.when)
                raise SceneError(f"{key.path}: does not apply when {ctrl}")
            scene[key.path] = check_value(key, flat[key.path], dim)
        elif applies:
            if key.required:
                raise SceneError(f"{key.path}: missing (required{', ' + key.unit if key.unit else ''})")
            scene[key.path] = key.default
    if scene["scene.name"] is None:
        scene["scene.name"] = name or "scene"
    _cross_checks(scene)
    return scene


def _cross_checks(scene):
    if not scene["time.end"] > scene["time.start"]:
        raise SceneError(
            f"time.end: must be greater than time.start (got {scene['time.end']!r} <= {scene['time.start']!r})"
        )
    if scene.get("time.elements") is not None:
        # a time step must be representable: not below SMALLEST, nor below the resolution of the times
        h = (scene["time.end"] - scene["time.start"]) / scene["time.elements"]
        least = max(SMALLEST, 1e-9 * max(abs(scene["time.start"]), abs(scene["time.end"])))
        if not h >= least:
            raise SceneError(
                f"time.elements: a time step (time.end - time.start) / time.elements = {h:.3g} s is "
                f"below {least:.3g} s, too short to compute with; use fewer elements or a longer "
                f"window (got {scene['time.elements']})"
            )
    for prefix in ("trajectory", "rope.end.force"):
        if scene.get(f"{prefix}.kind") in ("line", "helix", "arc") and scene.get(f"{prefix}.tf") is not None:
            if not scene[f"{prefix}.tf"] > scene[f"{prefix}.t0"]:
                raise SceneError(f"{prefix}.tf: must be greater than {prefix}.t0 (got {scene[prefix + '.tf']!r})")
    if scene.get("trajectory.noise.amplitude", 0) > 0 and scene.get("time.elements") is not None:
        t0, tf = scene.get("trajectory.t0"), scene.get("trajectory.tf")
        if t0 is not None and not scene["time.start"] <= t0 < tf <= scene["time.end"]:
            raise SceneError(
                f"trajectory.noise.amplitude: the perturbed motion [trajectory.t0, trajectory.tf] = "
                f"[{t0:g}, {tf:g}] s must lie in the time window [{scene['time.start']:g}, "
                f"{scene['time.end']:g}] s"
            )
        h = (scene["time.end"] - scene["time.start"]) / scene["time.elements"]
        if scene["trajectory.noise.spacing"] < h:
            raise SceneError(
                f"trajectory.noise.spacing: must be at least the time step (time.end - time.start) / "
                f"time.elements = {h:.4g} s, finer noise is not resolved (got "
                f"{scene['trajectory.noise.spacing']!r})"
            )
    # directions are normalised further on: a zero one (or one whose square underflows) has no direction
    for k in ("rope.direction", "trajectory.axis", "pose.axis"):
        if scene.get(k) is not None and not sum(x * x for x in scene[k]) > 0:
            raise SceneError(f"{k}: must not be zero (got {scene[k]!r})")
    if (
        scene.get("trajectory.kind") == "arc"
        and scene.get("trajectory.origin") == "absolute"
        and scene["trajectory.start"][:2] == scene["trajectory.center"]
    ):
        raise SceneError(
            f"trajectory.center: must differ from the start point of the arc (got {scene['trajectory.center']!r})"
        )
    if scene.get("trajectory.noise.amplitude", 0) > 0 and scene.get("trajectory.kind") == "constant":
        raise SceneError("trajectory.noise.amplitude: needs a moving trajectory (kind line or helix)")
    kind = kinds.get(scene["scene.kind"])
    if scene.get("solver.linear_solver") is not None and scene["solver.linear_solver"] not in kind.linear_solvers:
        raise SceneError(
            f"solver.linear_solver: must be one of {', '.join(kind.linear_solvers)} for scene.kind = {kind.name!r} "
            f"(got {scene['solver.linear_solver']!r})"
        )
    if "solver.method" in scene:
        if scene["solver.method"] is None:
            scene["solver.method"] = kind.methods[0]
        elif scene["solver.method"] not in kind.methods:
            raise SceneError(
                f"solver.method: must be one of {', '.join(kind.methods)} for scene.kind = {kind.name!r} "
                f"(got {scene['solver.method']!r})"
            )
    kind.validate(scene)
    if scene.get("trajectory.kind") == "helix" and scene.dim != 3:
        raise SceneError(f"trajectory.kind: helix needs a 3-D scene (gravity has {scene.dim} components)")


def examples_dir():
    """Folder of the shipped example scenes.

    An installed ffcontrol carries them as the package ``ffcontrol.examples``
    (the top-level ``examples/`` folder); a source tree used without
    installing has them next to the package.

    Returns
    -------
    pathlib.Path
    """
    from importlib.resources import files

    try:
        return Path(files("ffcontrol.examples"))
    except ModuleNotFoundError:
        import ffcontrol

        return Path(ffcontrol.__file__).resolve().parents[1] / "examples"


def load_scene(path, overrides=()):
    """Read, validate and return the scene in ``path`` (TOML).

    Parameters
    ----------
    path : str or pathlib.Path
        A scene file; its stem is the default ``scene.name``.
    overrides : iterable of str, optional
        ``KEY=VALUE`` items applied after reading (as ``--set``).

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        The file cannot be read, is not valid TOML, or fails validation.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SceneError(f"{path}: cannot read scene file ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: not valid TOML ({exc})") from None
    return scene_from_dict(data, overrides, name=path.stem)


def _toml(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def _range(key):
    """The values a number key accepts, for the reference table: ``[low, high]``, ``≥ low``."""
    if key.kind not in ("float", "int"):
        return ""
    low = (SMALLEST if key.kind == "float" else 1) if key.positive else 0 if key.nonnegative else key.minimum
    high = key.maximum
    if key.kind == "float":
        low, high = -LARGEST if low is None else low, LARGEST if high is None else high
    if low is None:
        return "" if high is None else f"≤ {high:.4g}"
    return f"≥ {low:.4g}" if high is None else f"[{low:.4g}, {high:.4g}]"


def schema_markdown():
    """The key reference as a Markdown table (used for docs/scenes.md)."""
    rows = ["| key | type | unit | default | range | applies when | meaning |", "|---|---|---|---|---|---|---|"]
    for k in schema():
        # choices read from a registry show the built-in ones: the table must not depend on what is installed
        documented = getattr(k.choices, "documented", None)
        kind = (
            k.kind
            if k.kind != "choice"
            else " \\| ".join([f"`{c}`" for c in documented or k.choices] + (["a plugin's law"] if documented else []))
        )
        default = "required" if k.required else ("—" if k.default is None else f"`{_toml(k.default)}`")
        when = "; ".join(f"`{c}` ∈ {{{', '.join(v)}}}" for c, v in k.when.items()) or "always"
        rows.append(f"| `{k.path}` | {kind} | {k.unit} | {default} | {_range(k)} | {when} | {k.doc} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(schema_markdown())
