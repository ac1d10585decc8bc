"""MuJoCo experts on a tiny budget: training, saving with the normaliser, rolling out demos."""

from types import SimpleNamespace

import numpy as np
import pytest
from conftest import FailsOnItsThirdCall
from rollout_reference import one_episode_after_another

from oodil.config.settings import ExpertConfig
from oodil.data import read_demos, write_demos
from oodil.scenarios.experts import Expert, rollout_demos, save_expert, train_expert

TINY = ExpertConfig(steps=512, n_envs=2, n_steps=128, batch_size=64, n_critic_updates=1,
                    policy_hidden=(16, 16))


def test_expert_trains_saves_and_rolls_out_valid_demos(tmp_path, monkeypatch):
    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path / "sb3_log"))  # SB3's default log folder
    model, norm = train_expert("hopper", {"gravity": 9.8}, TINY, seed=0)
    assert not (tmp_path / "sb3_log").exists()  # no SB3 folder left behind per learn()
    save_expert(tmp_path / "e", model, norm)
    expert = Expert(tmp_path / "e")
    obs = np.zeros((1, 11))
    np.testing.assert_array_equal(expert.act(obs), Expert(tmp_path / "e").act(obs))
    demos, returns, _ = rollout_demos(expert, "hopper", {"gravity": 9.8}, n=2, seed=0,
                                      source="g9.8", steps=50)
    assert demos.n_trajectories == 2 and returns.shape == (2,)
    assert demos.sim_state.shape[1] == 12  # Hopper qpos (6) ‖ qvel (6)
    write_demos(tmp_path / "d.parquet", demos)
    back = read_demos(tmp_path / "d.parquet", obs_dim=11)
    np.testing.assert_array_equal(back.obs, demos.obs)
    # no demonstration is longer than its step budget (50 steps = 51 states)
    assert (back.lengths <= 51).all()


@pytest.fixture(scope="module")
def tiny_expert(tmp_path_factory) -> Expert:
    model, norm = train_expert("hopper", {"gravity": 9.8}, TINY, seed=1)
    path = tmp_path_factory.mktemp("expert")
    save_expert(path, model, norm)
    return Expert(path)


@pytest.mark.parametrize("include_x", [False, True])
def test_episodes_side_by_side_are_those_of_one_episode_after_another(tiny_expert, include_x):
    """Whatever the number of envs stepped together, every array is the per-episode rule's,
    bit for bit (lanes reused after early ends included)."""
    want, returns = one_episode_after_another(tiny_expert, "hopper", {"gravity": 9.8}, n=5,
                                              seed=40, steps=60, include_x=include_x)
    obs, state, action, reward, offsets = (want[k] for k in ("obs", "sim_state", "action",
                                                             "reward", "offsets"))
    assert (np.diff(offsets) < 61).any()  # an episode ends before the step budget
    for n_envs in (1, 2, 8):
        demos, ret, again = rollout_demos(tiny_expert, "hopper", {"gravity": 9.8}, n=5,
                                          seed=40, source="g", steps=60, include_x=include_x,
                                          first_traj_id=3, n_envs=n_envs)
        assert again == 0
        np.testing.assert_array_equal(demos.traj_id, np.arange(3, 8))
        np.testing.assert_array_equal(demos.offsets, offsets)
        for got, want in ((demos.obs, obs), (demos.sim_state, state),
                          (demos.action, action), (demos.reward, reward), (ret, returns)):
            assert got.dtype == want.dtype and got.tobytes() == want.tobytes()


def test_episodes_shorter_than_the_minimum_are_rolled_again_with_the_next_seeds(tiny_expert):
    """Kept: the first n episodes in seed order of at least ``min_length`` states, whatever
    the number of envs stepped together; the shorter ones before them are counted, and an
    expert that falls more often than not is refused."""
    n = 3
    every, returns = one_episode_after_another(tiny_expert, "hopper", {"gravity": 9.8}, n=16,
                                               seed=40, steps=60)
    lengths = np.diff(every["offsets"])
    for min_length in np.unique(lengths)[1:]:  # one that drops some of the first episodes
        kept = np.flatnonzero(lengths >= min_length)[:n]
        if len(kept) == n and 0 < kept[-1] + 1 - n <= n:
            break
    else:
        pytest.fail(f"no minimum length suits episode lengths {lengths}")
    rows = np.concatenate([np.arange(every["offsets"][k], every["offsets"][k + 1]) for k in kept])
    for n_envs in (1, 2, 8):
        demos, ret, again = rollout_demos(tiny_expert, "hopper", {"gravity": 9.8}, n=n, seed=40,
                                          source="g", steps=60, n_envs=n_envs,
                                          min_length=int(min_length))
        assert again == kept[-1] + 1 - n
        np.testing.assert_array_equal(demos.lengths, lengths[kept])
        assert demos.obs.tobytes() == every["obs"][rows].tobytes()
        assert ret.tobytes() == returns[kept].tobytes()
    with pytest.raises(RuntimeError, match="falls more often than not"):
        rollout_demos(tiny_expert, "hopper", {"gravity": 9.8}, n=2, seed=40, source="g",
                      steps=60, min_length=int(lengths.max()) + 1)


def test_an_action_does_not_depend_on_the_other_rows(tiny_expert):
    rows = np.random.default_rng(0).normal(size=(16, 11))
    alone = np.stack([tiny_expert.model.predict(
        np.clip((r - tiny_expert.obs_rms.mean) / np.sqrt(tiny_expert.obs_rms.var
                                                          + tiny_expert.eps),
                -tiny_expert.clip, tiny_expert.clip)[None], deterministic=True)[0][0]
        for r in rows])
    assert tiny_expert.act(rows).tobytes() == alone.tobytes()


def test_the_experts_stage_output_serves_as_a_saved_experts_folder(tmp_path):
    """train_demonstrator's expert.json passes the sweep's check; other dynamics fail it."""
    from oodil import scenarios
    from oodil.config.compose import compose
    from oodil.data import write_json
    from oodil.scenarios.saved_experts import ExpertsFolderError, check_experts

    tiny = TINY_HOPPER
    params = compose(tiny)
    scenario = scenarios.build(params)
    cfg = ExpertConfig.from_params(params["experts"])
    for name in params["source_names"]:
        (tmp_path / name).mkdir()
        write_json(tmp_path / name / "expert.json",
                   scenario.train_demonstrator(name, cfg, 0, tmp_path / name))
    check_experts(tmp_path, scenario, cfg)
    other = scenarios.build(compose([*tiny, "hopper.sources.gravity_2.gravity=3.0"]))
    with pytest.raises(ExpertsFolderError, match=r"gravity_2: gravity 2.0 \(the settings: 3.0\)"):
        check_experts(tmp_path, other, cfg)


TINY_HOPPER = ["scenario=hopper", "experts.steps=256", "experts.n_steps=128",
               "experts.batch_size=64", "experts.n_critic_updates=1", "experts.eval_episodes=1",
               "experts.policy_hidden=[8,8]", "hopper.max_episode_steps=20"]


def test_a_sources_expert_block_trains_its_expert_under_its_own_seed_and_settings(tmp_path):
    """``expert: {seed, <experts setting>}`` replaces the run's for that source alone, in what
    is trained and in expert.json; the other sources keep the run's."""
    from oodil import scenarios
    from oodil.config.compose import compose

    params = compose([*TINY_HOPPER, "+hopper.sources.gravity_2.expert={seed: 3, "
                                    "policy_hidden: [4, 4], target_kl: 0.05}"])
    scenario = scenarios.build(params)
    cfg = ExpertConfig.from_params(params["experts"])
    info = scenario.train_demonstrator("gravity_2", cfg, 0, tmp_path)
    assert info["seed"] == 3
    assert info["trpo"] == {**cfg.recipe(), "policy_hidden": (4, 4), "target_kl": 0.05}
    assert Expert(tmp_path).model.policy.net_arch == [4, 4]
    assert scenario.demonstrator_record("gravity_1", cfg, 0)["trpo"] == cfg.recipe()
    assert scenario.demonstrator_record("gravity_1", cfg, 0)["seed"] == 0


@pytest.mark.parametrize("override, message", [
    ("+hopper.sources.gravity_2.expert_seed=1",
     "unknown hopper.sources.gravity_2 settings: hopper.sources.gravity_2.expert_seed"),
    ("+hopper.sources.gravity_2.expert={eval_episodes: 3}",
     "unknown hopper.sources.gravity_2.expert settings: "
     "hopper.sources.gravity_2.expert.eval_episodes"),
    ("+hopper.sources.gravity_2.expert={target_kl: big}",
     "hopper.sources.gravity_2.expert.target_kl must be float"),
    ("+hopper.sources.gravity_2.expert={seed: -1}",
     "hopper.sources.gravity_2.expert.seed must be a whole number"),
    ("+hopper.sources.gravity_2.expert={max_pitch: 1.0}",  # the robot's, not its expert's
     "unknown hopper.sources.gravity_2.expert settings: "
     "hopper.sources.gravity_2.expert.max_pitch"),
    ("+hopper.sources.gravity_2.max_pitch=-1",
     "hopper.sources.gravity_2: max_pitch must be an angle > 0"),
])
def test_a_sources_expert_block_is_checked_by_its_dotted_name(override, message):
    from oodil import scenarios
    from oodil.config.compose import compose

    with pytest.raises(ValueError, match=message):
        scenarios.build(compose([*TINY_HOPPER, override]))


def test_a_sources_max_pitch_is_part_of_its_dynamics_but_not_of_its_distance():
    """``max_pitch`` travels with the source's dynamics (its envs, its description) and leaves
    the distance rule's labels as they were."""
    from oodil import scenarios
    from oodil.config.compose import compose

    plain = scenarios.build(compose(TINY_HOPPER))
    tipping = scenarios.build(compose([*TINY_HOPPER, "+hopper.sources.gravity_15.max_pitch=1.0"]))
    assert tipping.source("gravity_15").dynamics == {"gravity": 15.0, "max_pitch": 1.0}
    assert tipping.describe()["sources"]["gravity_15"]["max_pitch"] == 1.0
    assert [s.transferable for s in tipping.sources] == [s.transferable for s in plain.sources]


@pytest.mark.parametrize("pitch, ends", [(0.5, False), (1.7, True), (-1.7, True)])
def test_a_robot_with_max_pitch_has_fallen_once_it_tips_past_it(pitch, ends):
    """A source's ``max_pitch`` ends its episodes once |torso pitch| exceeds it, in the
    gymnasium env (training) and the vector env (evaluation, demos) alike; without it they
    never end so."""
    from oodil.envs.mujoco_dynamics import make_mujoco_env
    from oodil.envs.mujoco_vector import MujocoVectorEnv

    def first_step_ends(dynamics: dict) -> tuple[bool, bool]:
        state = make_mujoco_env("halfcheetah", dynamics).reset(seed=0)[1]["sim_state"].copy()
        state[2] = pitch  # rooty
        env = make_mujoco_env("halfcheetah", dynamics)
        env.reset(seed=0, options={"state": state})
        vec = MujocoVectorEnv(1, "halfcheetah", dynamics)
        vec.reset_envs(np.array([0]), np.array([0]))
        vec.reset_to(np.array([0]), state[None])
        return bool(env.step(np.zeros(6))[2]), bool(vec.advance(np.array([0]),
                                                                 np.zeros((1, 6)))[2][0])

    assert first_step_ends({"leg_force": [1.0, 3.0], "max_pitch": 1.57}) == (ends, ends)
    assert first_step_ends({"leg_force": [1.0, 3.0]}) == (False, False)


def test_an_expert_trains_and_demonstrates_in_episodes_that_end_at_its_max_pitch(tmp_path):
    """With ``max_pitch`` near 0 every HalfCheetah training episode and demonstration ends
    within a few steps; without it none ends within TINY's 512 steps (HalfCheetah never
    terminates)."""
    tipping = {"leg_force": [1.0, 0.9], "max_pitch": 1e-6}
    tipped, norm = train_expert("halfcheetah", tipping, TINY, seed=0)
    lengths = [info["l"] for info in tipped.ep_info_buffer]
    assert len(lengths) > 50 and max(lengths) < 10
    plain, _ = train_expert("halfcheetah", {"leg_force": [1.0, 0.9]}, TINY, seed=0)
    assert len(plain.ep_info_buffer) == 0
    save_expert(tmp_path, tipped, norm)
    demos, _, _ = rollout_demos(Expert(tmp_path), "halfcheetah", tipping, n=3, seed=0,
                                source="s", steps=50)
    assert (demos.lengths - 1).max() < 10


def test_an_expert_is_the_same_whatever_the_callers_thread_count():
    """Experts train in one torch thread, so the machine's core count cannot change them (two
    threads train another expert from the same seed)."""
    import hashlib

    import torch

    def digest() -> str:
        model, _ = train_expert("halfcheetah", {"leg_force": [1.0, 0.9]}, TINY, seed=0)
        return hashlib.sha256(b"".join(p.detach().numpy().tobytes()
                                       for p in model.policy.parameters())).hexdigest()

    previous = torch.get_num_threads()
    try:
        torch.set_num_threads(2)
        with_two = digest()
        assert torch.get_num_threads() == 2  # the caller's count comes back
        torch.set_num_threads(1)
        assert digest() == with_two
    finally:
        torch.set_num_threads(previous)


def test_the_rollouts_close_their_envs_also_when_the_expert_fails(tiny_expert, monkeypatch):
    """A failed rollout leaves no simulator copies open until its process ends."""
    from oodil.scenarios import experts

    made = []

    class Recorded(experts.MujocoVectorEnv):
        closed = False

        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            made.append(self)

        def close(self, **kwargs):
            super().close(**kwargs)
            self.closed = True

    fails = SimpleNamespace(act=FailsOnItsThirdCall(tiny_expert.act))
    monkeypatch.setattr(experts, "MujocoVectorEnv", Recorded)
    with pytest.raises(RuntimeError, match="a policy that fails"):
        rollout_demos(fails, "hopper", {"gravity": 9.8}, n=2, seed=0, source="g", steps=20)
    assert len(made) == 1 and made[0].closed


def test_keep_best_judges_checkpoints_without_touching_the_training(tmp_path):
    """Every crossing of ``every`` steps is judged; the best (share of full-length episodes,
    then return) is kept; the final policy is the one trained without the callback."""
    from oodil.scenarios.experts import KeepBest

    scores = iter([(0.5, 10.0), (1.0, 5.0), (1.0, 3.0), (0.9, 100.0)])
    judged = []

    def judge(folder):
        judged.append(Expert(folder).model.policy.state_dict()["action_net.weight"].clone())
        return next(scores)

    keep = KeepBest(128, tmp_path / "checkpoints", judge)
    cfg = ExpertConfig(**{**TINY.__dict__, "n_steps": 32})  # a rollout of 64 steps
    model, _ = train_expert("hopper", {"gravity": 9.8}, cfg, seed=0, callback=keep)
    plain, _ = train_expert("hopper", {"gravity": 9.8}, cfg, seed=0)
    for key, value in plain.policy.state_dict().items():
        assert (model.policy.state_dict()[key] == value).all(), key
    assert [row["step"] for row in keep.table] == [128, 256, 384, 512]
    assert keep.kept_step == 256 and keep.best == (1.0, 5.0)
    kept = Expert(tmp_path / "checkpoints" / "best").model.policy.state_dict()
    assert (kept["action_net.weight"] == judged[1]).all()
    assert not (judged[1] == judged[3]).all()  # the checkpoints are other policies


def test_an_expert_kept_by_its_best_checkpoint_says_so_and_is_evaluated_afresh(tmp_path,
                                                                             monkeypatch):
    from oodil import scenarios
    from oodil.config.compose import compose
    from oodil.scenarios import experts

    params = compose([*TINY_HOPPER, "experts.steps=1024", "experts.keep_best_every=256",
                      "experts.eval_episodes=2", "experts.keep_best_episodes=3"])
    scenario = scenarios.build(params)
    cfg = ExpertConfig.from_params(params["experts"])
    played = []

    def counted(expert, scenario, dynamics, n, seed, *args, **kwargs):
        played.append((n, seed))
        return rollout_demos(expert, scenario, dynamics, n, seed, *args, **kwargs)

    monkeypatch.setattr(experts, "rollout_demos", counted)
    info = scenario.train_demonstrator("gravity_2", cfg, 0, tmp_path)
    assert info["trpo"]["keep_best_every"] == 256 and info["trpo"]["keep_best_episodes"] == 3
    judging, evaluation = played[:-1], played[-1]
    assert {n for n, _ in judging} == {3} and len(judging) == len(info["kept"]["checkpoints"])
    assert evaluation[0] == 2 == info["evaluation"]["episodes"]
    assert evaluation[1] not in {seed for _, seed in judging}  # other seeds than the judging
    steps = [row["step"] for row in info["kept"]["checkpoints"]]
    assert steps[:-1] == list(range(256, cfg.steps + 1, 256)) and info["kept"]["step"] in steps
    assert sorted(p.name for p in tmp_path.iterdir()) == ["policy.zip", "vecnormalize.pkl"]
    assert not {"keep_best_every", "keep_best_episodes"} & set(ExpertConfig().recipe())
