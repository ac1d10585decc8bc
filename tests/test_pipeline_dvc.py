"""The whole DVC pipeline on a tiny configuration, in a temporary copy of the repository."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml
from conftest import REPO, tiny_params

pytestmark = pytest.mark.slow  # stage scripts in subprocesses: `pytest -m "not slow"` skips them

DVC = str(Path(sys.executable).with_name("dvc"))


def tiny_pipeline_params() -> dict:
    return tiny_params(**{
        "transfer.steps": 2048, "imitate.steps": 2048, "imitate.eval_every": 1024,
        "imitate.eval_episodes": 4, "imitate.seeds": [0, 1], "evaluate.episodes": 4,
        "gail.n_envs": 8, "gail.n_steps": 64, "gail.batch_size": 256, "gail.disc_updates": 2,
        "n_workers": 1, "cluster.n_clusters": 3})


def dvc(workdir: Path, *args: str) -> str:
    run = subprocess.run([DVC, *args], cwd=workdir, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    return run.stdout + run.stderr


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory):
    work = tmp_path_factory.mktemp("pipeline")
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                           check=True).stdout.split()
    for f in files:
        if f == "dvc.lock":
            continue
        (work / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / f, work / f)
    subprocess.run(["git", "init", "-q"], cwd=work, check=True)
    (work / "params.yaml").write_text(yaml.safe_dump(tiny_pipeline_params()))
    log = dvc(work, "repro")
    return work, log


def ran(log: str) -> set[str]:
    return set(re.findall(r"Running stage '([^']+)'", log))


def test_repro_writes_every_artifact_with_the_right_schema(pipeline):
    work, log = pipeline
    experts = {f"experts@{name}" for name in tiny_pipeline_params()["source_names"]}
    assert ran(log) == {"check", *experts, "demos", "cluster", "transfer", "imitate", "evaluate",
                        "finetune"}  # finetune: finetune.path is null, it only says so
    data = work / "data"
    report = json.loads((data / "metrics/experts.json").read_text())["experts"]
    assert set(report) == set(tiny_pipeline_params()["source_names"])
    assert all(0 < e["success_rate"] <= 1 for e in report.values())  # the rules do succeed
    methods = tiny_pipeline_params()["methods"]  # the default's: ours, naive_gail, oracle
    assert {"ours", "naive_gail"} <= set(methods)
    for method in methods:
        w = pq.read_table(data / f"weights/{method}.parquet")
        assert w.schema.names == ["traj_id", "t", "cluster", "weight", "source"]
        assert str(w.schema.field("weight").type) == "float"
        view = pq.read_table(data / f"weights/{method}_trajectories.parquet")
        assert "mean_weight" in view.schema.names
        for seed in (0, 1):
            assert (data / f"models/policy/{method}/seed_{seed}.zip").exists()
        curve = (data / f"plots/learning_curves/{method}.csv").read_text().splitlines()
        assert curve[0].startswith("step,return_mean") and len(curve) >= 3
    assert list((data / "models/transfer/ours").glob("cluster_*/discriminator.pt"))
    metrics = json.loads((data / "metrics/evaluate.json").read_text())
    assert set(metrics["methods"]) == set(methods)
    for r in metrics["methods"].values():
        assert r["seeds"] == 2 and 0 <= r["success_rate"] <= 1
    for stage in ("cluster", "transfer", "imitate", "evaluate"):  # timings, read by no stage
        assert json.loads((data / f"metrics/{stage}_timing.json").read_text())["wall_clock_s"] > 0
    transfer = json.loads((data / "metrics/transfer.json").read_text())
    assert "roc_auc" in transfer["ours"] and transfer["naive_gail"]["roc_auc"] == 0.5
    for png in ("demos", "clusters", "learning_curves", "weights"):
        assert (data / f"plots/{png}.png").stat().st_size > 10_000


def test_repro_after_a_finished_run_does_nothing(pipeline):
    work, _ = pipeline
    assert ran(dvc(work, "repro")) == set()


def test_a_forced_rerun_of_transfer_leaves_every_later_stage_up_to_date(pipeline):
    work, _ = pipeline
    models = work / "data/models/transfer"
    before = {p.relative_to(models): p.read_bytes() for p in models.rglob("*") if p.is_file()}
    assert "transfer" in ran(dvc(work, "repro", "-f", "-s", "transfer"))
    after = {p.relative_to(models): p.read_bytes() for p in models.rglob("*") if p.is_file()}
    assert sorted(before) == sorted(after)
    assert [f for f in before if before[f] != after[f]] == []  # policy zips included
    assert "up to date" in dvc(work, "status")
    assert ran(dvc(work, "repro")) == set()


def test_an_imitate_parameter_reruns_only_the_stages_after_it(pipeline):
    work, _ = pipeline
    params = yaml.safe_load((work / "params.yaml").read_text())
    params["imitate"]["steps"] = 1024
    (work / "params.yaml").write_text(yaml.safe_dump(params))
    assert ran(dvc(work, "repro")) == {"check", "imitate", "evaluate", "finetune"}


def test_a_bad_setting_stops_repro_before_any_output_is_removed(pipeline):
    work, _ = pipeline
    good = (work / "params.yaml").read_text()
    kept = {p: p.read_bytes() for p in (work / "data/metrics/cluster.json",
                                        work / "data/plots/clusters.png",
                                        work / "data/metrics/experts.json")}
    for key, value in (("cluster", {"n_clusters": 0}), ("transfer", {"steps": -5}),
                       ("cluster", {"sub_length": 1})):
        params = yaml.safe_load(good)
        params[key].update(value)
        (work / "params.yaml").write_text(yaml.safe_dump(params))
        run = subprocess.run([DVC, "repro"], cwd=work, capture_output=True, text=True)
        assert run.returncode != 0
        name = f"{key}.{next(iter(value))}"
        assert name in run.stdout + run.stderr
        assert ran(run.stdout + run.stderr) == {"check"}
        assert all(p.read_bytes() == blob for p, blob in kept.items())
    (work / "params.yaml").write_text(good)
    assert ran(dvc(work, "repro")) <= {"check"}  # its output is the same: nothing else reruns
