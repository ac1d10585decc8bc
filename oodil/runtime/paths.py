"""Where the pipeline's artifacts live, relative to the repository root (dvc.yaml names the
same paths as each stage's deps and outs)."""

from __future__ import annotations

from pathlib import Path

DATA = Path("data")
DEMOS = DATA / "demos" / "demos.parquet"
SOURCES = DATA / "demos" / "sources.json"
ASSIGNMENTS = DATA / "clusters" / "assignments.parquet"
MODELS = DATA / "models"
EXPERTS = MODELS / "experts"
CLUSTER_MODEL = MODELS / "cluster"
TRANSFER_MODELS = MODELS / "transfer"
POLICY_MODELS = MODELS / "policy"
WEIGHTS = DATA / "weights"
FINETUNE = DATA / "finetune"
METRICS = DATA / "metrics"
CHECKED = DATA / "checked.txt"  # the check stage's output, which every stage depends on
PLOTS = DATA / "plots"
LEARNING_CURVES = PLOTS / "learning_curves"


def weights_file(method: str) -> Path:
    """A method's per-transition weights (its per-trajectory ones: ``<method>_trajectories``)."""
    return WEIGHTS / f"{method}.parquet"


def policy_file(method: str, seed: int, models: Path = POLICY_MODELS) -> Path:
    """The final policy of ``method`` trained under ``seed`` (an SB3 zip)."""
    return models / method / f"seed_{seed}.zip"


def learning_curve_file(method: str) -> Path:
    return LEARNING_CURVES / f"{method}.csv"


def timing_file(stage: str) -> Path:
    """``data/metrics/<stage>_timing.json``: a stage's wall-clock figures, kept out of every
    file a later stage reads, so that a rerun with the same outputs changes nothing after it."""
    return METRICS / f"{stage}_timing.json"
