"""Which committed sweep runs replicate a run: the same settings but for the replicate's seed.

Two runs are replicates of one setting when their params.yaml are equal once the keys a
replicate changes or that do not change results are left out (``PER_REPLICATE``), and the
sweep's runs hold every method of the run. The runs are those ``oodil sweep`` wrote (a
folder per run with its params.yaml and metrics/).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from oodil.data.limits import read_yaml_file

PER_REPLICATE = ("seed", "n_workers", "executor", "methods")  # and imitate.seeds


def setting(params: dict) -> dict:
    """``params`` without what differs between replicates of one setting."""
    kept = {k: v for k, v in params.items() if k not in PER_REPLICATE}
    if isinstance(kept.get("imitate"), dict):
        kept["imitate"] = {k: v for k, v in kept["imitate"].items() if k != "seeds"}
    return kept


def replicate_folders(params: dict, sweeps: Path) -> dict[Path, list[Path]]:
    """Per sweep folder under ``sweeps``, its runs with ``params``' setting that hold every
    method of ``params`` (sweeps with none are left out)."""
    want, methods = setting(params), set(params.get("methods") or [])
    found: dict[Path, list[Path]] = {}
    for params_file in sorted(Path(sweeps).glob("*/*/params.yaml")):
        run = params_file.parent
        if not (run / "metrics" / "evaluate.json").is_file():
            continue
        try:
            theirs = read_yaml_file(params_file)
        except (OSError, ValueError, yaml.YAMLError):
            continue
        if (isinstance(theirs, dict) and setting(theirs) == want
                and methods <= set(theirs.get("methods") or [])):
            found.setdefault(run.parent, []).append(run)
    return found
