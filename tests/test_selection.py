"""Which GAIL checkpoint is kept (imitate.select): chosen from held-out demonstrations and the
policy's own rollouts only, never from the true reward."""

import numpy as np
import pytest
import torch

from oodil.adversarial.gail import train_gail
from oodil.adversarial.selection import (
    Checkpoints,
    LeastDistinguishable,
    holdout_mask,
    length_gaps,
    lowest_later,
    two_sample_auc,
)
from oodil.config.settings import GAILConfig, ImitateSettings
from oodil.envs import DrivingVectorEnv
from oodil.policy.imitation import ImitateJob, run_imitate_job


def test_holdout_takes_whole_trajectories_in_the_stated_share():
    traj = np.repeat(np.arange(20), 5)
    held = holdout_mask(traj, 0.1, seed=0)
    assert held.sum() == 10  # 2 of 20 trajectories, 5 transitions each
    for t in np.unique(traj):
        assert len(np.unique(held[traj == t])) == 1  # a trajectory is in or out, whole
    assert not np.array_equal(held, holdout_mask(traj, 0.1, seed=1))
    assert holdout_mask(np.array([0, 0, 1, 1]), 0.5, seed=0).sum() == 2  # one of two
    with pytest.raises(ValueError, match="at least 2"):
        holdout_mask(np.zeros(5, int), 0.1, seed=0)


def test_two_sample_auc_is_near_half_for_one_distribution_and_near_one_for_two():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(2000, 4)), rng.normal(size=(2000, 4))
    assert abs(two_sample_auc(a, b, seed=0) - 0.5) < 0.06
    assert two_sample_auc(a, b + 1.0, seed=0) > 0.85


def test_the_checkpoint_kept_is_the_one_whose_rollouts_match_the_held_out_demos():
    rng = np.random.default_rng(0)
    demo_s = rng.normal(size=(3000, 2))
    demo_next = demo_s + 0.5
    ckpt = Checkpoints.from_holdout(demo_s, demo_next, np.ones(3000), every=10, total=30,
                                    seed=0)
    policy = torch.nn.Linear(2, 1)
    for step, shift in ((10, 3.0), (20, 0.5), (30, 1.5)):  # the demos move by 0.5
        torch.nn.init.constant_(policy.weight, float(step))
        s = rng.normal(size=(3000, 2))
        ckpt.record(step, policy, s, s + shift)
    kept, scores = ckpt.choose()
    assert ckpt.steps[kept] == 20
    assert [row["step"] for row in scores] == [10, 20, 30]
    assert scores[1]["distinguishability"] < 0.6 < scores[2]["distinguishability"]
    assert float(ckpt.states[kept]["weight"][0, 0]) == 20.0  # its own parameters, copied


def test_weights_shape_the_held_out_sample():
    """The held-out demonstrations are drawn ∝ the method's weights: with weight only on the
    mode that moves by +0.5, rollouts moving by +0.5 are the ones that look alike."""
    rng = np.random.default_rng(1)
    s = rng.normal(size=(4000, 2))
    s_next = s + np.where(np.arange(4000)[:, None] < 2000, 0.5, -2.0)
    w = (np.arange(4000) < 2000).astype(float)
    ckpt = Checkpoints.from_holdout(s, s_next, w, every=1, total=2, seed=0)
    policy = torch.nn.Linear(2, 1)
    for step, shift in ((1, -2.0), (2, 0.5)):
        p = rng.normal(size=(3000, 2))
        ckpt.record(step, policy, p, p + shift)
    assert ckpt.steps[ckpt.choose()[0]] == 2
    with pytest.raises(ValueError, match="weigh 0"):
        Checkpoints.from_holdout(s, s_next, np.zeros(4000), every=1, total=2, seed=0)


def test_the_kept_checkpoint_does_not_depend_on_the_true_reward():
    """Two runs whose evaluators (the only path of the true reward) report opposite returns keep
    the same checkpoint and the same policy: the rule never reads them."""
    cfg = GAILConfig(n_envs=4, n_steps=16, batch_size=32, disc_updates=1, disc_batch=32)
    rng = np.random.default_rng(0)
    demo = rng.normal(size=(400, 6)).astype(np.float32)
    kept = []
    for sign in (1.0, -1.0):
        def evaluator(model, disc, sign=sign) -> dict:
            return {"return_mean": sign * model.num_timesteps, "success_rate": None}

        ckpt = Checkpoints.from_holdout(demo[:80], demo[:80] + 0.1, np.ones(80), every=64,
                                        total=256, seed=0)
        result = train_gail(lambda n: DrivingVectorEnv(n, max_episode_steps=50), demo[80:],
                            demo[80:] + 0.1, None, cfg, 256, seed=0, evaluator=evaluator,
                            eval_every=64, checkpoints=ckpt)
        kept.append((result.selection, [p.detach().clone() for p in
                                        result.model.policy.parameters()]))
    assert kept[0][0] == kept[1][0]
    assert [c["step"] for c in kept[0][0]["checkpoints"]] == [64, 128, 192, 256]
    assert all(torch.equal(a, b) for a, b in zip(kept[0][1], kept[1][1], strict=True))


def test_an_imitate_job_with_holdout_never_trains_on_the_held_out_demos(tmp_path):
    from types import SimpleNamespace

    seen = {}

    def fake_train(make_env, s, s_next, weights, steps, seed, **kw):
        seen.update(weights=weights, checkpoints=kw["checkpoints"])
        raise RuntimeError("stop here")

    s = np.random.default_rng(0).normal(size=(100, 6)).astype(np.float32)
    held = np.arange(100) < 10
    job = ImitateJob(method="ours", seed=0, s=s, s_next=s + 0.1, weights=np.ones(100),
                     env=SimpleNamespace(make=None),
                     imitator=SimpleNamespace(name="any", train=fake_train), steps=100,
                     eval_every=0, eval_episodes=1, eval_seed=0,
                     out_path=str(tmp_path / "p.zip"), holdout=held,
                     selection=LeastDistinguishable(50))
    with pytest.raises(RuntimeError, match="stop here"):
        run_imitate_job(job)
    assert (seen["weights"][held] == 0).all() and (seen["weights"][~held] == 1).all()
    assert len(seen["checkpoints"].demo) == 10


def test_imitate_settings_refuse_a_selection_they_cannot_run():
    with pytest.raises(ValueError, match=r"imitate\.select"):
        ImitateSettings(select="best_return")
    with pytest.raises(ValueError, match=r"imitate\.checkpoint_every"):
        ImitateSettings(select="least_distinguishable")
    with pytest.raises(ValueError, match=r"imitate\.holdout"):
        ImitateSettings(select="least_distinguishable", checkpoint_every=10, holdout=0.9)
    assert ImitateSettings(select="least_distinguishable", checkpoint_every=10).holdout == 0.1


@pytest.mark.slow
def test_the_pipeline_keeps_the_chosen_checkpoint_and_says_which(tmp_path):
    """imitate with least_distinguishable: every policy's description names its checkpoints
    and the one kept, and evaluate.json records the kept step and every checkpoint's score
    per seed."""
    import json

    from conftest import run_stage, tiny_params

    params = tiny_params(**{
        "transfer.steps": 4096, "gail.n_envs": 8, "gail.n_steps": 64, "gail.batch_size": 256,
        "gail.n_epochs": 1, "n_workers": 1, "methods": ["ours", "naive_gail"],
        "imitate.steps": 4096, "imitate.eval_every": 0, "imitate.select":
        "least_distinguishable", "imitate.checkpoint_every": 1024, "evaluate.episodes": 2})
    for stage in ("demos", "cluster", "transfer", "imitate", "evaluate"):
        done = run_stage(tmp_path, stage, params)
        assert done.returncode == 0, done.stderr
    seed = params["imitate"]["seeds"][0]
    evaluation = json.loads((tmp_path / "data/metrics/evaluate.json").read_text())
    for method in ("ours", "naive_gail"):
        description = json.loads((tmp_path / f"data/models/policy/{method}/seed_{seed}.json")
                                 .read_text())
        selection = description["selection"]
        steps = [c["step"] for c in selection["checkpoints"]]
        assert steps == [1024, 2048, 3072, 4096]  # every 1024 (never the untrained first)
        assert selection["kept_step"] in steps
        kept = evaluation["methods"][method]["per_seed"][0]
        assert kept["kept_step"] == selection["kept_step"]
        assert kept["checkpoints"] == selection["checkpoints"]  # why, readable from a summary


def test_each_select_name_is_one_rule_class_chosen_once():
    from oodil.adversarial.selection import RULES, KeepLast, selection_rule
    from oodil.config.settings import SELECT_RULES

    assert set(RULES) == set(SELECT_RULES)
    traj = np.repeat(np.arange(10), 5)
    assert selection_rule("last", 8, 0.2) == KeepLast()
    assert selection_rule("last", 8, 0.2).held_out(traj, 0) is None
    rule = selection_rule("least_distinguishable", 8, 0.2)
    assert rule == LeastDistinguishable(8, 0.2)
    np.testing.assert_array_equal(rule.held_out(traj, 3), holdout_mask(traj, 0.2, 3))
    s = np.zeros((50, 2), np.float32)
    w, checkpoints = rule.checkpoints(s, s + 1, None, rule.held_out(traj, 3), 100, 3)
    assert checkpoints.rule == "least_distinguishable" and checkpoints.every == 8
    assert (w[rule.held_out(traj, 3)] == 0).all()


class _LengthEnv:
    """n copies of a toy task whose episode ends after ``action`` steps and pays 1000 per
    step to episodes of 5 steps: a rule that read the reward would keep the 5-step policy."""

    def __init__(self, n: int, seeds: list) -> None:
        self.n, self.seeds = n, seeds

    def reset(self, seed=None):
        self.seeds.append(seed)
        self.t = np.zeros(self.n)
        return np.zeros((self.n, 1), np.float32), {}

    def step(self, action):
        self.t += 1
        ends = self.t >= np.asarray(action).reshape(-1)
        reward = np.where(np.asarray(action).reshape(-1) == 5, 1000.0, 0.0)
        return np.zeros((self.n, 1), np.float32), reward, ends, np.zeros(self.n, bool), {}

    def close(self) -> None:
        pass


class _ConstantPolicy(torch.nn.Module):
    """Acts ``length`` whatever it sees, deterministic or not."""

    def __init__(self, length: float) -> None:
        super().__init__()
        self.length = torch.nn.Parameter(torch.tensor(float(length)))

    def predict(self, obs, deterministic=False):
        assert deterministic  # the probes play the deterministic policy
        return np.full((len(obs), 1), float(self.length.detach())), None


def test_demonstration_length_weighs_each_trajectory_by_its_mean_weight_squared():
    """0/1 and equal weights give the plain mean length of the trajectories kept; graded ones
    lean to the most trusted (a trajectory's weight is its transitions' mean)."""
    from oodil.adversarial.selection import demonstration_length

    traj = np.repeat([0, 1, 2], [10, 30, 20])
    assert demonstration_length(traj, None) == (20.0, 30)
    assert demonstration_length(traj, np.full(60, 1e-200))[0] == pytest.approx(20.0)  # scale-free
    labels = np.concatenate([np.ones(10), np.zeros(30), np.ones(20)])
    assert demonstration_length(traj, labels) == (15.0, 20)  # 30 weighs 0
    w = np.concatenate([np.ones(10), np.zeros(30), np.r_[np.full(10, 2.0), np.full(10, 4.0)]])
    # mean weights 1, 0, 3: (10 * 1 + 20 * 9) / (1 + 9), not (10 * 1 + 20 * 3) / 4 = 17.5
    assert demonstration_length(traj, w) == (pytest.approx(19.0), 20)
    with pytest.raises(ValueError, match="weighs 0"):
        demonstration_length(traj, np.zeros(60))


def test_every_rule_keeps_the_lowest_score_and_the_later_checkpoint_on_a_tie():
    assert lowest_later([0.3, 0.1, 0.2, 0.1]) == 3
    assert lowest_later([0.3, 0.1, 0.2, 0.1], candidates=[0, 2]) == 2
    assert length_gaps([5, 12, 18], 12.0) == [7 / 12, 0.0, 0.5]
    assert lowest_later(length_gaps([5, 14, 10], 12.0)) == 2  # 10 and 14 tie: the later


def test_closest_length_keeps_the_checkpoint_whose_episodes_last_as_the_demos_do():
    """Demonstrations of 12 transitions; checkpoints whose episodes last 5 (paid most), 20
    (counted as 12, the longest demonstration: a tie, the later wins), 12 and 8 steps."""
    from oodil.adversarial.selection import SELECT_SEED, ClosestLength

    seeds: list = []
    traj = np.repeat(np.arange(4), 12)
    s = np.zeros((48, 1), np.float32)
    rule = ClosestLength(checkpoint_every=10)
    assert rule.held_out(traj, 0) is None  # nothing held out
    w, ckpt = rule.checkpoints(s, s, None, None, total=40, seed=3, traj=traj,
                               make_env=lambda n: _LengthEnv(n, seeds))
    assert w is None and ckpt.reference_length == 12.0 and ckpt.length_cap == 12
    for step, length in ((10, 5), (20, 20), (30, 12), (40, 8)):
        ckpt.record(step, _ConstantPolicy(length), s, s)
    kept, scores = ckpt.choose()
    assert ckpt.steps[kept] == 30
    assert [row["episode_length"] for row in scores] == [5.0, 12.0, 12.0, 8.0]
    assert float(ckpt.states[kept]["length"]) == 12.0
    assert ckpt.probe_steps == 10 * (5 + 20 + 12 + 8)  # every probe's env steps counted
    assert set(seeds) == {SELECT_SEED + 3000}  # selection seeds, never evaluation's
    with pytest.raises(ValueError, match="trajectory and the target"):
        rule.checkpoints(s, s, None, None, total=40, seed=3)


@pytest.mark.parametrize("rule", ["closest_length", "closest_states", "closest_ends"])
def test_an_imitate_job_under_a_probing_rule_records_its_probes(tmp_path, rule):
    """A tiny Driving run through run_imitate_job: every checkpoint probed, the env steps
    of the probes recorded beside the choice."""
    from oodil.adversarial.selection import selection_rule
    from oodil.imitators.ppo_gail import PPOGAIL

    rng = np.random.default_rng(0)
    s = rng.normal(size=(200, 6)).astype(np.float32)
    traj = np.repeat(np.arange(4), 50)

    class Target:
        max_episode_steps = 30

        def make(self, n):
            return DrivingVectorEnv(n, max_episode_steps=30)

    cfg = GAILConfig(n_envs=4, n_steps=16, batch_size=32, disc_updates=1, disc_batch=32)
    job = ImitateJob(method="ours", seed=0, s=s, s_next=s + 0.1, weights=np.ones(200),
                     env=Target(), imitator=PPOGAIL(cfg), steps=192, eval_every=0,
                     eval_episodes=1, eval_seed=0, out_path=str(tmp_path / "p.zip"),
                     selection=selection_rule(rule, 64), traj=traj)
    result = run_imitate_job(job)
    selection = result.selection
    assert selection["rule"] == rule
    if rule in ("closest_states", "closest_ends"):
        gaps = [c["state_gap" if rule == "closest_states" else "end_gap"]
                for c in selection["checkpoints"]]
        assert all(g > 0 for g in gaps) and min(gaps) == gaps[[c["step"] for c in selection[
            "checkpoints"]].index(selection["kept_step"])]
    assert [c["step"] for c in selection["checkpoints"]] == [64, 128, 192]
    assert all(1 <= c["episode_length"] <= 30 for c in selection["checkpoints"])
    assert selection["probe_env_steps"] >= 3 * 10  # 10 episodes of >= 1 step per checkpoint


class _StateEnv:
    """n copies of a toy task whose state is the last action and that ends after 6 steps (3
    under ``short_action``), paying 1000 per step to action 0: a rule that read the reward
    would keep that policy."""

    def __init__(self, n: int, seeds: list, short_action: float | None = None) -> None:
        self.n, self.seeds, self.short_action = n, seeds, short_action

    def reset(self, seed=None):
        self.seeds.append(seed)
        self.t = 0
        return np.full((self.n, 1), -1.0, np.float32), {}

    def step(self, action):
        self.t += 1
        a = np.asarray(action, np.float32).reshape(-1, 1)
        ends = np.full(self.n, self.t >= (3 if a[0, 0] == self.short_action else 6))
        return a, np.where(a[:, 0] == 0, 1000.0, 0.0), ends, np.zeros(self.n, bool), {}

    def close(self) -> None:
        pass


def test_the_state_gap_is_zero_on_the_demonstrations_own_states_and_follows_their_weights():
    from oodil.adversarial.selection import StateGap

    rng = np.random.default_rng(0)
    near, far = rng.normal(0, 1, (2000, 3)), rng.normal(10, 1, (2000, 3))
    s = np.concatenate([near, far])
    gap = StateGap.of(s, np.concatenate([np.ones(2000), np.zeros(2000)]), seed=0)
    assert gap(rng.normal(0, 1, (3000, 3))) < 0.1 < 1.0 < gap(rng.normal(10, 1, (3000, 3)))
    assert gap(rng.normal(2, 1, (3000, 3))) == pytest.approx(2.0, abs=0.15)  # in their stds
    flipped = StateGap.of(s, np.concatenate([np.zeros(2000), np.ones(2000)]), seed=0)
    assert flipped(far) < 0.1 < 1.0 < flipped(near)
    with pytest.raises(ValueError, match="weighs 0"):
        StateGap.of(s, np.zeros(4000), seed=0)


def test_closest_states_keeps_the_checkpoint_whose_states_match_the_demos():
    """Demonstration states at 3 (weight 1) and at 7 (weight 0); checkpoints acting 0 (paid
    most), 7, 3 and 5: the one at 3 is kept, probed on selection seeds only."""
    from oodil.adversarial.selection import SELECT_SEED, ClosestStates, selection_rule

    seeds: list = []
    rng = np.random.default_rng(1)
    s = np.concatenate([3 + 0.1 * rng.normal(size=(60, 1)), np.full((60, 1), 7.0)])
    w = np.concatenate([np.ones(60), np.zeros(60)])
    traj = np.repeat(np.arange(20), 6)  # trajectories of 6 transitions, as the episodes
    rule = selection_rule("closest_states", 10)
    assert rule == ClosestStates(10) and rule.held_out(np.zeros(120, int), 0) is None
    kept_w, ckpt = rule.checkpoints(s, s, w, None, total=40, seed=2, traj=traj,
                                    make_env=lambda n: _StateEnv(n, seeds))
    assert kept_w is w
    for step, action in ((10, 0), (20, 7), (30, 3), (40, 5)):
        ckpt.record(step, _ConstantPolicy(action), s, s)
    kept, scores = ckpt.choose()
    assert ckpt.steps[kept] == 30 and float(ckpt.states[kept]["length"]) == 3.0
    assert [row["episode_length"] for row in scores] == [6.0] * 4
    assert scores[2]["state_gap"] < min(scores[i]["state_gap"] for i in (0, 1, 3))
    assert ckpt.probe_steps == 4 * 10 * 6
    assert set(seeds) == {SELECT_SEED + 2000}
    with pytest.raises(ValueError, match="trajectory and the target"):
        rule.checkpoints(s, s, w, None, total=40, seed=2, traj=traj)


def test_closest_states_keeps_only_checkpoints_as_long_as_the_demos():
    """The checkpoint acting 3 visits the demonstrations' states but its episodes end after 3
    of their 6 steps: the one acting 5, as long as they are and next closest, is kept."""
    from oodil.adversarial.selection import selection_rule

    rng = np.random.default_rng(1)
    s = 3 + 0.1 * rng.normal(size=(120, 1))
    _, ckpt = selection_rule("closest_states", 10).checkpoints(
        s, s, np.ones(120), None, total=30, seed=0, traj=np.repeat(np.arange(20), 6),
        make_env=lambda n: _StateEnv(n, [], short_action=3.0))
    for step, action in ((10, 7), (20, 3), (30, 5)):
        ckpt.record(step, _ConstantPolicy(action), s, s)
    kept, scores = ckpt.choose()
    assert [row["episode_length"] for row in scores] == [6.0, 3.0, 6.0]
    assert scores[1]["state_gap"] < scores[2]["state_gap"] < scores[0]["state_gap"]
    assert ckpt.steps[kept] == 30 and [row["length_gap"] for row in scores] == [0, 0.5, 0]


def test_closest_ends_keeps_the_checkpoint_that_ends_where_the_weighted_demos_end():
    """Demonstrations hold 3 until their last state: 7 in those of weight 1, 5 in the three
    times as many of weight 0. Checkpoints acting 0 (paid most), 3 (the demonstrations'
    states all along but their end), 5 (the unweighted majority's end) and 7: the one
    ending at 7 is kept, probed on selection seeds only; closest_states keeps the one at 3."""
    from oodil.adversarial.selection import SELECT_SEED, ClosestEnds, selection_rule

    one = np.array([3.0] * 5)
    s = np.concatenate([np.r_[one, 7.0]] * 10 + [np.r_[one, 5.0]] * 30)[:, None]
    w = np.r_[np.ones(60), np.zeros(180)]
    traj = np.repeat(np.arange(40), 6)
    rule = selection_rule("closest_ends", 10)
    assert rule == ClosestEnds(10) and rule.held_out(traj, 0) is None
    kept, scores = {}, {}
    for name in ("closest_ends", "closest_states"):
        seeds: list = []
        _, ckpt = selection_rule(name, 10).checkpoints(
            s, s, w, None, total=40, seed=4, traj=traj,
            make_env=lambda n, seeds=seeds: _StateEnv(n, seeds))
        for step, action in ((10, 0), (20, 3), (30, 5), (40, 7)):
            ckpt.record(step, _ConstantPolicy(action), s, s)
        index, scores[name] = ckpt.choose()
        kept[name] = float(ckpt.states[index]["length"])
        assert set(seeds) == {SELECT_SEED + 4000}
    assert kept == {"closest_ends": 7.0, "closest_states": 3.0}
    end_gaps = [row["end_gap"] for row in scores["closest_ends"]]
    assert end_gaps[3] == 0.0 < end_gaps[2] < end_gaps[1] < end_gaps[0]
    with pytest.raises(ValueError, match="trajectory and the target"):
        rule.checkpoints(s, s, w, None, total=40, seed=4, traj=traj)


def test_the_untrained_policy_is_never_a_checkpoint_but_a_fine_tuned_start_is():
    """The first checkpoint comes after ``every`` env steps (on Panda's validation pool the
    untrained policy, which leaves the box where every demonstration starts, was kept at
    success 0); a fine-tuned run's starting policy, already trained, is a candidate."""
    from oodil.adversarial.selection import Checkpoints

    fresh = Checkpoints(None, every=100, total=300, seed=0)
    assert not fresh.due(64) and fresh.due(128)
    tuned = Checkpoints(None, every=100, total=300, seed=0)
    tuned.begin_at(5000)
    assert tuned.due(5064) and tuned.total == 5300
