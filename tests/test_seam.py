"""The layers above the kinds never branch on a kind's name: the scene loader, the command line, the
verification, the memory estimate, the results folder, the planners' shared parts, the figures,
the animation pages and the bench ask the registry instead (docs/architecture.md)."""

import ast
from pathlib import Path

from ffcontrol import kinds

ROOT = Path(__file__).resolve().parents[1]
# the layers that dispatch; a kind's own modules (ffcontrol/kinds/, its planner) may name it
LAYERS = [
    "ffcontrol/scene.py",
    "ffcontrol/keys.py",
    "ffcontrol/api.py",
    "ffcontrol/results.py",
    "ffcontrol/memory.py",
    "ffcontrol/footprint.py",
    "ffcontrol/planner.py",
    "ffcontrol/verify/__init__.py",
    "ffcontrol/viz/*.py",
    "ffcontrol/cli*.py",
    "ffcontrol/cli/*.py",
    "ffcontrol/bench*.py",
    "ffcontrol/bench/*.py",
]


def _named_kinds(node, names):
    """The kind names a comparison or a dict literal spells out."""

    def strings(n):
        if isinstance(n, ast.Constant) and isinstance(n.value, str):
            return [n.value]
        if isinstance(n, (ast.Tuple, ast.List, ast.Set)):
            return [s for e in n.elts for s in strings(e)]
        return []

    if isinstance(node, ast.Compare):
        found = [s for part in (node.left, *node.comparators) for s in strings(part)]
    elif isinstance(node, ast.Dict):
        found = [s for k in node.keys if k is not None for s in strings(k)]
    else:
        return []
    return [s for s in found if s in names]


def test_no_layer_compares_a_kind_name():
    names = set(kinds.names())
    files = sorted({f for pattern in LAYERS for f in ROOT.glob(pattern)})
    assert len(files) > 20
    hits = []
    for f in files:
        for node in ast.walk(ast.parse(f.read_text())):
            for name in _named_kinds(node, names):
                hits.append(f"{f.relative_to(ROOT)}:{node.lineno}: {name!r}")
    assert not hits, "kind names outside the kinds:\n" + "\n".join(hits)


def test_the_check_can_say_no():
    tree = ast.parse('if scene["scene.kind"] == "beam": pass\nx = {"arm": 1}\ny = kind in ("rope", "other")')
    found = [n for node in ast.walk(tree) for n in _named_kinds(node, set(kinds.names()))]
    assert found == ["beam", "arm", "rope"] or sorted(found) == ["arm", "beam", "rope"]
