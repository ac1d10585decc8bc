"""Composing params.yaml from conf/ with Hydra: the common settings, then a scenario's file.

DVC does the same on every ``dvc exp run -S ...`` (``hydra.enabled`` in .dvc/config); this
module serves ``oodil params`` (write params.yaml for a plain ``dvc repro``) and the tests.
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


def compose(overrides: list[str] | None = None, conf_dir: str | os.PathLike = CONF_DIR) -> dict:
    """The settings for these Hydra overrides (e.g. ``["scenario=hopper", "seed=1"]``)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import OmegaConf

    from oodil.settings import ParamsError

    conf_dir = Path(conf_dir).resolve()
    if not (conf_dir / "config.yaml").exists():
        raise ParamsError(f"no {conf_dir / 'config.yaml'}: run from the repository root")
    try:
        with initialize_config_dir(str(conf_dir), version_base=None):
            cfg = hydra_compose(config_name="config", overrides=list(overrides or []))
    except HydraException as exc:
        raise ParamsError(f"cannot compose the settings: {exc}") from exc
    return OmegaConf.to_container(cfg, resolve=True)


def dump(params: dict) -> str:
    """params.yaml text, in the key order DVC's own Hydra composition writes."""
    return yaml.safe_dump(params, sort_keys=False)
