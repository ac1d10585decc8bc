"""MuJoCo experts on a tiny budget: training, saving with the normaliser, rolling out demos."""

import numpy as np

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
    demos, returns = rollout_demos(expert, "hopper", {"gravity": 9.8}, n=2, seed=0,
                                   source="g9.8", steps=50)
    assert demos.n_trajectories == 2 and returns.shape == (2,)
    assert demos.sim_state.shape[1] == 12  # Hopper qpos (6) ‖ qvel (6)
    write_demos(tmp_path / "d.parquet", demos)
    back = read_demos(tmp_path / "d.parquet", obs_dim=11)
    np.testing.assert_array_equal(back.obs, demos.obs)
    # no demonstration is longer than its step budget (50 steps = 51 states)
    assert (back.lengths <= 51).all()
