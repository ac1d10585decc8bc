"""Composing params.yaml from conf/ with Hydra: the common settings, then a scenario's file.

DVC does the same on every ``dvc exp run -S ...`` (``hydra.enabled`` in .dvc/config); this
module serves ``oodil params`` (write params.yaml for a plain ``dvc repro``) and the tests.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import yaml

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"
ENV_INTERPOLATION = re.compile(r"\$\{\s*oc\.env\s*:")
HYDRA_KEY = re.compile(r"\s*[+~]{0,2}\s*(hydra(?:[./]\S*?)?)\s*(?:=|$)")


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


def check_no_hydra(overrides: list[str], where: str = "override") -> None:
    """Refuse an override of Hydra's own settings (``hydra.searchpath`` would read config
    files from anywhere, ``hydra.job.env_set`` set the environment): only the settings of
    conf/ are overridden."""
    from oodil.config.settings import ParamsError

    for override in overrides:
        key = HYDRA_KEY.match(override)
        if key:
            raise ParamsError(f"{where} {override!r} sets Hydra's own {key.group(1)!r}: only "
                              f"oodil's settings (conf/) are overridden")


@contextmanager
def _environment_refused(allowed: bool) -> Iterator[list[Exception]]:
    """While the settings resolve, ``${oc.env:...}`` reads nothing unless ``allowed``: the rule
    holds for the resolved value, whatever override, config file or resolver reached it. The
    list it yields holds the refusal, which Hydra and OmegaConf wrap in their own errors."""
    from omegaconf import OmegaConf
    from omegaconf.resolvers import oc

    from oodil.config.settings import ParamsError

    refused: list[Exception] = []
    if allowed:
        yield refused
        return

    def refuse(key: str, default: object = None) -> str:
        refused.append(ParamsError(f"the settings read the environment variable {key!r} "
                          f"(${{oc.env:{key}}}), whose value would be written into "
                          f"params.yaml and the logs; write the value itself, or allow it "
                          f"explicitly (oodil params --allow-env, a sweep file's "
                          f"allow_env: true)"))
        raise refused[-1]

    OmegaConf.register_new_resolver("oc.env", refuse, replace=True)
    try:
        yield refused
    finally:
        OmegaConf.register_new_resolver("oc.env", oc.env, replace=True)


def compose(overrides: list[str] | None = None, conf_dir: str | os.PathLike = CONF_DIR,
            allow_env: bool = False) -> dict:
    """The settings for these Hydra overrides (e.g. ``["scenario=hopper", "seed=1"]``);
    Hydra's own settings are refused, and so is reading an environment variable (by any
    override or config file) unless ``allow_env``."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from oodil.config.settings import ParamsError

    overrides = list(overrides or [])
    check_no_hydra(overrides)
    if not allow_env:
        check_no_env(overrides)
    conf_dir = Path(conf_dir).resolve()
    if not (conf_dir / "config.yaml").exists():
        raise ParamsError(f"no {conf_dir / 'config.yaml'}: run from the repository root")
    with _environment_refused(allow_env) as refused:
        try:
            with initialize_config_dir(str(conf_dir), version_base=None):
                cfg = hydra_compose(config_name="config", overrides=overrides)
            return OmegaConf.to_container(cfg, resolve=True)
        except (HydraException, OmegaConfBaseException) as exc:
            if refused:
                raise refused[-1] from None
            if isinstance(exc, HydraException):
                raise ParamsError(f"cannot compose the settings: {exc}") from exc
            raise ParamsError(f"cannot resolve the settings: {str(exc).splitlines()[0]}"
                              ) from exc


def dump(params: dict) -> str:
    """params.yaml text, in the key order DVC's own Hydra composition writes."""
    return yaml.safe_dump(params, sort_keys=False)
