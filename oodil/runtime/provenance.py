"""The settings a stage's outputs were made with, recorded beside them and checked by the stages
that read them: params.yaml edited while ``dvc repro`` ran cannot pass off weights or policies
made with other settings (``dvc.lock`` would record the new ones)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from oodil.config.settings import ParamsError, dotted
from oodil.runtime import paths

FILE = "settings.json"
# the params.yaml blocks each producing stage reads (the scenario's own block is added)
STAGE_BLOCKS = {"transfer": ("seed", "scenario", "methods", "cluster", "transfer", "gail",
                             "baselines"),
                "imitate": ("scenario", "methods", "gail", "imitate")}
STAGE_OUTPUT = {"transfer": paths.WEIGHTS, "imitate": paths.POLICY_MODELS}  # holds settings.json


def stage_settings(stage: str, params: dict) -> dict[str, Any]:
    """The dotted settings ``stage`` reads from ``params``."""
    blocks = (*STAGE_BLOCKS[stage], params["scenario"])
    out: dict[str, Any] = {}
    for block in blocks:
        if block in params:
            out.update(dotted(params[block], block))
    return out


def record(out_dir: str | Path, stage: str, params: dict) -> None:
    """Write ``settings.json`` into a stage's output folder."""
    Path(out_dir, FILE).write_text(json.dumps(stage_settings(stage, params), indent=1,
                                              sort_keys=True) + "\n")


def check(params: dict, *stages: str) -> None:
    """Refuse the outputs of each of ``stages`` made with other settings than ``params``."""
    for stage in stages:
        _check(STAGE_OUTPUT[stage], stage, params)


def _check(out_dir: Path, stage: str, params: dict) -> None:
    path = Path(out_dir, FILE)
    if not path.exists():
        raise ParamsError(f"{path} is missing: {out_dir} was not made by this version of the "
                          f"{stage} stage; run dvc repro")
    made = json.loads(path.read_text())
    now = json.loads(json.dumps(stage_settings(stage, params)))  # as JSON reads it back
    differ = sorted(k for k in set(made) | set(now) if made.get(k) != now.get(k))
    if differ:
        shown = ", ".join(f"{k} = {made.get(k)!r} there, {now.get(k)!r} in params.yaml"
                          for k in differ[:3])
        raise ParamsError(f"{out_dir} was made with other settings ({shown}"
                          f"{', ...' if len(differ) > 3 else ''}): params.yaml changed after "
                          f"the {stage} stage ran; run dvc repro")
