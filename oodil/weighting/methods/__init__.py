"""The compared methods, one module each: its adapter (a `oodil.weighting.method.WeightMethod`),
its names in ``METHODS`` and, for the baselines, the method itself. Every module here is
imported and its ``METHODS`` handed on in ``FOUND`` (modules in name order), which the registry
registers, so a new method is one new file."""

from __future__ import annotations

import importlib
import pkgutil

FOUND: tuple = tuple(
    method
    for module in sorted(m.name for m in pkgutil.iter_modules(__path__))
    for method in getattr(importlib.import_module(f"{__name__}.{module}"), "METHODS", ()))
