"""The GAIL engine's parts: discriminator, weighted sampler, reward plumbing, alignment."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from conftest import make_table
from scipy.stats import chisquare

from oodil.adversarial.adversary import with_absorbing_ends
from oodil.adversarial.discriminator import (
    TransitionDiscriminator,
    discriminator_loss,
    gradient_penalty,
    load_discriminator,
    save_discriminator,
)
from oodil.adversarial.gail import train_gail
from oodil.adversarial.sampler import WeightedTransitionSampler
from oodil.adversarial.vec_env import ImitationVecEnv
from oodil.config.settings import GAILConfig
from oodil.data import Weights, validate_table
from oodil.envs import DrivingVectorEnv
from oodil.policy.evaluation import evaluate
from oodil.policy.imitation import aligned_transitions


def test_discriminator_separates_two_known_transition_distributions(tmp_path):
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    n, d = 2000, 3
    demo_s = rng.normal(0, 1, (n, d)).astype(np.float32)
    demo_next = demo_s + 0.1  # demonstrations move +0.1 per step
    pol_s = rng.normal(0, 1, (n, d)).astype(np.float32)
    pol_next = pol_s - 0.1  # the policy moves -0.1
    disc = TransitionDiscriminator(d, (32, 32), demo_s.mean(0), demo_s.std(0))
    opt = torch.optim.Adam(disc.parameters(), lr=3e-3)
    tensors = [torch.from_numpy(a) for a in (demo_s, demo_next, pol_s, pol_next)]
    for _ in range(300):
        loss = discriminator_loss(disc, (tensors[0], tensors[1]), (tensors[2], tensors[3]))
        opt.zero_grad()
        loss.backward()
        opt.step()
    # label 0 = demonstration, 1 = policy (the paper's convention)
    assert disc.probability_policy(demo_s, demo_next).mean() < 0.05
    assert disc.probability_policy(pol_s, pol_next).mean() > 0.95
    assert (disc.reward(demo_s, demo_next) > disc.reward(pol_s, pol_next)).mean() > 0.95
    save_discriminator(str(tmp_path / "d.pt"), disc)
    again = load_discriminator(str(tmp_path / "d.pt"))
    np.testing.assert_allclose(again.probability_policy(pol_s, pol_next),
                               disc.probability_policy(pol_s, pol_next), rtol=1e-6)


def test_weighted_sampler_follows_its_weights():
    weights = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 0.0, 10.0])
    sampler = WeightedTransitionSampler(weights, np.random.default_rng(0))
    draws = sampler.sample(200_000)
    counts = np.bincount(draws, minlength=len(weights))
    assert counts[0] == 0 and counts[5] == 0  # zero weight is never drawn
    nz = weights > 0
    expected = weights[nz] / weights.sum() * len(draws)
    assert chisquare(counts[nz], expected).pvalue > 0.001


def test_weighted_sampler_refuses_bad_weights():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="all weights are zero"):
        WeightedTransitionSampler(np.zeros(3), rng)
    with pytest.raises(ValueError, match=">= 0"):
        WeightedTransitionSampler(np.array([1.0, -1.0]), rng)


def test_weights_are_aligned_per_transition():
    _, demos = validate_table(make_table(lengths=(5, 3, 4)))
    w = Weights.for_demos(demos, np.arange(9, dtype=np.float32), np.array([0, 1, 1]))
    s, s_next, weight = aligned_transitions(demos, w)
    # trajectory i has T_i states and T_i - 1 transitions: 4 + 2 + 3
    assert len(s) == 9 and weight.tolist() == list(range(9))
    np.testing.assert_array_equal(s[4], demos.trajectory(1)[0])
    np.testing.assert_array_equal(s_next[4], demos.trajectory(1)[1])
    np.testing.assert_array_equal(s_next[3], demos.trajectory(0)[4])  # last of trajectory 0
    shuffled = Weights(w.traj_id[::-1].copy(), w.t[::-1].copy(), w.cluster, w.weight)
    with pytest.raises(ValueError, match="does not match"):
        aligned_transitions(demos, shuffled)


def test_imitation_env_never_passes_the_true_reward_and_keeps_terminal_states():
    base = DrivingVectorEnv(4, max_episode_steps=30)
    seen = []

    def reward_fn(s, s_next):
        seen.append((s.copy(), s_next.copy()))
        return np.full(len(s), 0.5)

    venv = ImitationVecEnv(base, reward_fn)
    venv.seed(0)
    obs = venv.reset()
    for _ in range(30):
        prev = obs
        obs, reward, done, infos = venv.step(np.zeros((4, 1), dtype=np.float32))
        assert (reward == 0.5).all()  # the discriminator's, not the env's -1 / ±1000
        s, s_next = seen[-1]
        np.testing.assert_array_equal(s, prev)
        for i in np.flatnonzero(done):
            np.testing.assert_array_equal(s_next[i], infos[i]["terminal_observation"])
    assert done.all() and all(info["TimeLimit.truncated"] for info in infos)
    s, s_next = venv.pop_transitions()
    assert s.shape == (120, 6) and venv.pop_transitions()[0].shape == (0, 6)


class _EndsAtStepTwo(gym.vector.VectorEnv):
    """Two envs whose episodes *terminate* (not time out) at their second step."""

    def __init__(self) -> None:
        self.num_envs = 2
        self.single_observation_space = gym.spaces.Box(-1, 1, (1,), np.float32)
        self.single_action_space = gym.spaces.Box(-1, 1, (1,), np.float32)
        self.observation_space = self.single_observation_space
        self.action_space = self.single_action_space
        self._t = 0

    def reset(self, seed=None, options=None):
        self._t = 0
        return np.zeros((2, 1), np.float32), {}

    def step(self, actions):
        self._t += 1
        ended = np.full(2, self._t % 2 == 0)
        obs = np.full((2, 1), self._t % 2, np.float32)
        info = {"final_obs": np.ones((2, 1), np.float32)} if ended.any() else {}
        return obs, np.zeros(2), ended, np.zeros(2, bool), info


@pytest.mark.parametrize("bootstrap", [False, True])
def test_a_terminated_episode_is_a_time_limit_to_ppo_only_when_bootstrapping(bootstrap):
    venv = ImitationVecEnv(_EndsAtStepTwo(), lambda s, s_next: np.ones(len(s)),
                           bootstrap_terminal=bootstrap)
    venv.reset()
    venv.step(np.zeros((2, 1), np.float32))
    _, _, done, infos = venv.step(np.zeros((2, 1), np.float32))
    assert done.all()
    assert [info["TimeLimit.truncated"] for info in infos] == [bootstrap, bootstrap]
    np.testing.assert_array_equal(infos[0]["terminal_observation"], [1.0])


def test_an_absorbing_end_terminates_and_pays_the_absorbing_states_return():
    venv = ImitationVecEnv(_EndsAtStepTwo(), lambda s, s_next: np.ones(len(s)),
                           terminal_reward_fn=lambda s_end: 10 * s_end[:, 0] + 5)
    venv.reset()
    _, reward, _, _ = venv.step(np.zeros((2, 1), np.float32))
    assert reward.tolist() == [1.0, 1.0] and venv.pop_terminal_states().shape == (0, 1)
    _, reward, done, infos = venv.step(np.zeros((2, 1), np.float32))
    assert done.all() and not any(info["TimeLimit.truncated"] for info in infos)
    assert reward.tolist() == [16.0, 16.0]  # r(s, s_T) + the absorbing return of s_T = 1
    np.testing.assert_array_equal(venv.pop_terminal_states(), [[1.0], [1.0]])
    with pytest.raises(ValueError, match="choose one"):
        ImitationVecEnv(_EndsAtStepTwo(), None, bootstrap_terminal=True,
                        terminal_reward_fn=lambda s_end: s_end[:, 0])


def test_absorbing_ends_add_two_flagged_transitions_per_terminal_state():
    s, s_next = torch.ones(3, 2), 2 * torch.ones(3, 2)
    ends = torch.tensor([[7.0, 8.0]])
    a, b, absorbed, next_absorbed = with_absorbing_ends(s, s_next, ends)
    assert a.shape == b.shape == (5, 2)
    np.testing.assert_array_equal(a[3:], [[7.0, 8.0]] * 2)  # (s_T, absorbing after s_T), and
    np.testing.assert_array_equal(b[3:], [[7.0, 8.0]] * 2)  # that absorbing state repeated
    assert absorbed.tolist() == [0, 0, 0, 0, 1] and next_absorbed.tolist() == [0, 0, 0, 1, 1]


def test_an_absorbing_discriminator_tells_the_end_from_the_state_it_repeats(tmp_path):
    torch.manual_seed(0)
    disc = TransitionDiscriminator(2, (8,), np.zeros(2), np.ones(2), absorbing=True)
    s = torch.randn(4, 2)
    one = torch.ones(4)
    ended = disc.logits(s, s, torch.zeros(4), one)  # s, then the absorbing state after s
    assert not torch.allclose(ended, disc.logits(s, s))  # not the same as staying at s
    assert not torch.allclose(ended, disc.logits(s, s + 1, torch.zeros(4), one))  # where it ended
    plain = disc.logits(s, s)  # no flags: no side is absorbing
    torch.testing.assert_close(plain, disc.logits(s, s, torch.zeros(4), torch.zeros(4)))
    save_discriminator(str(tmp_path / "d.pt"), disc)
    assert load_discriminator(str(tmp_path / "d.pt")).absorbing
    with pytest.raises(ValueError, match="absorbing"):
        TransitionDiscriminator(2, (8,), np.zeros(2), np.ones(2)).logits(s, s, one, one)


def test_gradient_penalty_is_the_squared_excess_of_the_gradient_norm_over_one():
    disc = TransitionDiscriminator(1, (), np.zeros(1), np.full(1, 2.0))  # one linear layer
    with torch.no_grad():
        disc.net[0].weight.copy_(torch.tensor([[3.0, 4.0]]))  # |grad| = 5 on standardised input
    batch = (torch.randn(6, 1), torch.randn(6, 1))
    penalty = gradient_penalty(disc, batch, (torch.randn(6, 1), torch.randn(6, 1)),
                               torch.rand(6, 1))
    assert penalty.item() == pytest.approx(16.0)
    penalty.backward()  # it trains the discriminator's weights
    assert disc.net[0].weight.grad.abs().sum() > 0


def test_gail_with_absorbing_states_needs_the_demonstrations_ends():
    cfg = GAILConfig(terminal="absorbing", n_envs=2, n_steps=8, batch_size=16,
                     disc_grad_penalty=10.0)
    demo = np.zeros((4, 6), np.float32)
    with pytest.raises(ValueError, match="which demonstrations terminated"):
        train_gail(lambda n: DrivingVectorEnv(n, max_episode_steps=10), demo, demo, None, cfg,
                   16, seed=0)
    result = train_gail(lambda n: DrivingVectorEnv(n, max_episode_steps=10), demo, demo + 0.1,
                        None, cfg, 32, seed=0, demo_terminal=np.array([0, 1, 0, 1], bool))
    assert result.discriminator.absorbing and result.env_steps == 32
    with pytest.raises(ValueError, match=r"trained with absorbing states; gail\.terminal is 'end'"):
        train_gail(lambda n: DrivingVectorEnv(n, max_episode_steps=10), demo, demo, None,
                   GAILConfig(n_envs=2, n_steps=8, batch_size=16), 16, seed=0,
                   init_discriminator=result.discriminator)


def test_gail_refuses_an_unknown_terminal_mode():
    with pytest.raises(ValueError,
                       match=r"gail\.terminal must be one of end, bootstrap, absorbing"):
        GAILConfig(terminal="absorb")


def test_evaluate_counts_each_episode_once_with_the_true_reward():
    def straight(obs):
        return np.zeros((len(obs), 1), dtype=np.float32)

    def make(n):
        return DrivingVectorEnv(n, max_episode_steps=1000)

    result = evaluate(straight, make, episodes=12, seed=3)
    assert result.returns.shape == (12,)
    # driving straight ends in a crash (-1000) or at the goal (+1000) after some -1 steps
    for ret, ok, n in zip(result.returns, result.success, result.lengths, strict=True):
        assert ret == pytest.approx((1000 if ok else -1000) - n)


def test_learning_curve_gets_the_discriminator_and_training_seconds_without_evaluations():
    import time

    cfg = GAILConfig(n_envs=4, n_steps=16, batch_size=32, disc_updates=1, disc_batch=32)
    demo = np.random.default_rng(0).normal(size=(64, 6)).astype(np.float32)
    seen = []

    def slow_evaluator(model, disc) -> dict:
        seen.append(disc)
        time.sleep(0.3)  # evaluation time must not count as training time
        return {"d": float(disc.probability_policy(demo, demo).mean())}

    result = train_gail(lambda n: DrivingVectorEnv(n, max_episode_steps=50), demo, demo + 0.1,
                        None, cfg, 256, seed=0, evaluator=slow_evaluator, eval_every=64)
    assert [row["step"] for row in result.curve] == [0, 64, 128, 192, 256]
    assert all(d is result.discriminator for d in seen)
    seconds = [row["seconds"] for row in result.curve]
    assert seconds == sorted(seconds)
    # result.seconds holds every evaluation; the last row's clock was read before its own
    assert result.seconds - seconds[-1] >= 0.3 * len(result.curve) - 0.05


@pytest.mark.parametrize("algorithm", ["ppo_gail", "dac"])
def test_the_discriminator_sees_only_the_demonstrations_the_weights_keep(monkeypatch,
                                                                          algorithm):
    """Two modes, weight 1 on one and 0 on the other: every demonstration batch the
    discriminator trains on, under either generator, comes from the kept mode (a uniform
    sampler, i.e. ``ours`` turned into ``naive_gail``, would draw about half of them from the
    other)."""
    import oodil.adversarial.adversary as adversary
    from oodil.config.settings import DACConfig, DiscriminatorConfig, SACConfig
    from oodil.imitators.dac import DAC
    from oodil.imitators.ppo_gail import PPOGAIL

    rng = np.random.default_rng(0)
    kept = rng.normal(size=(200, 6)).astype(np.float32)
    dropped = kept + 100.0  # far from anything the kept mode holds
    s = np.concatenate([kept, dropped])
    weights = np.concatenate([np.ones(200), np.zeros(200)])
    batches = []
    real_loss = adversary.discriminator_loss

    def recording_loss(disc, demo, policy):
        batches.append(demo[0].numpy().copy())
        return real_loss(disc, demo, policy)

    monkeypatch.setattr(adversary, "discriminator_loss", recording_loss)
    imitator = (PPOGAIL(GAILConfig(n_envs=4, n_steps=16, batch_size=32, disc_updates=2,
                                   disc_batch=64)) if algorithm == "ppo_gail"
                else DAC(DACConfig(SACConfig(n_envs=4, learning_starts=96, batch_size=32,
                                             policy_hidden=(16,)),
                                   DiscriminatorConfig(hidden=(16,), batch=64, updates=1,
                                                       terminal="end"))))
    imitator.train(lambda n: DrivingVectorEnv(n, max_episode_steps=50), s, s + 0.1, weights,
                   128, seed=0)
    seen = np.concatenate(batches)
    assert len(batches) >= 4 and len(seen) == len(batches) * 64
    assert (seen[:, 0] < 50).all()  # no row of the zero-weight mode
    # and the kept mode is drawn across its rows, not from one
    assert len(np.unique(seen, axis=0)) > 100


@pytest.mark.parametrize("fails", [False, True])
def test_gail_closes_the_copies_it_trained_in_also_when_training_fails(fails):
    """A robot's copies can hold gigabytes (a Panda arm ~87 MB each): a job closes them when
    it ends, not when its worker process does."""
    cfg = GAILConfig(n_envs=2, n_steps=16, batch_size=32, disc_updates=1, disc_batch=32)
    demo = np.random.default_rng(0).normal(size=(64, 6)).astype(np.float32)
    made = []

    def make(n: int) -> DrivingVectorEnv:
        made.append(DrivingVectorEnv(n, max_episode_steps=50))
        return made[-1]

    def evaluator(model, disc) -> dict:
        if fails:
            raise RuntimeError("an evaluation that fails")
        return {}

    if fails:
        with pytest.raises(RuntimeError, match="an evaluation that fails"):
            train_gail(make, demo, demo + 0.1, None, cfg, 64, seed=0, evaluator=evaluator,
                       eval_every=32)
    else:
        train_gail(make, demo, demo + 0.1, None, cfg, 64, seed=0)
    assert len(made) == 1 and made[0].closed


def test_standardising_by_weight_ignores_what_weighs_nothing():
    """A far cluster of weight 0 moves the plain statistics but not the weighted ones, which
    equal those of the rows that weigh; D's input follows whichever the setting names."""
    from oodil.adversarial.adversary import adversary_for
    from oodil.config.settings import DiscriminatorConfig
    from oodil.data.standardise import mean_and_std

    rng = np.random.default_rng(0)
    near, far = rng.normal(0, 1, (500, 3)), rng.normal(50, 10, (1500, 3))
    s = np.concatenate([near, far]).astype(np.float32)
    w = np.r_[np.ones(500), np.zeros(1500)]
    mean, std = mean_and_std(s, w)
    np.testing.assert_allclose(mean, near.mean(0), rtol=1e-5)
    np.testing.assert_allclose(std, near.std(0), rtol=1e-4)
    assert (mean_and_std(s)[0] > 30).all()
    halves = mean_and_std(s, np.r_[np.full(500, 3.0), np.ones(1500)])[0]  # 3 x 500 = 1500
    np.testing.assert_allclose(halves, (near.mean(0) + far.mean(0)) / 2, rtol=1e-4)
    with pytest.raises(ValueError, match="weighs 0"):
        mean_and_std(s, np.zeros(2000))
    cfg = DiscriminatorConfig(hidden=(8,), terminal="end")
    weighted = adversary_for(s, s, cfg, "gail.terminal", weights=w)
    plain = adversary_for(s, s, cfg, "gail.terminal")
    np.testing.assert_allclose(weighted.mean.numpy()[:3], near.mean(0), rtol=1e-4)
    np.testing.assert_allclose(weighted.std.numpy()[:3], near.std(0), rtol=1e-3)
    assert (plain.mean.numpy() > 30).all()


def _gail_standardised_by(by: str):
    return GAILConfig(standardise_by=by)


def _dac_standardised_by(by: str):
    from oodil.config.settings import DACConfig, DiscriminatorConfig

    return DACConfig(discriminator=DiscriminatorConfig(terminal="end", standardise_by=by))


@pytest.mark.parametrize("module, trainer, settings", [
    ("oodil.adversarial.gail", "train_gail", _gail_standardised_by),
    ("oodil.adversarial.dac", "train_dac", _dac_standardised_by)])
def test_trainers_standardise_by_weight_only_when_told(monkeypatch, module, trainer, settings):
    """standardise_by: weighted hands the sampling weights to D's scaling (gail.standardise_by
    for PPO-GAIL, dac.discriminator.standardise_by for DAC); all (the default) hands none;
    another value is refused."""
    import importlib

    trainers = importlib.import_module(module)
    seen = []

    def spy(*args, **kwargs):
        seen.append(args[6] if len(args) > 6 else kwargs.get("weights"))
        raise RuntimeError("stop")

    monkeypatch.setattr(trainers, "adversary_for", spy)
    s = np.zeros((4, 6), np.float32)
    w = np.array([1.0, 0.0, 2.0, 0.0])
    for by in ("all", "weighted"):
        with pytest.raises(RuntimeError, match="stop"):
            getattr(trainers, trainer)(lambda n: DrivingVectorEnv(n), s, s, w, settings(by),
                                       64, seed=0)
    assert seen[0] is None and np.array_equal(seen[1], w)
    with pytest.raises(Exception, match="standardise_by"):
        settings("cluster")
