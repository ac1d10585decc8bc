"""Scoring new demonstrations with a trained pipeline's models (no retraining), and the
finetune stage that feeds them to the final policies."""

import dataclasses
import json
import shutil

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import make_table, run_stage, tiny_params

from oodil.cli import main
from oodil.data import read_demos, read_weights, write_demos
from oodil.reporting.statistics import weight_quality
from oodil.weighting.scoring import Scorer

PARAMS = tiny_params(**{
    "transfer.steps": 32768, "imitate.steps": 2048, "imitate.eval_every": 0,
    "imitate.seeds": [0], "gail.n_envs": 8, "gail.n_steps": 64, "gail.batch_size": 256,
    "gail.n_epochs": 1, "evaluate.episodes": 4, "n_workers": 1, "methods": ["ours", "kmeans"],
    "finetune.steps": 1024, "transfer.score": "trajectory", "cluster.n_clusters": 3,
    # the per-cluster GAILs at Driving's recipe, which ranks a pool within ~30k steps
    "transfer.gail": {"n_envs": 256, "n_steps": 16, "batch_size": 4096, "n_epochs": 2,
                      "learning_rate": 0.001, "disc_lr": 0.003}})


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    work = tmp_path_factory.mktemp("trained")
    for stage in ("demos", "cluster", "transfer", "imitate"):
        run = run_stage(work, stage, PARAMS)
        assert run.returncode == 0, f"{stage}: {run.stderr}"
    return work


@pytest.mark.slow
def test_ours_weights_rank_a_tiny_pool_end_to_end(trained):
    """demos -> cluster -> transfer on ~70 trajectories: the weights must separate what the
    target can drive from what it cannot (a broken clustering, discriminator or score fails)."""
    demos = read_demos(trained / "data/demos/demos.parquet")
    quality = weight_quality(demos, read_weights(trained / "data/weights/ours.parquet"))
    assert 0 < demos.transferable.mean() < 1
    assert quality["roc_auc"] >= 0.7  # seeds 0-9: 0.77-1.0, chance 0.5 (test_margins.md)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["ours", "kmeans"])
def test_the_training_demos_get_the_weights_the_transfer_stage_gave_them(trained, method):
    """The method's own clustering routes each trajectory, and its transfer.score (here
    per trajectory) shapes the weights, as in the transfer stage."""
    demos = read_demos(trained / "data/demos/demos.parquet")
    scored = Scorer.load(trained / "data/models", method).score(demos)
    given = read_weights(trained / f"data/weights/{method}.parquet")
    np.testing.assert_array_equal(scored.weights.traj_id, given.traj_id)
    np.testing.assert_array_equal(scored.weights.cluster, given.cluster)
    np.testing.assert_allclose(scored.weights.weight, given.weight, atol=1e-6)
    assert scored.far.mean() <= 0.05  # the threshold is the training set's 99% quantile


@pytest.mark.slow
def test_short_and_unlike_trajectories_are_scored_and_far_ones_flagged(trained):
    demos = read_demos(trained / "data/demos/demos.parquet")
    pick = demos.select(np.arange(3))
    short = pick.select(np.array([0]))
    short.obs, short.offsets = short.obs[:4], np.array([0, 4])  # 3 transitions < sub_length
    short.sim_state = short.action = short.reward = None
    odd = pick.select(np.array([1]))
    odd.obs = odd.obs * 50.0 + 40.0  # nothing like the training pool
    odd.sim_state = odd.action = odd.reward = None
    odd.traj_id = np.array([999])
    scorer = Scorer.load(trained / "data/models")
    for part in (short, odd):
        part.transferable = None
        s = scorer.score(part)
        assert len(s.weights.weight) == part.n_transitions
        assert np.isfinite(s.weights.weight).all() and (s.weights.weight >= 0).all()
    assert scorer.score(odd).far.all()


@pytest.mark.slow
def test_oodil_score_writes_both_views(trained, tmp_path, capsys):
    out = tmp_path / "w.parquet"
    pool = str(trained / "data/demos/demos.parquet")
    code = main(["score", pool, "--models", str(trained / "data/models"), "--pool", pool,
                 "-o", str(out)])
    assert code == 0
    per_traj = pq.read_table(tmp_path / "w_trajectories.parquet")
    assert {"traj_id", "cluster", "mean_weight", "distance", "novelty", "far"} <= \
        set(per_traj.column_names)
    assert read_weights(out).weight.shape[0] > 0
    assert "ROC-AUC" in capsys.readouterr().out


@pytest.mark.slow
@pytest.mark.parametrize("problem", ["missing_obs", "nan", "wrong_dim"])
def test_bad_input_gets_the_demos_stage_refusals(trained, tmp_path, capsys, problem):
    if problem == "missing_obs":
        table = make_table(obs_dim=6).drop(["obs"])
    elif problem == "nan":
        obs = np.zeros((15, 6), np.float32)
        obs[3, 2] = np.nan
        table = make_table(obs_dim=6, obs=pa.FixedSizeListArray.from_arrays(
            pa.array(obs.reshape(-1)), 6))
    else:
        table = make_table(obs_dim=3)
    path = tmp_path / "bad.parquet"
    pq.write_table(table, path)
    code = main(["score", str(path), "--models", str(trained / "data/models"),
                 "-o", str(tmp_path / "w.parquet")])
    err = capsys.readouterr().err
    assert code == 2 and "obs" in err
    assert not (tmp_path / "w.parquet").exists()


@pytest.mark.slow
def test_finetune_stage_scores_new_demos_and_fine_tunes_without_retraining(trained, tmp_path):
    work = tmp_path / "w"
    shutil.copytree(trained, work)
    run = run_stage(work, "finetune", PARAMS)
    assert run.returncode == 0, run.stderr
    assert json.loads((work / "data/metrics/finetune.json").read_text()) == {"path": None}

    demos = read_demos(work / "data/demos/demos.parquet")
    new = demos.select(np.arange(5))
    new.traj_id = new.traj_id + 10_000
    write_demos(work / "new.parquet", new)
    params = {**PARAMS, "finetune": {**PARAMS["finetune"], "path": "new.parquet"}}
    before = {p: p.stat().st_mtime_ns for p in (work / "data/models/transfer").rglob("*.pt")}
    run = run_stage(work, "finetune", params)
    assert run.returncode == 0, run.stderr
    metrics = json.loads((work / "data/metrics/finetune.json").read_text())
    assert metrics["new_trajectories"] == 5 and 0 < metrics["share_of_sampling_new"] < 1
    assert {"before", "after"} <= set(metrics["per_seed"][0])
    assert (work / "data/finetune/policy/ours/seed_0.zip").exists()
    # fine-tuning continued the imitate stage's discriminator, saved beside its policy
    assert (work / "data/models/policy/ours/seed_0_discriminator.pt").exists()
    assert read_weights(work / "data/finetune/weights_new.parquet").weight.shape[0] == \
        new.n_transitions
    after = {p: p.stat().st_mtime_ns for p in (work / "data/models/transfer").rglob("*.pt")}
    assert before == after  # the discriminators were read, not retrained
    from stable_baselines3 import PPO

    from oodil.runtime.model_files import load_sb3

    start = load_sb3(PPO, work / "data/models/policy/ours/seed_0.zip").policy.state_dict()
    tuned = load_sb3(PPO, work / "data/finetune/policy/ours/seed_0.zip").policy.state_dict()
    assert any(not np.allclose(start[k], tuned[k]) for k in start)  # it did learn


def faster_copies(demos, first_id: int):
    """The pool's trajectories with their velocities (Driving obs 2, 3) times 10: transitions no
    source of the pool made."""
    odd = demos.select(np.arange(6))
    odd.obs = odd.obs.copy()
    odd.obs[:, 2:4] *= 10.0
    odd.traj_id = odd.traj_id + first_id
    odd.sim_state = odd.action = odd.reward = None
    return odd


@pytest.mark.slow
def test_unseen_transitions_are_flagged_and_adapt_gives_them_clusters_of_their_own(
        trained, tmp_path, capsys):
    pool = read_demos(trained / "data/demos/demos.parquet")
    models = str(trained / "data/models")
    # six of the pool's own trajectories that its scoring does not call far (which ones are
    # depends on the clustering, whose bits depend on the CPU)
    near = np.flatnonzero(~Scorer.load(models, pool=pool).score(pool).far)[10:16]
    mix = pool.select(near)
    mix.traj_id = mix.traj_id + 10_000
    mix.sim_state = mix.action = mix.reward = None
    from oodil.data import Demonstrations

    new = Demonstrations.concatenate([mix, faster_copies(pool, 20_000)])
    new.transferable = None
    path = tmp_path / "new.parquet"
    write_demos(path, new)
    with pytest.raises(ValueError, match="novelty model expects obs_dim"):
        Scorer.load(models, pool=dataclasses.replace(pool, obs=pool.obs[:, :-1])).score(new)
    as_is = Scorer.load(models, pool=pool).score(new)
    assert as_is.far[6:].all() and not as_is.far[:6].any()
    assert np.isfinite(as_is.novelty).all()

    out = tmp_path / "w.parquet"
    code = main(["score", str(path), "--models", models, "--pool",
                 str(trained / "data/demos/demos.parquet"), "--adapt", "--params",
                 str(trained / "params.yaml"), "-o", str(out)])
    assert code == 0
    assert "adapted: the 6 far trajectories in new clusters" in capsys.readouterr().out
    per_traj = pq.read_table(tmp_path / "w_trajectories.parquet").to_pandas()
    k = len(Scorer.load(models).cluster_model.centres)
    assert (per_traj.cluster[6:] >= k).all() and (per_traj.cluster[:6] < k).all()
    # the near trajectories keep their weights; the far ones get the new discriminators'
    np.testing.assert_allclose(per_traj.mean_weight[:6], as_is.trajectory_weights[:6],
                               atol=1e-6)
    assert not np.allclose(per_traj.mean_weight[6:], as_is.trajectory_weights[6:])
    for c in per_traj.cluster[6:].unique():
        assert (tmp_path / "w_adapted" / f"cluster_{c}" / "discriminator.pt").exists()


@pytest.mark.slow
def test_score_refuses_a_missing_pool_or_bad_adapt_settings_before_writing(trained, tmp_path,
                                                                         capsys):
    demos = str(trained / "data/demos/demos.parquet")
    out = tmp_path / "w.parquet"
    assert main(["score", demos, "--models", str(trained / "data/models"), "--pool",
                 str(tmp_path / "nope.parquet"), "-o", str(out)]) == 2
    assert "--pool" in capsys.readouterr().err
    bad = tmp_path / "params.yaml"
    bad.write_text((trained / "params.yaml").read_text().replace(
        "transfer:\n", "transfer:\n  stpes: 100\n", 1))
    assert main(["score", demos, "--models", str(trained / "data/models"), "--pool", demos,
                 "--adapt", "--params", str(bad), "-o", str(out)]) == 2
    assert "transfer.stpes" in capsys.readouterr().err
    assert not out.exists() and not (tmp_path / "w_adapted").exists()


@pytest.mark.slow
def test_finetune_adapts_far_demonstrations_before_fine_tuning(trained, tmp_path):
    work = tmp_path / "w"
    shutil.copytree(trained, work)
    write_demos(work / "new.parquet", faster_copies(read_demos(work / "data/demos/demos.parquet"),
                                                    30_000))
    params = {**PARAMS, "finetune": {**PARAMS["finetune"], "path": "new.parquet",
                                     "adapt": True}}
    run = run_stage(work, "finetune", params)
    assert run.returncode == 0, run.stderr
    metrics = json.loads((work / "data/metrics/finetune.json").read_text())
    assert metrics["far"] == 6 and metrics["adaptation"]["flagged"] == 6
    assert metrics["adaptation"]["env_steps"] >= PARAMS["transfer"]["steps"]
    for k in metrics["adaptation"]["new_clusters"]:
        assert (work / "data/finetune/adapted" / f"cluster_{k}" / "discriminator.pt").exists()


class _Captured(Exception):
    """Raised by a stand-in ``run_jobs`` once it holds the jobs ``adapt`` made."""


def _adapt_jobs(trained, monkeypatch, **transfer) -> list:
    """The new clusters' GAIL jobs ``adapt`` makes for the far demonstrations of a faster
    copy of the pool, under the trained pipeline's settings with ``transfer`` on top."""
    from oodil.config.settings import Settings
    from oodil.scenarios import target_env
    from oodil.weighting import adaptation
    from oodil.weighting.method import WeightSettings

    pool = read_demos(trained / "data/demos/demos.parquet")
    new = faster_copies(pool, 40_000)
    new.sim_state = pool.select(np.arange(6)).sim_state  # where their episodes began
    scorer = Scorer.load(trained / "data/models", pool=pool)
    scored = scorer.score(new)
    assert scored.far.any()
    params = {**PARAMS, "transfer": {**PARAMS["transfer"], **transfer}}
    jobs: list = []

    def capture(_run, made, *_args, **_kwargs):
        jobs.extend(made)
        raise _Captured

    monkeypatch.setattr(adaptation, "run_jobs", capture)
    with pytest.raises(_Captured):
        adaptation.adapt(scorer, new, scored, target_env(params),
                         WeightSettings.from_settings(Settings.from_params(params)),
                         trained / "unused", 1, 2)
    return jobs


@pytest.mark.slow
def test_adapt_trains_its_new_clusters_under_the_transfer_settings(trained, monkeypatch):
    """starts, select, steps and scaling as the transfer stage reads them (not the defaults):
    under scaling pool, the statistics of the pool the trained discriminators saw."""
    from oodil.data.standardise import mean_and_std

    jobs = _adapt_jobs(trained, monkeypatch, starts="own", scaling="pool",
                       select="least_distinguishable", checkpoint_every=1024, steps=4096)
    pool = read_demos(trained / "data/demos/demos.parquet")
    pool_mean, pool_std = mean_and_std(np.concatenate(pool.transitions()))
    assert jobs
    for job in jobs:
        assert job.steps == 4096
        assert job.starts is not None and len(job.starts) >= 1  # the far ones' own starts
        assert job.selection.name == "least_distinguishable"
        assert job.holdout is not None and job.holdout.any()
        mean, std = job.disc_scaling
        np.testing.assert_array_equal(mean, pool_mean)
        np.testing.assert_array_equal(std, pool_std)


@pytest.mark.slow
def test_adapt_refuses_pool_scaling_for_discriminators_scaled_per_cluster(trained,
                                                                          monkeypatch):
    from oodil.weighting import scoring

    load = Scorer.load

    def per_cluster(cls, *args, **kwargs):  # as transfer.scaling: cluster trains them
        scorer = load(*args, **kwargs)
        for i, d in enumerate(scorer.discriminators.values()):
            d.std = d.std * (i + 1)
        return scorer

    jobs = _adapt_jobs(trained, monkeypatch, scaling="cluster")
    assert jobs and all(job.disc_scaling is None for job in jobs)
    monkeypatch.setattr(scoring.Scorer, "load", classmethod(per_cluster))
    with pytest.raises(ValueError, match=r"trained under transfer\.scaling: cluster"):
        _adapt_jobs(trained, monkeypatch, scaling="pool")


@pytest.mark.slow
def test_finetune_keeps_the_checkpoint_imitate_select_chooses(trained, tmp_path):
    """Under least_distinguishable the fine-tuned policy is one of checkpoints taken every
    checkpoint_every steps of the fine-tuning (counted from the trained policy's own steps),
    judged on a held-out share of old and new demonstrations."""
    work = tmp_path / "w"
    shutil.copytree(trained, work)
    select = {"select": "least_distinguishable", "checkpoint_every": 1024, "holdout": 0.2}
    params = {**PARAMS, "imitate": {**PARAMS["imitate"], **select}}
    run = run_stage(work, "imitate", params)
    assert run.returncode == 0, run.stderr
    write_demos(work / "new.parquet", faster_copies(read_demos(work / "data/demos/demos.parquet"),
                                                    30_000))
    params["finetune"] = {**PARAMS["finetune"], "path": "new.parquet", "steps": 2048}
    run = run_stage(work, "finetune", params)
    assert run.returncode == 0, run.stderr
    (per_seed,) = json.loads((work / "data/metrics/finetune.json").read_text())["per_seed"]
    selection = per_seed["selection"]
    assert selection["rule"] == "least_distinguishable"
    trained_steps = PARAMS["imitate"]["steps"]
    steps = [c["step"] for c in selection["checkpoints"]]
    assert trained_steps < steps[0] and steps[-1] >= trained_steps + 2048
    rollout = PARAMS["gail"]["n_envs"] * PARAMS["gail"]["n_steps"]
    assert rollout < 1024 and len(steps) <= 2048 // 1024 + 1  # not one at every rollout
    assert selection["kept_step"] in steps
