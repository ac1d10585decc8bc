"""The environment rule on DVC's side: ``dvc exp run -S`` composes params.yaml with Hydra
(``hydra.enabled`` in .dvc/config) and loads the Hydra plugins of ``hydra.plugins_path``
first; importing this module there makes ``${oc.env:...}`` refuse to read the environment,
whatever override or config file asks, unless ``OODIL_ALLOW_ENV=1`` is set (as ``oodil params
--allow-env`` allows it). Nothing is written: the composition fails before params.yaml.

Only DVC's process loads it (the folder is not on oodil's import path); oodil's own
composition applies the same rule in ``oodil.config.compose``.
"""

from __future__ import annotations

import os

from omegaconf import OmegaConf
from omegaconf.resolvers import oc

ALLOW = "OODIL_ALLOW_ENV"


def refuse_unless_allowed(key: str, *default: object) -> object:
    """``oc.env`` when ``OODIL_ALLOW_ENV=1``; otherwise a refusal naming the variable."""
    if os.environ.get(ALLOW) == "1":
        return oc.env(key, *default)
    raise ValueError(f"the settings read the environment variable {key!r} (${{oc.env:{key}}}),"
                     f" whose value would be written into params.yaml and the logs; write the "
                     f"value itself, or allow it explicitly ({ALLOW}=1 dvc exp run ...)")


OmegaConf.register_new_resolver("oc.env", refuse_unless_allowed, replace=True)
