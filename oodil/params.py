"""Reading params.yaml and running a stage with clear failures (no DVC knowledge here)."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path

import yaml

from oodil.data.demos import DataError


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


def _terminate(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


def run_stage(main: Callable[[], None]) -> None:
    """Run a stage; user-caused failures print one clear message and exit with status 2.

    SIGTERM becomes SystemExit, so a stage stopped with ``kill`` removes its temporary
    outputs as an interrupted one does."""
    import signal

    from oodil.parallel import ExecutorError

    signal.signal(signal.SIGTERM, _terminate)
    try:
        main()
    except (DataError, ParamsError, ValueError, FileNotFoundError, ExecutorError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except KeyError as exc:
        print(f"error: params.yaml lacks the setting {exc}", file=sys.stderr)
        sys.exit(2)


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
