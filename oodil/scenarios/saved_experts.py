"""A folder of trained demonstrators to reuse (``experts/<scenario>/<source>/``, tracked by git):
one subfolder per source, as the experts stage writes ``data/models/experts/<source>/``.

It serves a scenario only if every source has its subfolder, holding the files the scenario's
demonstrator loads and an ``expert.json`` whose description (``demonstrator_record``: kind,
dynamics, training steps and recipe, and the seed where the source fixes one) equals what the
experts stage would write under the settings now; anything else is refused, naming the source, so a
stale expert is never used in silence. The seed a source does not fix is not compared: one set
of experts serves every replicate seed.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from oodil.config.settings import ExpertConfig, ParamsError, dotted
from oodil.data.limits import read_json_file
from oodil.scenarios.base import Scenario

EXPERT_JSON = "expert.json"


class ExpertsFolderError(ParamsError):
    """An experts folder that does not serve the scenario; the message says which source."""


def _plain(value: Any) -> Any:
    """A value as it reads back from JSON (tuples become lists)."""
    return json.loads(json.dumps(value))


def stale_fields(stored: dict, scenario: Scenario, name: str, cfg: ExpertConfig) -> list[str]:
    """Where an ``expert.json`` differs from what the experts stage would write for source
    ``name`` under the settings now, one ``key value (the settings: value)`` each."""
    wanted = dotted(_plain(scenario.demonstrator_record(name, cfg, seed=None)))
    stored = dotted(stored)
    return [f"{key} {stored.get(key, '(none)')!r} (the settings: {value!r})"
            for key, value in wanted.items() if stored.get(key) != value]


def check_experts(folder: str | os.PathLike, scenario: Scenario, cfg: ExpertConfig) -> None:
    """Refuse ``folder`` unless it holds, for every source of ``scenario``, a demonstrator
    made under the settings now (see the module's docstring)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ExpertsFolderError(f"experts: {folder} is not a folder (experts/README.md says "
                                 f"how to fill it)")
    for source in scenario.sources:
        where = folder / source.name
        path = where / EXPERT_JSON
        if not path.is_file():
            raise ExpertsFolderError(f"experts: {folder} has no expert for source "
                                     f"{source.name} (no {path})")
        try:
            stored = read_json_file(path)
        except (OSError, ValueError) as exc:
            raise ExpertsFolderError(f"experts: {path} is not readable JSON ({exc})") from exc
        if not isinstance(stored, dict):
            raise ExpertsFolderError(f"experts: {path} does not hold a JSON object")
        differing = stale_fields(stored, scenario, source.name, cfg)
        if differing:
            raise ExpertsFolderError(f"experts: {path} is stale for {scenario.name}'s source "
                                     f"{source.name}: {'; '.join(differing)}")
        missing = [f for f in scenario.expert_files if not (where / f).is_file()]
        if missing:
            raise ExpertsFolderError(f"experts: {where} lacks {', '.join(missing)}")
