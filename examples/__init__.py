"""Example scenes shipped with ffcontrol (the top-level ``examples/`` folder)."""
