"""``ffcontrol examples``: the shipped example scenes, listed or copied."""

from __future__ import annotations

import shutil
from pathlib import Path

from ffcontrol.scene import examples_dir


def examples_command(args):
    """``ffcontrol examples``: list every example scene with its description, or copy them all.

    Parameters
    ----------
    args : argparse.Namespace
        ``copy``: the folder to copy the scenes into, or None to list them.

    Returns
    -------
    int
        0.
    """
    folder = examples_dir()
    files = sorted(folder.glob("*.toml"))
    if args.copy:
        dest = Path(args.copy)
        dest.mkdir(parents=True, exist_ok=True)
        for f in files:
            shutil.copy(f, dest / f.name)
        print(f"copied {len(files)} example scenes to {dest}")
        return 0
    import tomllib

    for f in files:
        desc = tomllib.loads(f.read_text()).get("scene", {}).get("description", "")
        print(f"{f}\n    {desc}")
    return 0
