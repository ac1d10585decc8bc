"""The ``oodil`` command (``commands``) and its sweeps (``sweep``)."""

from oodil.cli.commands import main

__all__ = ["main"]
