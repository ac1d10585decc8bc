"""The feasibility baselines: inverse dynamics, reset-to-state replay and scoring, and every
method's weights through the transfer stage on a tiny Driving configuration."""

import json
from dataclasses import dataclass, field, replace

import numpy as np
import pytest
from conftest import FailsOnItsThirdCall, run_stage, tiny_params

from oodil.config.settings import BaselineConfig, GAILConfig
from oodil.data import read_demos, read_weights
from oodil.data.assignments import read_assignments
from oodil.data.demos import Demonstrations
from oodil.envs import DrivingVectorEnv
from oodil.envs.driving_world import DrivingDynamics
from oodil.policy.evaluation import evaluate
from oodil.scenarios.driving import DrivingTarget
from oodil.weighting.methods.fmdp import FmdpJob, run_fmdp_job
from oodil.weighting.methods.inverse_dynamics import (
    calibrated_weights,
    collect_rollouts,
    fit_inverse_dynamics,
    inverse_dynamics_weights,
)
from oodil.weighting.registry import WEIGHT_METHODS as METHODS
from oodil.weighting.tracking import state_scale, tracking_distances

TARGET = DrivingTarget(DrivingDynamics((0.4, 0.25), 1.0), 700)


def test_inverse_dynamics_recovers_the_actions_of_a_linear_system():
    rng = np.random.default_rng(0)
    a_mat = np.array([[1.0, 0.1, 0.0], [0.0, 0.9, 0.2], [0.1, 0.0, 1.0]])
    b_mat = np.array([[0.5, 0.0], [0.0, 1.0], [0.3, -0.4]])
    s = rng.normal(size=(4000, 3))
    a = rng.uniform(-1, 1, size=(4000, 2))
    s_next = s @ a_mat.T + a @ b_mat.T
    cfg = BaselineConfig(id_hidden=(64,), id_epochs=60, id_batch_size=128)
    g = fit_inverse_dynamics(s, a, s_next, -np.ones(2), np.ones(2), cfg, seed=0)
    test_s = rng.normal(size=(500, 3))
    test_a = rng.uniform(-0.9, 0.9, size=(500, 2))
    test_next = test_s @ a_mat.T + test_a @ b_mat.T
    pred = g.act(np.concatenate([test_s, test_next - test_s], axis=1))
    assert np.abs(pred - test_a).mean() < 0.05


def _demos(paths: list[tuple[np.ndarray, np.ndarray]]) -> Demonstrations:
    lengths = np.array([len(o) for o, _ in paths])
    return Demonstrations(
        traj_id=np.arange(len(paths), dtype=np.int64),
        offsets=np.concatenate([[0], np.cumsum(lengths)]),
        obs=np.concatenate([o for o, _ in paths]).astype(np.float32),
        source=np.array([f"s{i}" for i in range(len(paths))]),
        sim_state=np.concatenate([x for _, x in paths]).astype(np.float64))


def _drive(speed: float, steering: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A car's path under a fixed steering sequence: its observations and sim_states."""
    env = DrivingVectorEnv(1, speed=speed)
    obs, _ = env.reset(seed=seed)
    observations, states = [obs[0]], [env.sim_states()[0]]
    for a in steering:
        obs, _, ended, cut, _ = env.step(np.array([[a]], dtype=np.float32))
        assert not (ended | cut).any()
        observations.append(obs[0])
        states.append(env.sim_states()[0])
    return np.array(observations), np.array(states)


@pytest.fixture(scope="module")
def three_demos():
    """A path the target drove itself, one driven at 5x the target's speed, and a teleport."""
    steering = 0.05 * np.sin(np.linspace(0, 3, 40))
    own = _drive(1.0, steering, seed=1)
    fast = _drive(5.0, steering[:12], seed=2)  # 5x faster: it would reach the obstacles
    rng = np.random.default_rng(3)
    teleport = (own[0] + rng.normal(0, 1.0, own[0].shape).astype(np.float32), own[1])
    return _demos([own, fast, teleport]), steering


def test_replaying_the_recorded_actions_tracks_the_targets_own_path_exactly(three_demos):
    demos, steering = three_demos
    actions = iter(steering)
    own = demos.select(np.array([0]))
    d = tracking_distances(TARGET, own, lambda o: np.array([[next(actions)]]),
                           state_scale(demos), 0.99, 3.0, n_slots=1)
    assert d[0] < 1e-5


def test_reset_to_state_scoring_ranks_own_path_top_and_teleport_bottom(three_demos):
    demos, _ = three_demos
    cfg = BaselineConfig(id_rollout_steps=20_000, id_calibration_steps=10_000, id_epochs=5)
    w, info = inverse_dynamics_weights(demos, TARGET, cfg, None, seed=0)
    assert w[0] == w.max() and w[2] == w.min() and w[0] > w[2]
    assert info["calibration_episodes"] > 10


def test_calibrated_weights_are_conformal_p_values():
    w = calibrated_weights(np.array([0.0, 1.5, 99.0]), np.array([1.0, 2.0, 3.0]))
    np.testing.assert_allclose(w, [1.0, 0.75, 0.25])


@pytest.mark.slow
def test_every_method_writes_weights_in_the_same_schema(tmp_path):
    params = tiny_params(**{
        "methods": list(METHODS), "transfer.steps": 2048, "n_workers": 2,
        "gail.n_envs": 8, "gail.n_steps": 64, "gail.batch_size": 256, "gail.n_epochs": 1,
        "baselines.fmdp_steps": 1024, "baselines.id_rollout_steps": 4096,
        "baselines.id_calibration_steps": 4096, "baselines.id_epochs": 2})
    for stage in ("demos", "cluster", "transfer"):
        run = run_stage(tmp_path, stage, params)
        assert run.returncode == 0, f"{stage}: {run.stderr}"
    demos = read_demos(tmp_path / "data/demos/demos.parquet")
    for method in METHODS:
        w = read_weights(tmp_path / f"data/weights/{method}.parquet")
        assert len(w.weight) == demos.n_transitions and (w.weight >= 0).all()
        assert w.weight.sum() > 0, method
    cost = json.loads((tmp_path / "data/models/transfer/cost.json").read_text())
    assert {j["method"] for j in cost["jobs"]} == set(METHODS) - {"naive_gail", "oracle"}
    oracle_groups = {j["group"] for j in cost["jobs"] if j["method"] == "fmdp_oracle"}
    assert oracle_groups == set(demos.source.tolist())  # the true demonstrators
    clusters = read_assignments(tmp_path / "data/clusters/assignments.parquet")
    labels = clusters.labels_for(demos.traj_id)
    assert {j["group"] for j in cost["jobs"] if j["method"] == "fmdp"} == \
        {str(k) for k in labels}  # the cluster stage's clusters, by default
    # f-MDP groups are numbered by first appearance, whichever job finished first
    fmdp = read_weights(tmp_path / "data/weights/fmdp_oracle.parquet")
    group_of = dict(zip(fmdp.source.tolist(), fmdp.cluster.tolist(), strict=False))
    assert [group_of[s] for s in dict.fromkeys(demos.source.tolist())] == \
        list(range(len(oracle_groups)))
    oracle = read_weights(tmp_path / "data/weights/oracle.parquet")
    _, traj = demos.transition_index()
    np.testing.assert_array_equal(oracle.weight, demos.transferable[traj].astype(np.float32))


@pytest.mark.slow
def test_a_baseline_that_needs_sim_state_refuses_demos_without_it(tmp_path):
    import pyarrow.parquet as pq
    from conftest import make_table

    path = tmp_path / "mine.parquet"
    pq.write_table(make_table(lengths=(20, 20, 20), obs_dim=6), path)
    params = tiny_params(**{"methods": ["fmdp"], "demos.path": str(path),
                            "cluster.sub_length": 5})
    for stage in ("demos", "cluster"):
        assert run_stage(tmp_path, stage, params).returncode == 0
    run = run_stage(tmp_path, "transfer", params)
    assert run.returncode == 2 and "sim_state" in run.stderr
    assert not (tmp_path / "data/weights").exists()


def test_fmdp_distance_is_the_discounted_mean_of_the_per_step_distances(three_demos):
    """The target replays the own path exactly; a demonstration shifted by 0.3 std in every
    dimension after its start is missed by 0.3 at every step, so D = 0.3 (weight exp(-0.3))."""
    demos, steering = three_demos
    scale = state_scale(demos)
    shifted = demos.select(np.array([0]))
    shifted.obs = shifted.obs.copy()
    shifted.obs[1:] += 0.3 * scale
    actions = iter(steering)
    d = tracking_distances(TARGET, shifted, lambda o: np.array([[next(actions)]]), scale,
                           0.9, 3.0, n_slots=1)
    assert d[0] == pytest.approx(0.3, rel=1e-4)


def test_the_slot_count_decides_memory_not_distances(three_demos):
    """Every demonstration is replayed from its own start: on Driving one slot at a time,
    three side by side or more slots than demonstrations give the same distances, bit for bit
    (a PyBullet arm's replay carries ~1e-6 of its client's history: docs/benchmarks.md)."""
    demos, _ = three_demos
    scale = state_scale(demos)

    def steer(obs: np.ndarray) -> np.ndarray:  # closed loop: reads the state it reached
        return np.tanh(obs[:, 1:2] - obs[:, :1]).astype(np.float32)

    one, three, many = (tracking_distances(TARGET, demos, steer, scale, 0.99, 3.0, n_slots=n)
                        for n in (1, 3, 8))
    assert len(set(one.round(6))) == 3  # three different paths, three different distances
    np.testing.assert_array_equal(one, three)
    np.testing.assert_array_equal(one, many)


@dataclass(frozen=True)
class _CountingTarget:
    """The Driving target, noting the copies each ``make`` builds and how many copies were
    still open when it was called."""

    max_episode_steps: int
    made: list = field(default_factory=list, compare=False, hash=False)
    open_at_make: list = field(default_factory=list, compare=False, hash=False)

    def make(self, n: int):
        self.open_at_make.append(sum(e.num_envs for e in self.made if not e.closed))
        env = replace(TARGET, max_episode_steps=self.max_episode_steps).make(n)
        self.made.append(env)
        return env


def test_fmdp_never_holds_more_copies_of_the_target_than_it_trains_with(three_demos,
                                                                        tmp_path):
    """A Panda arm takes ~87 MB: scoring 300 demonstrations 256 at a time ran a 24 GB machine
    out of memory, where training held ``gail.n_envs`` = 16 copies. Training's copies are
    closed before scoring builds its own, and scoring's when it ends."""
    demos, _ = three_demos
    target = _CountingTarget(TARGET.max_episode_steps)
    gail = GAILConfig(n_envs=2, n_steps=16, batch_size=32, n_epochs=1)
    job = FmdpJob("fmdp", "0", np.arange(3), demos, state_scale(demos), target, gail,
                  BaselineConfig(fmdp_steps=32), seed=0, out_dir=str(tmp_path / "group_0"))
    result = run_fmdp_job(job)
    assert result.weights.shape == (3,)
    assert [e.num_envs for e in target.made] == [2, 2]  # training, then scoring
    assert target.open_at_make == [0, 0]
    assert all(e.closed for e in target.made)


@pytest.mark.parametrize("replay", ["tracking", "id_rollouts", "evaluation"])
def test_a_replay_closes_its_copies_of_the_target_also_when_the_policy_fails(three_demos,
                                                                             replay):
    """A failed job inside a worker must not leave a robot's copies (~87 MB a Panda arm)
    open until the worker ends: every replay closes what it made, however it ends."""
    demos, _ = three_demos
    target = _CountingTarget(TARGET.max_episode_steps)
    act = FailsOnItsThirdCall(lambda obs: np.zeros((len(obs), 1), dtype=np.float32))
    run = {"tracking": lambda: tracking_distances(target, demos, act, state_scale(demos),
                                                   0.99, 3.0, n_slots=2),
           "id_rollouts": lambda: collect_rollouts(target, act, 64, 2, seed=0),
           "evaluation": lambda: evaluate(act, target.make, 2, seed=0)}
    with pytest.raises(RuntimeError, match="a policy that fails"):
        run[replay]()
    assert len(target.made) == 1 and target.made[0].closed
