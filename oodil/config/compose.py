"""Composing params.yaml from conf/ with Hydra: the common settings, then a scenario's file.

DVC does the same on every ``dvc exp run -S ...`` (``hydra.enabled`` in .dvc/config); this
module serves ``oodil params`` (write params.yaml for a plain ``dvc repro``) and the tests.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import yaml

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"
ENV_INTERPOLATION = re.compile(r"\$\{\s*oc\.env\s*:")


def check_no_env(overrides: list[str], where: str = "override") -> None:
    """Refuse an override that reads an environment variable (``${oc.env:...}``): its value
    would land in params.yaml, every log and failed.json."""
    from oodil.config.settings import ParamsError

    for override in overrides:
        if ENV_INTERPOLATION.search(override):
            raise ParamsError(f"{where} {override!r} reads an environment variable "
                              f"(${{oc.env:...}}), whose value would be written into "
                              f"params.yaml and the logs; write the value itself, or allow it "
                              f"explicitly (oodil params --allow-env, a sweep file's "
                              f"allow_env: true)")


def compose(overrides: list[str] | None = None, conf_dir: str | os.PathLike = CONF_DIR,
            allow_env: bool = False) -> dict:
    """The settings for these Hydra overrides (e.g. ``["scenario=hopper", "seed=1"]``);
    one reading an environment variable is refused unless ``allow_env``."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from oodil.config.settings import ParamsError

    if not allow_env:
        check_no_env(list(overrides or []))
    conf_dir = Path(conf_dir).resolve()
    if not (conf_dir / "config.yaml").exists():
        raise ParamsError(f"no {conf_dir / 'config.yaml'}: run from the repository root")
    try:
        with initialize_config_dir(str(conf_dir), version_base=None):
            cfg = hydra_compose(config_name="config", overrides=list(overrides or []))
    except HydraException as exc:
        raise ParamsError(f"cannot compose the settings: {exc}") from exc
    try:
        return OmegaConf.to_container(cfg, resolve=True)
    except OmegaConfBaseException as exc:
        raise ParamsError(f"cannot resolve the settings: {str(exc).splitlines()[0]}") from exc


def dump(params: dict) -> str:
    """params.yaml text, in the key order DVC's own Hydra composition writes."""
    return yaml.safe_dump(params, sort_keys=False)
