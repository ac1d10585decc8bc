"""Minari datasets in and out: a dataset made here from a small env's episodes (nothing is
downloaded) imports to the contract, exports round-trip, and bad datasets are refused with
nothing written."""

import json

import gymnasium
import numpy as np
import pytest
from conftest import run_stage
from minari import create_dataset_from_buffers
from minari.data_collector import EpisodeBuffer

from oodil import scenarios
from oodil.cli import main
from oodil.config.compose import compose
from oodil.data import DataError, read_demos, write_demos
from oodil.data.minari_datasets import read_minari, write_minari


@pytest.fixture(autouse=True)
def local_store(tmp_path, monkeypatch):
    store = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(store))
    return store


def pendulum_episodes(n: int, steps: int = 12, seed: int = 0) -> list[EpisodeBuffer]:
    """Random-action Pendulum episodes, as a user's recorder would give them."""
    env = gymnasium.make("Pendulum-v1", max_episode_steps=steps)
    env.action_space.seed(seed)
    episodes = []
    for ep in range(n):
        obs, _ = env.reset(seed=seed + ep)
        observations, actions, rewards = [obs], [], []
        for _ in range(steps):
            a = env.action_space.sample()
            obs, r, *_ = env.step(a)
            observations.append(obs)
            actions.append(a)
            rewards.append(float(r))
        episodes.append(EpisodeBuffer(
            id=ep, observations=np.array(observations), actions=np.array(actions),
            rewards=rewards, terminations=[False] * steps,
            truncations=[False] * (steps - 1) + [True], infos={}))
    return episodes


def make_dataset(dataset_id: str, episodes: list[EpisodeBuffer], **spaces):
    with pytest.warns(UserWarning):
        return create_dataset_from_buffers(dataset_id, episodes, env="Pendulum-v1",
                                           data_format="arrow", **spaces)


def test_a_users_minari_dataset_imports_to_the_contract(tmp_path):
    episodes = pendulum_episodes(3)
    make_dataset("lab/pendulum-random-v0", episodes)
    demos = read_minari("lab/pendulum-random-v0")
    assert demos.n_trajectories == 3 and demos.obs_dim == 3
    np.testing.assert_array_equal(demos.lengths, [13, 13, 13])
    np.testing.assert_allclose(demos.trajectory(1), episodes[1].observations)
    assert set(demos.source) == {"lab/pendulum-random-v0"} and demos.transferable is None
    # actions and rewards kept for reference, NaN on each last state
    np.testing.assert_allclose(demos.action[:12], episodes[0].actions, rtol=1e-6)
    assert np.isnan(demos.action[12]).all() and np.isnan(demos.reward[12])
    np.testing.assert_allclose(demos.reward[13:25], episodes[1].rewards, rtol=1e-6)

    out = tmp_path / "demos.parquet"
    assert main(["import", "minari", "lab/pendulum-random-v0", "-o", str(out),
                 "--source", "lab_arm"]) == 0
    back = read_demos(out)
    assert set(back.source) == {"lab_arm"}
    np.testing.assert_array_equal(back.obs, demos.obs)


def test_export_then_import_round_trips_every_column(tmp_path, local_store):
    rng = np.random.default_rng(0)
    lengths = [5, 9, 4]
    offsets = np.concatenate([[0], np.cumsum(lengths)])
    n = offsets[-1]
    action = rng.normal(size=(n, 2)).astype(np.float32)
    reward = rng.normal(size=n).astype(np.float32)
    action[offsets[1:] - 1] = np.nan
    reward[offsets[1:] - 1] = np.nan
    from oodil.data import Demonstrations

    demos = Demonstrations(
        traj_id=np.array([7, 3, 11]), offsets=offsets,
        obs=rng.normal(size=(n, 4)).astype(np.float32),
        source=np.array(["a", "b", "a"], dtype=object),
        transferable=np.array([True, False, True]), action=action, reward=reward)
    path = tmp_path / "mine.parquet"
    write_demos(path, demos)
    assert main(["export", "minari", str(path), "--dataset-id", "lab/mine-v0"]) == 0
    assert (local_store / "lab" / "mine-v0" / "data").is_dir()
    back, mine = read_minari("minari:lab/mine-v0"), read_demos(path)
    for name in ("traj_id", "offsets", "obs", "source", "transferable", "action", "reward"):
        np.testing.assert_array_equal(getattr(back, name), getattr(mine, name), err_msg=name)
    assert sorted(back.traj_id) == [3, 7, 11]
    # by folder too, and an existing id is refused rather than overwritten
    assert read_minari(str(local_store / "lab" / "mine-v0")).n_trajectories == 3
    with pytest.raises(ValueError, match="exists already"):
        write_minari(demos, "lab/mine-v0")
    assert main(["export", "minari", str(path), "--dataset-id", "not-an-id"]) == 2


@pytest.mark.slow
def test_an_imported_minari_dataset_runs_through_the_demos_stage(tmp_path):
    make_dataset("lab/pendulum-random-v0", pendulum_episodes(4))
    params = compose(["scenario=pendulum", "demos.path=minari:lab/pendulum-random-v0",
                      "cluster.sub_length=5"])
    for source in params["source_names"]:  # the file is the pool: no expert is trained
        run = run_stage(tmp_path, "experts", params, source)
        assert run.returncode == 0, run.stderr
        assert "none trained" in run.stdout
        assert not (tmp_path / "data/models/experts" / source / "model.zip").exists()
    run = run_stage(tmp_path, "demos", params)
    assert run.returncode == 0, run.stderr
    info = json.loads((tmp_path / "data/demos/sources.json").read_text())
    assert info["trajectories"] == 4 and info["imported_from"] == params["demos"]["path"]
    assert len(info["sha256"]) == 64
    assert read_demos(tmp_path / "data/demos/demos.parquet").n_trajectories == 4
    # the target's observation size is checked: a Hopper pool is not a Pendulum pool
    hopper = compose(["scenario=hopper", "demos.path=minari:lab/pendulum-random-v0"])
    with pytest.raises(DataError, match="obs"):
        scenarios.make_demos(hopper, experts_dir=tmp_path / "no-experts")


def test_datasets_that_do_not_fit_are_refused_and_nothing_is_written(tmp_path):
    out = tmp_path / "demos.parquet"
    make_dataset("lab/empty-v0", [])
    assert main(["import", "minari", "lab/empty-v0", "-o", str(out)]) == 2
    with pytest.raises(ValueError, match="has no episodes"):
        read_minari("lab/empty-v0")

    env = gymnasium.make("FrozenLake-v1")  # Discrete observations: not a flat Box
    with pytest.warns(UserWarning):
        create_dataset_from_buffers(
            "lab/lake-v0", [EpisodeBuffer(id=0, observations=np.array([0, 1]),
                                          actions=np.array([2]), rewards=[0.0],
                                          terminations=[False], truncations=[True], infos={})],
            env=env, data_format="arrow")
    with pytest.raises(ValueError, match="flat Box observations"):
        read_minari("lab/lake-v0")
    assert main(["import", "minari", "lab/lake-v0", "-o", str(out)]) == 2
    assert main(["import", "minari", "lab/missing-v0", "-o", str(out)]) == 2
    assert not out.exists()


def test_steps_are_counted_as_read_whatever_the_metadata_says(local_store, monkeypatch):
    make_dataset("lab/many-v0", pendulum_episodes(3))
    metadata = local_store / "lab" / "many-v0" / "data" / "metadata.json"
    stated = json.loads(metadata.read_text())
    stated["total_steps"] = 1  # 39 states in fact
    metadata.write_text(json.dumps(stated))
    monkeypatch.setenv("OODIL_LIMIT_ROWS", "30")
    with pytest.raises(ValueError, match=r"number of states \(counted as read\) is 39"):
        read_minari("lab/many-v0")
    monkeypatch.setenv("OODIL_LIMIT_ROWS", "39")
    assert read_minari("lab/many-v0").n_trajectories == 3
