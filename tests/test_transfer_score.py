"""transfer.score: trajectory gives each transition its trajectory's geometric-mean D."""

import numpy as np
import pytest

from oodil.settings import check_transfer_score
from oodil.transferability import trajectory_score


def test_trajectory_score_is_the_geometric_mean_per_trajectory():
    w = np.array([0.5, 0.5, 0.5, 0.9, 1e-3, 0.9, 0.0], dtype=np.float32)
    traj = np.array([0, 0, 0, 1, 1, 1, 2])
    out = trajectory_score(w, traj)
    assert out.dtype == np.float32 and out.shape == w.shape
    np.testing.assert_allclose(out[:3], 0.5, rtol=1e-6)
    np.testing.assert_allclose(out[3:6], (0.9 * 1e-3 * 0.9) ** (1 / 3), rtol=1e-5)
    # one near-zero step pulls the whole trajectory down, unlike the arithmetic mean
    assert out[3] < 0.1 < w[3:6].mean()
    assert 0 < out[6] <= 1e-6  # floored, never 0: the sampler still normalises


def test_unknown_score_is_refused():
    assert check_transfer_score("trajectory") == "trajectory"
    with pytest.raises(ValueError, match=r"transfer\.score must be one of"):
        check_transfer_score("episode")


def test_each_cluster_job_knows_which_of_its_transitions_end_by_termination(tmp_path):
    from conftest import make_table

    from oodil.data import validate_table
    from oodil.envs.driving_world import DrivingDynamics
    from oodil.scenarios.driving import DrivingTarget
    from oodil.settings import GAILConfig
    from oodil.transfer import transfer_jobs

    _, demos = validate_table(make_table(lengths=(5, 4, 6)))  # 4, 3, 5 transitions
    env = DrivingTarget(DrivingDynamics((0.4, 0.25), 1.0), max_episode_steps=5)
    jobs = transfer_jobs(demos, "ours", np.array([1, 0, 1]), env, GAILConfig(), 10, 0, tmp_path)
    by_cluster = {job.cluster: job for job in jobs}
    assert by_cluster[0].terminal.tolist() == [False, False, True]  # 3 < 5 steps: terminated
    assert by_cluster[1].terminal.tolist() == [False] * 3 + [True] + [False] * 5  # 5: cut off
    assert len(by_cluster[1].s) == 9
