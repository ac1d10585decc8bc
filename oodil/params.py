"""Reading params.yaml and its blocks into settings objects, refusing what it does not know."""

from __future__ import annotations

import os
from pathlib import Path

import yaml


class ParamsError(ValueError):
    """params.yaml is missing, unreadable or lacks a setting."""


def load_params(path: str | os.PathLike = "params.yaml") -> dict:
    path = Path(path)
    if not path.exists():
        raise ParamsError(f"no {path} here: run the stage from the repository root")
    try:
        params = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ParamsError(f"{path} is not valid YAML: {exc}") from exc
    if not isinstance(params, dict):
        raise ParamsError(f"{path} must hold a mapping of settings")
    return params


def dataclass_from_section(cls: type, section: str, values: dict) -> object:
    """Build a settings dataclass from one params.yaml block, refusing unknown keys by name."""
    from dataclasses import fields

    if not isinstance(values, dict):
        raise ParamsError(f"params '{section}' must be a mapping of settings")
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ParamsError(f"unknown {section} settings: {unknown}; known: {sorted(known)}")
    return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})
