"""Rigid bodies and chains (later issues)."""
