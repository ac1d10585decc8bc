"""transfer.score, transfer.starts and transfer.scaling: how each cluster's GAIL is run and
how its discriminator's logits become weights."""

import numpy as np
import pyarrow as pa
import pytest
from conftest import make_table

from oodil.adversarial.selection import LeastDistinguishable
from oodil.config.settings import GAILConfig, check_transfer_score
from oodil.data import validate_table
from oodil.envs.driving_world import DrivingDynamics
from oodil.imitators.ppo_gail import PPOGAIL
from oodil.scenarios.driving import DrivingTarget
from oodil.weighting.transfer import TransferResult, clustered_gail_weights, transfer_jobs
from oodil.weighting.transferability import sigmoid, transferability

PPO_GAIL = PPOGAIL(GAILConfig())  # PPO-GAIL at the default settings

LOGITS = np.array([-3, -3, 5, 5, 2.0, -1.0, 0.5], dtype=np.float32)
TRAJ = np.array([0, 0, 0, 0, 1, 1, 2])


def _driving(max_episode_steps: int = 5) -> DrivingTarget:
    return DrivingTarget(DrivingDynamics((0.4, 0.25), 1.0), max_episode_steps=max_episode_steps)


def test_the_authors_score_is_the_sigmoid_of_the_mean_logit_per_trajectory():
    out = transferability(LOGITS, TRAJ, "trajectory_logit")
    assert out.dtype == np.float32 and out.shape == LOGITS.shape
    np.testing.assert_allclose(out[:4], 1 / (1 + np.exp(-1.0)), rtol=1e-6)  # 0.731
    np.testing.assert_allclose(out[4:6], sigmoid(0.5), rtol=1e-6)
    # the geometric mean of D for the same logits is far lower (0.22), the arithmetic 0.49
    geo = transferability(LOGITS, TRAJ, "trajectory")
    np.testing.assert_allclose(geo[0], np.sqrt(sigmoid(-3) * sigmoid(5)), rtol=1e-5)
    np.testing.assert_allclose(transferability(LOGITS, TRAJ, "trajectory_mean")[0],
                               (sigmoid(-3) + sigmoid(5)) / 2, rtol=1e-6)


def test_trajectory_rules_weigh_every_transition_of_a_path_alike_and_transition_does_not():
    for rule in ("trajectory_logit", "trajectory", "trajectory_mean"):
        out = transferability(LOGITS, TRAJ, rule)
        for path in (out[:4], out[4:6], out[6:]):
            assert np.ptp(path) == 0, rule
    per_transition = transferability(LOGITS, TRAJ, "transition")
    np.testing.assert_allclose(per_transition, sigmoid(LOGITS), rtol=1e-6)
    assert np.ptp(per_transition[:4]) > 0.9


def test_clustered_weights_follow_the_score_rule_not_each_transitions_d():
    _, demos = validate_table(make_table(lengths=(5, 4, 6)))  # 4, 3, 5 transitions
    results = [TransferResult("ours", 1, np.array([-3, -3, 5, 5, 0, 0, 0, 0, 4], np.float32),
                              0, 0.0),
               TransferResult("ours", 0, np.array([1.0, -1.0, 3.0], np.float32), 0, 0.0)]
    w = clustered_gail_weights(demos, np.array([1, 0, 1]), results, "trajectory_logit")
    np.testing.assert_allclose(w[:4], sigmoid(1.0), rtol=1e-6)
    np.testing.assert_allclose(w[4:7], sigmoid(1.0), rtol=1e-6)
    np.testing.assert_allclose(w[7:], sigmoid(0.8), rtol=1e-6)
    np.testing.assert_allclose(clustered_gail_weights(demos, np.array([1, 0, 1]), results)[:4],
                               sigmoid(np.array([-3, -3, 5, 5])), rtol=1e-6)


def test_every_transfer_score_name_has_its_rule_and_no_other():
    from oodil.config.settings import TRANSFER_SCORES
    from oodil.weighting.transferability import TRAJECTORY_RULES

    assert set(TRAJECTORY_RULES) | {"transition"} == set(TRANSFER_SCORES)


def test_unknown_settings_are_refused():
    assert check_transfer_score("trajectory_logit") == "trajectory_logit"
    with pytest.raises(ValueError, match=r"transfer\.score must be one of"):
        check_transfer_score("episode")
    from oodil.config.settings import TransferSettings
    with pytest.raises(ValueError, match=r"transfer\.starts must be one of"):
        TransferSettings(starts="mine")
    with pytest.raises(ValueError, match=r"transfer\.scaling must be one of"):
        TransferSettings(scaling="global")


def test_each_cluster_job_knows_which_of_its_transitions_end_by_termination(tmp_path):
    _, demos = validate_table(make_table(lengths=(5, 4, 6)))  # 4, 3, 5 transitions
    jobs = transfer_jobs(demos, "ours", np.array([1, 0, 1]), _driving(), PPO_GAIL, 10, 0,
                         tmp_path)
    by_cluster = {job.cluster: job for job in jobs}
    assert by_cluster[0].terminal.tolist() == [False, False, True]  # 3 < 5 steps: terminated
    assert by_cluster[1].terminal.tolist() == [False] * 3 + [True] + [False] * 5  # 5: cut off
    assert len(by_cluster[1].s) == 9


def test_closest_length_judges_every_cluster_even_one_of_a_single_trajectory(tmp_path):
    """Unlike least_distinguishable (which needs two trajectories to hold one out), the
    length rule holds nothing out, so a one-trajectory cluster keeps its closest checkpoint
    too, and each job carries its transitions' trajectories for the probes."""
    from oodil.adversarial.selection import ClosestLength

    _, demos = validate_table(make_table(lengths=(5, 4, 6)))  # 4, 3, 5 transitions
    rule = ClosestLength(4)
    jobs = {j.cluster: j for j in transfer_jobs(demos, "ours", np.array([1, 0, 1]),
                                                _driving(), PPO_GAIL, 10, 0, tmp_path,
                                                select=rule)}
    assert jobs[0].selection == rule and jobs[0].holdout is None
    assert jobs[0].traj.tolist() == [1, 1, 1]
    assert jobs[1].traj.tolist() == [0] * 4 + [2] * 5
    least = {j.cluster: j for j in transfer_jobs(demos, "ours", np.array([1, 0, 1]),
                                                 _driving(), PPO_GAIL, 10, 0, tmp_path,
                                                 select=LeastDistinguishable(4))}
    assert least[0].selection.name == "last"  # one trajectory: nothing to hold out


def _with_sim_state(lengths: tuple[int, ...], first_x: list[float]):
    n = sum(lengths)
    state = np.zeros((n, 3))
    state[:, 1] = 2.0
    state[:, 2] = np.pi / 2
    state[np.r_[0, np.cumsum(lengths)[:-1]], 0] = first_x
    col = pa.array([list(r) for r in state], pa.list_(pa.float64()))
    _, demos = validate_table(make_table(lengths=lengths, obs_dim=6, sim_state=col), obs_dim=6)
    return demos


def test_own_starts_give_each_cluster_its_own_trajectories_first_states(tmp_path):
    demos = _with_sim_state((5, 4, 6, 5), [5.0, 30.0, 7.0, 55.0])
    labels = np.array([0, 1, 0, 2])
    jobs = {j.cluster: j for j in transfer_jobs(demos, "ours", labels, _driving(), PPO_GAIL,
                                                10, 0, tmp_path, starts="own")}
    assert sorted(jobs[0].starts[:, 0].tolist()) == [5.0, 7.0]
    assert jobs[1].starts[:, 0].tolist() == [30.0]
    assert jobs[2].starts[:, 0].tolist() == [55.0]
    target = transfer_jobs(demos, "ours", labels, _driving(), PPO_GAIL, 10, 0, tmp_path)
    assert all(j.starts is None for j in target)


def test_an_own_start_env_begins_every_episode_at_one_of_its_states():
    from oodil.envs.starts import StartingFrom

    starts = np.array([[5.0, 2.0, np.pi / 2], [7.0, 2.0, np.pi / 2]])
    env = StartingFrom(_driving(max_episode_steps=3), starts).make(8)
    env.reset(seed=0)
    began = [env.sim_states()[:, 0].copy()]
    for _ in range(7):  # two time limits: every car restarts twice
        _, _, term, trunc, _ = env.step(np.zeros((8, 1), np.float32))
        done = term | trunc
        began.append(env.sim_states()[done, 0])
    firsts = np.concatenate(began)
    assert len(firsts) >= 16 and set(np.round(firsts, 6)) == {5.0, 7.0}
    assert np.all(env.sim_states()[:, 1] > 0)  # the cars moved on from y = 2 since


def test_pool_scaling_gives_every_cluster_the_pools_statistics(tmp_path):
    from oodil.adversarial.gail import train_gail
    from oodil.data.standardise import mean_and_std

    demos = _with_sim_state((5, 4, 6, 5), [5.0, 30.0, 7.0, 55.0])
    rows, _ = demos.transition_index()
    mean, std = mean_and_std(np.concatenate(demos.transitions(rows)))
    jobs = transfer_jobs(demos, "ours", np.array([0, 1, 0, 1]), _driving(), PPO_GAIL, 10, 0,
                         tmp_path, scaling="pool")
    for job in jobs:
        np.testing.assert_array_equal(job.disc_scaling[0], mean)
        np.testing.assert_array_equal(job.disc_scaling[1], std)
    own = transfer_jobs(demos, "ours", np.array([0, 1, 0, 1]), _driving(), PPO_GAIL, 10, 0,
                        tmp_path)
    assert all(j.disc_scaling is None for j in own)
    cfg = GAILConfig(n_envs=4, n_steps=8, batch_size=32, n_epochs=1)
    job = jobs[0]
    result = train_gail(_driving(20).make, job.s, job.s_next, None, cfg, 32, 0,
                        disc_scaling=job.disc_scaling)
    np.testing.assert_allclose(result.discriminator.mean.numpy(), np.r_[mean, mean], rtol=1e-6)
    assert not np.allclose(mean, mean_and_std(np.concatenate([job.s, job.s_next]))[0])


def test_select_holds_whole_trajectories_out_of_clusters_that_have_two_or_more(tmp_path):
    demos = _with_sim_state((5, 4, 6, 5, 7), [5.0, 30.0, 7.0, 55.0, 8.0])
    labels = np.array([0, 1, 0, 2, 0])
    jobs = {j.cluster: j for j in transfer_jobs(
        demos, "ours", labels, _driving(), PPO_GAIL, 10, 0, tmp_path,
        select=LeastDistinguishable(4, 0.34))}
    held = jobs[0].holdout  # cluster 0: trajectories of 4, 5 and 6 transitions
    assert held is not None and len(held) == 15
    runs = [held[:4], held[4:9], held[9:]]
    assert all(r.all() or not r.any() for r in runs) and sum(r[0] for r in runs) == 1
    assert jobs[1].holdout is None and jobs[2].holdout is None  # one trajectory each
    assert jobs[0].selection == LeastDistinguishable(4, 0.34)
    assert jobs[1].selection.name == "last"  # nothing to hold out: the last D_k


def test_the_d_k_kept_is_the_discriminator_of_the_kept_checkpoint(tmp_path):
    import json

    import torch

    from oodil.adversarial.gail import train_gail
    from oodil.adversarial.selection import Checkpoints
    from oodil.weighting.transfer import run_transfer_job

    demos = _with_sim_state((30, 30, 30), [5.0, 30.0, 55.0])
    cfg = GAILConfig(n_envs=4, n_steps=8, batch_size=32, n_epochs=1, disc_batch=32)
    (job,) = transfer_jobs(demos, "ours", np.zeros(3, int), _driving(20), PPOGAIL(cfg), 96, 0,
                           tmp_path, select=LeastDistinguishable(32, 0.34))
    held = job.holdout
    cp = Checkpoints.from_holdout(job.s[held], job.s_next[held], np.ones(int(held.sum())), 32,
                                  96, job.seed, keep_discriminator=True)
    result = train_gail(job.env.make, job.s, job.s_next, (~held).astype(float), cfg, 96,
                        job.seed, checkpoints=cp)
    kept = cp.steps.index(result.selection["kept_step"])
    assert len(cp.discriminators) == len(cp.steps) >= 3
    for name, value in result.discriminator.state_dict().items():
        torch.testing.assert_close(value, cp.discriminators[kept][name])
    # each recorded D judged its rollout before that rollout's updates: none is the final D
    assert not torch.equal(cp.discriminators[-1]["net.0.weight"],
                           cp.discriminators[0]["net.0.weight"])
    # the transfer job does the same and reads its logits from the D it keeps
    res = run_transfer_job(job)
    info = json.loads((tmp_path / "cluster_0" / "job.json").read_text())
    assert info["selection"]["rule"] == "least_distinguishable"
    from oodil.adversarial.discriminator import load_discriminator
    disc = load_discriminator(str(tmp_path / "cluster_0" / "discriminator.pt"))
    np.testing.assert_allclose(res.logits, disc.logit_policy(job.s, job.s_next), rtol=1e-5)


def test_drivings_ours_weighs_trajectories_as_the_authors_do(repo):
    from oodil.config.compose import compose
    from oodil.config.settings import load_settings

    params = compose(["scenario=driving"])
    assert params["transfer"]["score"] == "trajectory_logit"
    assert (params["transfer"]["starts"], params["transfer"]["scaling"]) == ("own", "pool")
    committed = load_settings(repo / "params.yaml").transfer
    assert (committed.score, committed.starts, committed.scaling) == (
        "trajectory_logit", "own", "pool")
