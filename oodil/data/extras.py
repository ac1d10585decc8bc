"""Optional dependencies (the ``[ray]`` and ``[minari]`` extras): imported where used, with a
message that says what to install when they are missing."""

from __future__ import annotations

import importlib
from typing import Any


def import_extra(module: str, message: str, error: type[Exception] = ValueError) -> Any:
    """``import module``, or ``error(message)`` if it is not installed."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise error(message) from exc
