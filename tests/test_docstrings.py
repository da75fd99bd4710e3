"""Every public function, class and method of the packages carries a numpydoc docstring.

The test imports each module of ``ffcontrol``, ``flexible`` and ``multibody`` and inspects what it
defines (nothing is run): a public function, class, method or property must have a docstring; a
function or method that takes parameters must list every one of them in a ``Parameters`` section,
and that section may name no parameter the signature does not have.  A class documents the
parameters of its constructor in its own docstring (or in its ``__init__``'s); a dataclass or a
named tuple may document its fields under ``Attributes`` instead, as a result record does.

Functions without parameters, properties and dunder methods may have a one-line docstring.  A
method that overrides one of a base class in these packages inherits that method's docstring
when it has none of its own, as the rendered documentation does.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import os
import pkgutil
import re

import pytest

PACKAGES = ("ffcontrol", "flexible", "multibody")

# heavy packages a module may import at its top level; a module whose import fails for want of one
# of them is skipped (and named in the failure message), any other import error fails the test
OPTIONAL = {"exudyn", "pinocchio", "meshcat", "casadi", "control", "matplotlib"}

# modules being rewritten at the moment (a package stands for all its modules); they are checked
# once rewritten, when this set is emptied
PENDING = {"ffcontrol.cli", "ffcontrol.bench"}

_PARAMETER_SECTIONS = ("Parameters", "Other Parameters")
_DASHES = re.compile(r"-{3,}\s*$")


def _pending(name):
    parts = name.split(".")
    return any(".".join(parts[:i]) in PENDING for i in range(1, len(parts) + 1))


def _modules():
    """The importable, public, non-pending modules of the packages, and the ones skipped."""
    modules, skipped = [], []
    for package in PACKAGES:
        root = importlib.import_module(package)
        names = [package] + [info.name for info in pkgutil.walk_packages(root.__path__, package + ".")]
        for name in names:
            # a private module's content is private; __main__ would run the command line
            if any(part.startswith("_") for part in name.split(".")) or _pending(name):
                continue
            try:
                modules.append(importlib.import_module(name))
            except ModuleNotFoundError as exc:
                if (exc.name or "").split(".")[0] not in OPTIONAL:
                    raise
                skipped.append(f"{name} (needs {exc.name})")
    return modules, skipped


def _sections(doc):
    """Map each numpydoc section title of a cleaned docstring to its body lines."""
    sections, title = {}, None
    lines = doc.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if i + 1 < len(lines) and line.strip() and not line[0].isspace() and _DASHES.match(lines[i + 1]):
            title = line.strip()
            sections[title] = []
            i += 2
            continue
        if title is not None:
            sections[title].append(line)
        i += 1
    return sections


def _entries(sections, titles):
    """Names listed by the unindented entry lines (``a, b : type``) of the given sections."""
    names = []
    for title in titles:
        for line in sections.get(title, ()):
            if not line.strip() or line[0].isspace():
                continue
            head = line.split(" :", 1)[0]
            names += [part.strip() for part in head.split(",") if part.strip()]
    return names


def _coverage(parameters, sections, titles):
    """What a docstring's sections miss of the parameters, and what they name that is not one."""
    entries = _entries(sections, titles)
    plain = {name for name in entries if not name.startswith("*")}
    kinds = {p.name: p.kind for p in parameters}
    missing = []
    for p in parameters:
        if p.kind is p.VAR_POSITIONAL:
            ok = any(e.startswith("*") and not e.startswith("**") for e in entries)
        elif p.kind is p.VAR_KEYWORD:
            ok = any(e.startswith("**") for e in entries)
        else:
            ok = p.name in plain
        if not ok:
            missing.append(("*" if p.kind is p.VAR_POSITIONAL else "**" if p.kind is p.VAR_KEYWORD else "") + p.name)
    stale = []
    for e in entries:
        if e.startswith("**"):
            ok = inspect.Parameter.VAR_KEYWORD in kinds.values()
        elif e.startswith("*"):
            ok = inspect.Parameter.VAR_POSITIONAL in kinds.values()
        else:
            ok = kinds.get(e) not in (None, inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
        if not ok:
            stale.append(e)
    return missing, stale


def _parameters(func, bound):
    """The documented parameters of a function: not ``self``/``cls``, not ``_private``."""
    try:
        parameters = list(inspect.signature(func).parameters.values())
    except (TypeError, ValueError):
        return []
    if bound and parameters:
        parameters = parameters[1:]
    return [p for p in parameters if not p.name.startswith("_")]


def _defined_in(func, module):
    """Whether a function's code is in the module's file (not generated by a decorator)."""
    code = getattr(inspect.unwrap(func), "__code__", None)
    return (
        code is not None
        and module.__file__ is not None
        and os.path.realpath(code.co_filename) == os.path.realpath(module.__file__)
    )


def _own_doc(obj):
    doc = obj.__dict__.get("__doc__") if isinstance(obj, type) else getattr(obj, "__doc__", None)
    return inspect.cleandoc(doc) if doc and doc.strip() else None


def _project(cls):
    return cls.__module__.split(".")[0] in PACKAGES


def _method_doc(cls, name):
    """A method's docstring, else the one of the same method in a base class of the packages."""
    for base in cls.__mro__:
        if name in vars(base) and _project(base):
            doc = _own_doc(_function_of(vars(base)[name]) or vars(base)[name])
            if doc:
                return doc
    return None


def _function_of(attr):
    """The function behind a class attribute, or None for a property or a plain value."""
    if isinstance(attr, (staticmethod, classmethod)):
        return attr.__func__
    if isinstance(attr, property):
        return attr.fget
    if isinstance(attr, functools.cached_property):
        return attr.func
    if inspect.isfunction(attr):
        return attr
    return None


def _is_record(cls):
    return dataclasses.is_dataclass(cls) or (issubclass(cls, tuple) and hasattr(cls, "_fields"))


def _check_function(where, func, bound, doc, problems):
    if doc is None:
        problems.append(f"{where}: no docstring")
        return
    parameters = _parameters(func, bound)
    sections = _sections(doc)
    if parameters and not any(t in sections for t in _PARAMETER_SECTIONS):
        problems.append(f"{where}: no Parameters section (for {', '.join(p.name for p in parameters)})")
        return
    missing, stale = _coverage(parameters, sections, _PARAMETER_SECTIONS)
    problems += [f"{where}: parameter {name!r} not in Parameters" for name in missing]
    problems += [f"{where}: Parameters names {name!r}, which is not a parameter" for name in stale]


def _constructor(cls):
    """The project ``__init__`` a class is built by, or None (a builtin's, a record's, a Protocol's)."""
    # typing gives a Protocol class an ``__init__(self, *args, **kwargs)`` of its own; a Protocol
    # describes an interface and is not built, so it has no constructor parameters to document
    if getattr(cls, "_is_protocol", False):
        return None
    for base in cls.__mro__:
        if "__init__" in vars(base):
            init = vars(base)["__init__"]
            if inspect.isfunction(init) and _project(base) and not _is_record(base):
                return init
            return None
    return None


def _check_class(where, cls, module, problems):
    doc = _own_doc(cls)
    # a dataclass without a docstring is given its signature as one
    if doc is None or (dataclasses.is_dataclass(cls) and doc.startswith(cls.__name__ + "(")):
        problems.append(f"{where}: no docstring")
    else:
        sections = _sections(doc)
        if _is_record(cls):
            parameters = _parameters(cls, bound=False)
            titles = _PARAMETER_SECTIONS + ("Attributes",)
            missing, _ = _coverage(parameters, sections, titles)
            _, stale = _coverage(parameters, sections, _PARAMETER_SECTIONS)
            # an attribute may also be a property or a class attribute of the record
            fields = {p.name for p in parameters}
            stale += [
                name for name in _entries(sections, ("Attributes",)) if name not in fields and not hasattr(cls, name)
            ]
            problems += [f"{where}: field {name!r} not in Parameters or Attributes" for name in missing]
            problems += [f"{where}: Parameters or Attributes names {name!r}, which is not a field" for name in stale]
        else:
            init = _constructor(cls)
            parameters = _parameters(init, bound=True) if init is not None else []
            init_doc = _own_doc(init) if init is not None else None
            init_sections = _sections(init_doc) if init_doc else {}
            merged = {t: sections.get(t, []) + init_sections.get(t, []) for t in _PARAMETER_SECTIONS}
            if parameters and not any(t in sections or t in init_sections for t in _PARAMETER_SECTIONS):
                problems.append(f"{where}: no Parameters section (for {', '.join(p.name for p in parameters)})")
            else:
                missing, stale = _coverage(parameters, merged, _PARAMETER_SECTIONS)
                problems += [f"{where}: parameter {name!r} not in Parameters" for name in missing]
                problems += [f"{where}: Parameters names {name!r}, which is not a parameter" for name in stale]
    for name, attr in vars(cls).items():
        dunder = name.startswith("__") and name.endswith("__")
        if name == "__init__" or (name.startswith("_") and not dunder):
            continue
        func = _function_of(attr)
        if func is None or not _defined_in(func, module):
            continue
        method = f"{where}.{name}"
        doc = _method_doc(cls, name)
        # a property or a dunder method may say in one line what it is; a dunder method that
        # does have a Parameters section is held to it
        one_line = isinstance(attr, (property, functools.cached_property)) or (
            dunder and not any(t in _sections(doc or "") for t in _PARAMETER_SECTIONS)
        )
        if one_line:
            if doc is None:
                problems.append(f"{method}: no docstring")
        else:
            _check_function(method, func, not isinstance(attr, staticmethod), doc, problems)


def _problems(module):
    """Every problem of the public functions and classes a module defines, one line each."""
    problems, seen = [], set()
    for name, obj in vars(module).items():
        if name.startswith("_") or id(obj) in seen or getattr(obj, "__module__", None) != module.__name__:
            continue
        seen.add(id(obj))
        # a decorated function (functools.wraps, lru_cache) is checked by what it wraps
        target = inspect.unwrap(obj) if callable(obj) and hasattr(obj, "__wrapped__") else obj
        where = f"{module.__name__}.{getattr(obj, '__qualname__', name)}"
        if inspect.isclass(obj):
            _check_class(where, obj, module, problems)
        elif inspect.isfunction(target):
            _check_function(where, target, False, _own_doc(obj) or _own_doc(target), problems)
    return problems


def test_every_public_name_has_a_numpydoc_docstring():
    modules, skipped = _modules()
    assert modules, "no module found"
    problems = [p for module in modules for p in _problems(module)]
    assert not problems, (
        f"{len(problems)} docstring problems"
        + (f" (skipped {', '.join(skipped)})" if skipped else "")
        + ":\n"
        + "\n".join(problems)
    )


@pytest.mark.parametrize(
    "doc, expected",
    [
        (
            "Sum.\n\nParameters\n----------\na, b : float\n    Terms.\n*rest\n**options\n    Passed on.\n",
            ["a", "b", "*rest", "**options"],
        ),
        ("Sum.\n\nParameters\n----------\nx : int\n\nReturns\n-------\ny : int\n", ["x"]),
        ("Sum of ``x``.\n", []),
    ],
)
def test_parameter_entries_are_read(doc, expected):
    assert _entries(_sections(doc), _PARAMETER_SECTIONS) == expected


def test_missing_and_stale_parameters_are_told():
    def f(a, b, *args, c=1, **kwargs):
        pass

    doc = "F.\n\nParameters\n----------\na : int\nbb : int\n*args\n**options\n"
    missing, stale = _coverage(_parameters(f, False), _sections(doc), _PARAMETER_SECTIONS)
    assert missing == ["b", "c"] and stale == ["bb"]
