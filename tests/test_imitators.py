"""The imitator seam and the off-policy imitator (DAC): rewards relabelled from the current
discriminator, true terminations neither bootstrapped nor paid as survival, policies that
load back as what made them, and a toy algorithm that runs transfer -> imitate -> evaluate."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from gymnasium import spaces
from stable_baselines3 import SAC

from oodil.adversarial.adversary import AdversarialReward
from oodil.adversarial.dac import RelabelledReplayBuffer, relabelling
from oodil.adversarial.discriminator import TransitionDiscriminator
from oodil.config.settings import DACConfig, DiscriminatorConfig, ParamsError, SACConfig
from oodil.envs import DrivingVectorEnv
from oodil.imitators import IMITATORS, check_algorithm, load_policy, register
from oodil.imitators.dac import DAC

OBS = spaces.Box(-10, 10, (3,), np.float32)
ACT = spaces.Box(-1, 1, (1,), np.float32)
TINY_DAC = DACConfig(SACConfig(n_envs=2, learning_starts=32, batch_size=32, policy_hidden=(16,),
                               buffer_size=10_000),
                     DiscriminatorConfig(hidden=(16,), batch=32, terminal="absorbing"))


def _disc(absorbing: bool = True) -> TransitionDiscriminator:
    torch.manual_seed(0)
    return TransitionDiscriminator(3, (8,), np.zeros(3), np.ones(3), absorbing=absorbing)


def _buffer(relabel=None) -> RelabelledReplayBuffer:
    """One env, three transitions, every stored reward 999: a plain step, a step that ends
    the episode by termination, and one that ends it at the time limit."""
    buf = RelabelledReplayBuffer(16, OBS, ACT, device="cpu", n_envs=1,
                                 handle_timeout_termination=True)
    buf.relabel = relabel
    rng = np.random.default_rng(0)
    for done, timed_out in ((False, False), (True, False), (True, True)):
        buf.add(rng.normal(size=(1, 3)), rng.normal(size=(1, 3)), np.zeros((1, 1)),
                np.full(1, 999.0), np.array([done]), [{"TimeLimit.truncated": timed_out}])
    return buf


def test_a_replay_batch_is_rewarded_by_the_discriminator_as_it_is_when_drawn():
    disc = _disc(absorbing=False)
    reward = AdversarialReward(disc, DiscriminatorConfig(terminal="end"), gamma=0.99)
    buf = _buffer(relabelling(reward, absorbing=False))
    idx = np.array([0, 1, 2, 1])
    first = buf._get_samples(idx)
    expected = reward.transition(first.observations.numpy(), first.next_observations.numpy())
    np.testing.assert_allclose(first.rewards.numpy()[:, 0], expected, rtol=1e-6)
    assert (first.rewards.numpy() != 999).all()  # the stored reward is never handed out
    with torch.no_grad():  # the discriminator learns: the same transitions pay anew
        for p in disc.parameters():
            p.add_(0.5)
    again = buf._get_samples(idx)
    np.testing.assert_array_equal(again.observations.numpy(), first.observations.numpy())
    assert not np.allclose(again.rewards.numpy(), first.rewards.numpy())
    np.testing.assert_allclose(again.rewards.numpy()[:, 0], reward.transition(
        again.observations.numpy(), again.next_observations.numpy()), rtol=1e-6)


def test_a_buffer_without_a_relabel_function_refuses_to_hand_out_stored_rewards():
    with pytest.raises(RuntimeError, match="stored rewards"):
        _buffer()._get_samples(np.array([0]))


def test_a_true_termination_is_not_bootstrapped_and_pays_the_absorbing_states_return():
    disc = _disc()
    reward = AdversarialReward(disc, DiscriminatorConfig(terminal="absorbing", reward="logit"),
                               gamma=0.9)
    buf = _buffer(relabelling(reward, absorbing=True))
    batch = buf._get_samples(np.array([0, 1, 2]))
    s, s_next = batch.observations.numpy(), batch.next_observations.numpy()
    plain = reward.transition(s, s_next)
    # SAC bootstraps where done is 0: the plain step and the time limit, not the termination
    np.testing.assert_array_equal(batch.dones.numpy()[:, 0], [0, 1, 0])
    r = batch.rewards.numpy()[:, 0]
    absorbing = reward.terminal(s_next[1:2])[0]
    assert absorbing != 0
    assert r[1] == pytest.approx(plain[1] + absorbing, rel=1e-5)
    # neither the plain step nor the time limit is paid an ending (nor a survival bonus)
    np.testing.assert_allclose(r[[0, 2]], plain[[0, 2]], rtol=1e-6)
    # the absorbing return is what the discriminator says of ending there
    ones, zero = np.ones(1, np.float32), np.zeros(1, np.float32)
    end = s_next[1:2]
    into = disc.reward(end, end, "logit", zero, ones)[0]
    stay = disc.reward(end, end, "logit", ones, ones)[0]
    assert absorbing == pytest.approx(0.9 * (into + 0.9 / 0.1 * stay), rel=1e-5)
    # the discriminator's own draws from the buffer know the same ends
    _, _, terminated = buf.transitions(np.array([0, 1, 2]), np.zeros(3, int))
    np.testing.assert_array_equal(terminated, [False, True, False])


def test_without_absorbing_states_a_termination_adds_nothing():
    reward = AdversarialReward(_disc(False), DiscriminatorConfig(terminal="end"), gamma=0.99)
    relabel = relabelling(reward, absorbing=False)
    s = np.random.default_rng(1).normal(size=(4, 3)).astype(np.float32)
    terminated = np.array([True, False, True, False])
    np.testing.assert_allclose(relabel(s, s + 1, terminated), reward.transition(s, s + 1))


def _train_tiny_dac(seed: int = 0, **options):
    demo = np.random.default_rng(0).normal(size=(64, 6)).astype(np.float32)
    terminal = np.zeros(64, bool)
    terminal[31] = terminal[63] = True
    return DAC(TINY_DAC).train(lambda n: DrivingVectorEnv(n, max_episode_steps=20), demo,
                               demo + 0.1, None, 96, seed, demo_terminal=terminal, **options)


def test_dac_trains_sac_on_a_relabelled_buffer_and_reruns_byte_identically(tmp_path):
    from oodil.adversarial.adversary import save_adversarial

    seen = {}

    def spy(model, disc):
        seen["buffer"] = type(model.replay_buffer)
        seen["relabel"] = model.replay_buffer.relabel
        return {}

    first = _train_tiny_dac(evaluator=spy, eval_every=48)
    assert seen["buffer"] is RelabelledReplayBuffer and seen["relabel"] is not None
    assert isinstance(first.model, SAC) and first.env_steps == 96
    assert first.model.replay_buffer is None  # the policy keeps no transitions
    second = _train_tiny_dac()
    for a, b in zip(first.model.policy.state_dict().values(),
                    second.model.policy.state_dict().values(), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    policy = tmp_path / "policy.zip"
    save_adversarial(first, policy, tmp_path / "d.pt", tmp_path / "policy.json",
                     {"algorithm": "dac"})
    again = load_policy(policy)
    assert isinstance(again, SAC)
    obs = np.random.default_rng(2).normal(size=(5, 6)).astype(np.float32)
    np.testing.assert_array_equal(again.predict(obs, deterministic=True)[0],
                                  first.model.predict(obs, deterministic=True)[0])
    assert json.loads((tmp_path / "policy.json").read_text())["algorithm"] == "dac"


def test_dac_fine_tunes_a_saved_policy_and_ppo_gail_refuses_it(tmp_path):
    from oodil.adversarial.adversary import save_adversarial
    from oodil.config.settings import GAILConfig
    from oodil.imitators.ppo_gail import PPOGAIL
    from oodil.policy.imitation import initial_policy

    first = _train_tiny_dac()
    save_adversarial(first, tmp_path / "p.zip", tmp_path / "d.pt", tmp_path / "p.json", {})
    init = initial_policy(str(tmp_path / "p.zip"), DAC(TINY_DAC))
    more = _train_tiny_dac(init_policy=init, init_discriminator=first.discriminator)
    assert more.env_steps == 2 * 96
    with pytest.raises(ValueError, match="SAC policy; ppo_gail fine-tunes PPO policies only"):
        initial_policy(str(tmp_path / "p.zip"), PPOGAIL(GAILConfig()))


def test_the_dac_settings_are_checked_by_their_dotted_names():
    with pytest.raises(ParamsError, match=r"dac\.generator\.n_env"):
        DACConfig.from_params({"generator": {"n_env": 4}})
    with pytest.raises(ParamsError, match=r"unknown dac settings: dac\.sac"):
        DACConfig.from_params({"sac": {}})
    with pytest.raises(ValueError, match=r"dac\.discriminator\.terminal must be one of"):
        DACConfig.from_params({"discriminator": {"terminal": "absorb"}})
    with pytest.raises(ValueError, match=r"imitate\.algorithm must be one of dac, ppo_gail"):
        check_algorithm("sac", "imitate.algorithm")
    from conftest import tiny_params

    from oodil.weighting.registry import check_params

    with pytest.raises(ValueError, match=r"transfer\.algorithm must be one of .*got 'trpo'"):
        check_params(tiny_params(**{"transfer.algorithm": "trpo"}))
    with pytest.raises(ValueError, match=r"transfer\.steps \(2000\) must exceed "
                                         r"dac\.generator\.learning_starts \(10000\)"):
        check_params(tiny_params(**{"transfer.algorithm": "dac", "transfer.steps": 2000}))
    with pytest.raises(ValueError, match="ent_coef"):
        from oodil.adversarial.dac import entropy_coefficient
        entropy_coefficient("learned")


def test_a_registered_toy_imitator_runs_transfer_imitate_and_evaluate(tmp_path):
    """A new algorithm is one module: registered, it trains the per-cluster runs (whose
    discriminators give the weights), the final policy, and its policy is evaluated."""
    from toy_imitator import ALGORITHM, Still

    from oodil.policy.evaluation import evaluate_policy
    from oodil.policy.imitation import ImitateJob, run_imitate_job
    from oodil.weighting.transfer import TransferJob, run_transfer_job

    if "still" not in IMITATORS:
        register(ALGORITHM)
    with pytest.raises(ValueError, match="named 'still' is registered already"):
        register(ALGORITHM)
    env = SimpleNamespace(make=lambda n: DrivingVectorEnv(n, max_episode_steps=30),
                          max_episode_steps=30)
    s = np.random.default_rng(0).normal(size=(60, 6)).astype(np.float32)
    transfer = run_transfer_job(TransferJob("ours", 0, s, s + 0.1, env, Still(), 40, 0,
                                            str(tmp_path / "cluster_0")))
    assert transfer.logits.shape == (60,) and np.isfinite(transfer.logits).all()
    assert json.loads((tmp_path / "cluster_0" / "job.json").read_text())["algorithm"] == "still"
    job = ImitateJob(method="ours", seed=0, s=s, s_next=s + 0.1, weights=transfer.weights,
                     env=env, imitator=Still(), steps=40, eval_every=0, eval_episodes=1,
                     eval_seed=0, out_path=str(tmp_path / "ours_0.zip"))
    run_imitate_job(job)
    assert json.loads((tmp_path / "ours_0.json").read_text())["algorithm"] == "still"
    result = evaluate_policy(tmp_path / "ours_0.zip", env.make, 3, 7)
    assert result.returns.shape == (3,)


def test_dac_keeps_the_checkpoint_the_label_free_rule_chooses():
    from oodil.adversarial.selection import Checkpoints

    demo = np.random.default_rng(0).normal(size=(64, 6)).astype(np.float32)
    cp = Checkpoints.from_holdout(demo, demo + 0.1, np.ones(64), every=32, total=96, seed=0)
    result = _train_tiny_dac(checkpoints=cp)
    assert cp.steps[0] >= TINY_DAC.generator.learning_starts and cp.steps[-1] == 96
    assert result.selection["rule"] == "least_distinguishable"
    kept = cp.steps.index(result.selection["kept_step"])
    for name, value in result.model.policy.state_dict().items():
        torch.testing.assert_close(value, cp.states[kept][name], rtol=0, atol=0)
    # each checkpoint is judged on transitions collected before it, no more than there are
    assert all(0 < len(sample) <= step for sample, step in zip(cp.samples, cp.steps,
                                                               strict=True))


def test_ppo_gails_discriminator_settings_are_its_disc_fields():
    from oodil.config.settings import GAILConfig

    cfg = GAILConfig(disc_hidden=(7,), disc_lr=0.5, disc_updates=3, disc_batch=9,
                     disc_grad_penalty=2.0, reward="logit", reward_clip=4.0,
                     terminal="bootstrap")
    assert cfg.discriminator == DiscriminatorConfig(
        hidden=(7,), lr=0.5, updates=3, batch=9, grad_penalty=2.0, reward="logit",
        reward_clip=4.0, terminal="bootstrap")
    with pytest.raises(ValueError, match=r"gail\.reward must be one of positive, logit"):
        GAILConfig(reward="log")
