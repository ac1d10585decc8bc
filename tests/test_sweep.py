"""`oodil sweep`: runs land in the report's layout; failures are reported and resumed alone."""

import contextlib
import dataclasses
import json
import os
import shutil
from pathlib import Path

import pytest
import yaml
from conftest import REPO

from oodil.cli import main
from oodil.cli.sweep import PIPELINE, Grid

TINY = ["demos.fraction=0.002", "transfer.steps=2048", "imitate.steps=2048",
        "imitate.eval_every=0", "evaluate.episodes=3", "cluster.hidden=32",
        "cluster.batch_size=32", "cluster.pretrain_iters=10", "cluster.joint_iters=20",
        "cluster.n_clusters=3"]


def test_the_sweep_runs_the_stages_of_dvc_yaml_in_order():
    stages = list(yaml.safe_load((REPO / "dvc.yaml").read_text())["stages"])
    assert stages[:2] == ["check", "experts"]  # Grid.runs checks the settings itself
    assert [s for s in stages if s in PIPELINE] == list(PIPELINE)


def test_grid_names_every_run_and_composes_its_params(tmp_path):
    spec = tmp_path / "grid.yaml"
    spec.write_text(yaml.safe_dump({
        "scenario": "driving", "methods": ["ours", "naive_gail"], "seeds": [0, 3],
        "compositions": {"paper": [], "more_left": [
            "driving.sources.obstacles_0p1_0p5_speed_1.steps=2500000"]},
        "overrides": ["transfer.steps=1000"]}))
    runs = Grid.load(spec).runs(tmp_path / "out")
    assert len(runs) == 4  # a replicate per composition and seed, holding both methods
    by_name = {r.name: r for r in runs}
    run = by_name["driving_more_left_seed3"]
    assert run.params["methods"] == ["ours", "naive_gail"]
    assert run.params["seed"] == 3 and run.params["imitate"]["seeds"] == [3]
    assert run.params["transfer"]["steps"] == 1000
    assert run.params["driving"]["sources"]["obstacles_0p1_0p5_speed_1"]["steps"] == 2500000
    spec.write_text(spec.read_text() + "split_methods: true\n")
    split_runs = Grid.load(spec).runs(tmp_path / "out")
    assert [r.name for r in split_runs][:4] == [
        "driving_more_left_ours_seed0", "driving_more_left_naive_gail_seed0",
        "driving_more_left_ours_seed3", "driving_more_left_naive_gail_seed3"]
    split = {r.name: r for r in split_runs}
    assert len(split) == 8
    assert split["driving_more_left_naive_gail_seed3"].params["methods"] == ["naive_gail"]


@pytest.mark.slow
def test_sweep_reports_a_failed_run_and_resumes_only_unfinished_runs(tmp_path, capsys):
    spec = tmp_path / "grid.yaml"
    spec.write_text(yaml.safe_dump({
        "scenario": "driving", "methods": ["ours"], "seeds": [0], "overrides": TINY,
        "compositions": {"paper": [], "broken": ["demos.path=/nonexistent/demos.parquet"]}}))
    out = tmp_path / "sweep"
    args = ["sweep", str(spec), "-o", str(out), "--executor", "local", "--workers", "2"]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "driving_broken_seed0" in err and "again" in err
    failed = json.loads((out / "failed.json").read_text())
    assert list(failed) == ["driving_broken_seed0"]
    assert "demos" in failed["driving_broken_seed0"]
    broken = out / "driving_broken_seed0"  # its logs are kept, it is not marked finished
    assert (broken / "logs/demos.log").exists() and not (broken / "run.json").exists()
    good = out / "driving_paper_seed0"
    assert (good / "run.json").exists() and (good / "metrics/evaluate.json").exists()
    cpu = json.loads((good / "run.json").read_text())["cpu"]  # what changes torch's bits
    assert cpu["model"] and isinstance(cpu["torch_kernels"], str) and cpu["torch_kernels"]
    assert (good / "logs/transfer.log").exists()
    stamp = (good / "run.json").stat().st_mtime_ns

    assert main(args) == 1  # again: only the broken run is tried
    assert "1 finished before, 1 to run" in capsys.readouterr().out
    assert (good / "run.json").stat().st_mtime_ns == stamp

    assert main(["report", str(out), "-o", str(tmp_path / "report")]) == 0
    table = capsys.readouterr().out
    assert "ours" in table and "driving" in table


@pytest.mark.slow
def test_a_method_run_alone_scores_what_it_scores_beside_the_others(tmp_path):
    """``split_methods``: each method's run redraws the same pool and clusters from the seed,
    so its weights and scores are those of the run holding every method (the long grids are
    split so that each run fits a session)."""
    spec = tmp_path / "grid.yaml"
    spec.write_text(yaml.safe_dump({"scenario": "driving", "methods": ["ours", "naive_gail"],
                                    "seeds": [1], "overrides": TINY}))
    joint, split = tmp_path / "joint", tmp_path / "split"
    assert main(["sweep", str(spec), "-o", str(joint), "--executor", "local",
                 "--workers", "1"]) == 0
    spec.write_text(spec.read_text() + "split_methods: true\n")
    assert main(["sweep", str(spec), "-o", str(split), "--executor", "local",
                 "--workers", "2"]) == 0
    together = json.loads((joint / "driving_default_seed1/metrics/evaluate.json").read_text())
    for method in ("ours", "naive_gail"):
        alone = json.loads((split / f"driving_default_{method}_seed1/metrics/evaluate.json"
                            ).read_text())
        assert list(alone["methods"]) == [method]
        assert alone["methods"][method] == together["methods"][method]
    weights = "metrics/transfer.json"
    ours = json.loads((split / "driving_default_ours_seed1" / weights).read_text())["ours"]
    assert ours == json.loads((joint / "driving_default_seed1" / weights).read_text())["ours"]


def test_a_bad_setting_or_bad_yaml_refuses_the_sweep_before_any_run(tmp_path, capsys):
    spec = tmp_path / "grid.yaml"
    spec.write_text(yaml.safe_dump({"scenario": "driving", "methods": ["ours"],
                                    "compositions": {"broken": ["cluster.n_clusters=0"]}}))
    out = tmp_path / "sweep"
    assert main(["sweep", str(spec), "-o", str(out), "--executor", "local"]) == 2
    assert "cluster.n_clusters" in capsys.readouterr().err and not out.exists()
    spec.write_text("scenario: driving\nmethods: [ours\n")
    assert main(["sweep", str(spec), "-o", str(out), "--executor", "local"]) == 2
    assert "not valid YAML" in capsys.readouterr().err and not out.exists()


FAKE_STAGE = """import os, pathlib, sys
name = pathlib.Path(sys.argv[0]).stem
cache = pathlib.Path(".oodil/jobs", name)  # what a killed stage's job cache would hold
with open(os.environ["SWEEP_CALLS"], "a") as f:
    f.write(name + (" with its cache" if cache.exists() else "") + "\\n")
if name == "transfer" and os.path.exists(os.environ["SWEEP_FAIL"]):
    cache.mkdir(parents=True, exist_ok=True)
    sys.exit(3)
if name == "evaluate":
    pathlib.Path("data/metrics").mkdir(parents=True, exist_ok=True)
    pathlib.Path("data/metrics/evaluate.json").write_text("{}")
"""


@pytest.fixture
def fake_pipeline(tmp_path, monkeypatch):
    """Stage scripts that log their calls; transfer fails while the flag file exists."""
    from oodil.cli import sweep as sweep_module
    from oodil.cli.sweep import SweepRun

    stages = tmp_path / "stages"
    stages.mkdir()
    for stage in PIPELINE:
        (stages / f"{stage}.py").write_text(FAKE_STAGE)
    monkeypatch.setattr(sweep_module, "stage_dir", lambda: stages)
    calls, flag = tmp_path / "calls.txt", tmp_path / "fail"
    monkeypatch.setenv("SWEEP_CALLS", str(calls))
    monkeypatch.setenv("SWEEP_FAIL", str(flag))
    experts = tmp_path / "experts"
    (experts / "a").mkdir(parents=True)
    (experts / "a" / "policy.zip").write_bytes(b"one")
    run = SweepRun("r", {"n_workers": 1, "seed": 2}, str(tmp_path / "sweep" / "r"), str(experts))
    flag.touch()

    def attempt(this_run=run) -> list[str]:
        """Run it once; the stages it ran (and whether each found its job cache)."""
        calls.write_text("")
        with contextlib.suppress(sweep_module.RunFailed):
            sweep_module.run_sweep_job(this_run)
        return calls.read_text().splitlines()
    return run, attempt, flag


def test_an_interrupted_run_resumes_at_the_stage_it_was_in(fake_pipeline):
    from oodil.cli.sweep import run_sweep_job, scratch_folder

    run, attempt, flag = fake_pipeline
    assert attempt() == ["demos", "cluster", "transfer"]
    work = scratch_folder(run)
    assert work.is_dir() and (work / "data/models/experts/a/policy.zip").exists()
    assert (Path(run.out_dir) / "logs/transfer.log").exists()  # the failure's logs, as before
    flag.unlink()
    calls = Path(os.environ["SWEEP_CALLS"])
    calls.write_text("")
    result = run_sweep_job(run)
    assert calls.read_text().splitlines() == ["transfer with its cache", "imitate", "evaluate"]
    assert result["resumed"] == ["demos", "cluster"]
    assert len(result["code"]) == 16  # which sources computed it, for runs of several sessions
    assert list(result["stage_seconds"]) == list(PIPELINE)
    # both sides rounded to the centisecond the summary keeps (a float sum of rounded parts
    # can exceed their rounded total by its last bit: 0.43 against 0.43000000000000005)
    assert result["seconds"] >= round(sum(result["stage_seconds"].values()), 2)
    assert (Path(run.out_dir) / "metrics/evaluate.json").exists()
    assert not work.parent.exists()  # .partial/ goes with its last run


@pytest.mark.parametrize("change", ["params", "code", "experts"])
def test_an_unfinished_run_starts_over_when_what_it_was_computed_from_changed(
        fake_pipeline, monkeypatch, change):
    from oodil.cli import sweep as sweep_module

    run, attempt, _ = fake_pipeline
    assert attempt() == ["demos", "cluster", "transfer"]
    if change == "params":
        run = dataclasses.replace(run, params={**run.params, "seed": 3})
    elif change == "code":
        monkeypatch.setattr(sweep_module, "code_digest", lambda: "other sources")
    else:
        (Path(run.experts_dir) / "a" / "policy.zip").write_bytes(b"two")
    assert attempt(run) == ["demos", "cluster", "transfer"]  # no cache found either


def test_an_unfinished_run_held_by_a_live_process_is_left_alone(fake_pipeline):
    from oodil.cli.sweep import RunFailed, run_sweep_job, scratch_folder

    run, attempt, flag = fake_pipeline
    attempt()
    flag.unlink()
    owner = scratch_folder(run) / "owner"
    owner.write_text(f"{os.uname().nodename} 1\n")  # pid 1 lives as long as the machine
    with pytest.raises(RunFailed, match="being run by process 1"):
        run_sweep_job(run)
    assert (scratch_folder(run) / "progress.json").exists()
    owner.write_text(f"{os.uname().nodename} 999999999\n")  # a killed worker's claim
    assert attempt() == ["transfer with its cache", "imitate", "evaluate"]


def fake_experts(folder, scenario: str = "hopper") -> dict:
    """An experts folder as the experts stage would write it (files empty: never loaded)."""
    from oodil import scenarios
    from oodil.config.compose import compose
    from oodil.config.settings import ExpertConfig

    params = compose([f"scenario={scenario}"])
    scen = scenarios.build(params)
    cfg = ExpertConfig.from_params(params["experts"])
    for name in params["source_names"]:
        (folder / name).mkdir(parents=True)
        record = scen.demonstrator_record(name, cfg, seed=0)
        (folder / name / "expert.json").write_text(json.dumps({**record, "evaluation": {}}))
        for f in scen.expert_files:
            (folder / name / f).write_bytes(b"")
    return params


@pytest.mark.parametrize("spoil, message", [
    (shutil.rmtree, "is not a folder"),
    (lambda d: shutil.rmtree(d / "gravity_1"), "has no expert for source gravity_1"),
    (lambda d: edit_json(d / "gravity_15/expert.json", gravity=9.8),
     "stale for hopper's source gravity_15: gravity 9.8 (the settings: 15.0)"),
    (lambda d: edit_json(d / "gravity_9p8/expert.json", seed=0),
     "source gravity_9p8: seed 0 (the settings: 1)"),
    (lambda d: edit_json(d / "gravity_2/expert.json", env_steps=20000),
     "env_steps 20000 (the settings: 1000000)"),
    (lambda d: edit_json(d / "gravity_2/expert.json", kind="none"), "kind 'none'"),
    (lambda d: edit_json(d / "gravity_1/expert.json",
                         trpo={**json.loads((d / "gravity_1/expert.json").read_text())["trpo"],
                               "target_kl": 0.04}),
     "source gravity_1: trpo.target_kl 0.04 (the settings: 0.01)"),
    (lambda d: edit_json(d / "gravity_1/expert.json", trpo=None),
     "trpo.n_envs '(none)' (the settings: 2)"),
    (lambda d: (d / "gravity_2/vecnormalize.pkl").unlink(), "lacks vecnormalize.pkl"),
], ids=["no folder", "no source", "dynamics", "own seed", "steps", "no expert", "recipe",
        "no recipe", "no file"])
def test_a_sweep_refuses_an_experts_folder_that_does_not_serve_its_scenario(
        tmp_path, capsys, spoil, message):
    """Before any run starts, in one line naming the source; a stale expert is never used."""
    experts = tmp_path / "experts/hopper"
    fake_experts(experts)
    spec = tmp_path / "grid.yaml"
    spec.write_text(yaml.safe_dump({"scenario": "hopper", "methods": ["ours"], "seeds": [2],
                                    "experts": str(experts)}))
    runs = Grid.load(spec).runs(tmp_path / "out")  # the folder as written serves every run
    assert [r.experts_dir for r in runs] == [str(experts.resolve())]
    spoil(experts)
    out = tmp_path / "sweep"
    assert main(["sweep", str(spec), "-o", str(out), "--executor", "local"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and not out.exists()


def edit_json(path, **changes) -> None:
    path.write_text(json.dumps({**json.loads(path.read_text()), **changes}))


def test_every_mujoco_sweep_file_names_its_scenarios_committed_experts():
    for path in sorted((REPO / "sweeps").glob("*.yaml")):
        grid = Grid.load(path)
        if grid.scenario.split("_")[0] in ("hopper", "walker2d", "halfcheetah"):
            assert grid.experts == f"experts/{grid.scenario}", path.name


def test_every_committed_expert_is_what_its_scenario_would_train_now():
    """A committed expert.json names the dynamics, seed, steps and TRPO recipe of its
    scenario's settings, so a sweep never refuses (or, worse, accepts) it by mistake."""
    from oodil import scenarios
    from oodil.config.compose import compose
    from oodil.config.settings import ExpertConfig
    from oodil.scenarios.saved_experts import stale_fields

    checked = 0
    for folder in sorted(p for p in (REPO / "experts").iterdir() if p.is_dir()):
        params = compose([f"scenario={folder.name}"])
        scen = scenarios.build(params)
        cfg = ExpertConfig.from_params(params["experts"])
        for path in sorted(folder.glob("*/expert.json")):
            stored = json.loads(path.read_text())
            assert stale_fields(stored, scen, path.parent.name, cfg) == [], path
            checked += 1
    assert checked >= 4
