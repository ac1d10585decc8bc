"""The imitation algorithms, found, not listed: every module here but ``base`` hands its
``ALGORITHMS`` (``oodil.imitators.base.Algorithm``) to ``IMITATORS``, and `register` adds one
from elsewhere (a test, a notebook). ``imitate.algorithm`` and ``transfer.algorithm`` name
the one each stage uses; `load_policy` loads a saved policy of any of them without running
code from the file.
"""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path
from typing import Any

from oodil.data.names import check_path_name
from oodil.imitators.base import STAGES, Algorithm, Imitator

__all__ = ["IMITATORS", "Algorithm", "Imitator", "check_algorithm", "imitator_for",
           "load_policy", "register"]

IMITATORS: dict[str, Algorithm] = {}


def register(algorithm: Algorithm) -> Algorithm:
    """Add an algorithm to ``IMITATORS``; a name taken, or no safe path name (saved models
    record it), is refused."""
    check_path_name(algorithm.name, "imitation algorithm name")
    if algorithm.name in IMITATORS:
        raise ValueError(f"an imitation algorithm named {algorithm.name!r} is registered "
                         f"already")
    IMITATORS[algorithm.name] = algorithm
    return algorithm


for _module in sorted(m.name for m in pkgutil.iter_modules(__path__) if m.name != "base"):
    for _algorithm in getattr(importlib.import_module(f"{__name__}.{_module}"),
                              "ALGORITHMS", ()):
        register(_algorithm)


def check_algorithm(name: str, setting: str) -> Algorithm:
    """The registered algorithm ``name``, or a refusal naming ``setting`` and the choices."""
    if name not in IMITATORS:
        raise ValueError(f"{setting} must be one of {', '.join(IMITATORS)}, got {name!r}")
    return IMITATORS[name]


def imitator_for(settings: Any, stage: str) -> Imitator:
    """The imitator ``<stage>.algorithm`` names, configured by ``settings`` for that stage
    (``transfer``: the per-cluster runs and ``--adapt``; ``imitate``: the final policies and
    fine-tuning)."""
    if stage not in STAGES:
        raise ValueError(f"an imitator is built for one of {STAGES}, not {stage!r}")
    name = getattr(settings, stage).algorithm
    return check_algorithm(name, f"{stage}.algorithm").build(settings, stage)


def load_policy(path: str | Path) -> Any:
    """A saved policy (SB3 zip) of any registered algorithm, on the CPU, loaded without
    unpickling anything: the class is the one whose policy module the zip names."""
    from oodil.runtime.model_files import ModelFileError, load_sb3, zip_policy_module

    module = zip_policy_module(path)
    classes = {a.sb3_class for a in IMITATORS.values()}
    for cls in sorted(classes, key=lambda c: c.__name__):
        if cls.policy_aliases["MlpPolicy"].__module__ == module:
            return load_sb3(cls, path)
    known = ", ".join(sorted(c.__name__ for c in classes))
    raise ModelFileError(f"{path}: its policy class comes from {module!r}; only the policies "
                         f"of {known} (the registered imitators) are loaded")
