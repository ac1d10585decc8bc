"""Contrastive clustering: loss, centre update, windows, recovery of known generators, reuse."""

import numpy as np
import pytest
import torch

from oodil.clustering import ClusterModel, fit_clusters
from oodil.clustering.contrastive import contrastive_loss, update_centres
from oodil.clustering.windows import all_windows, sample_pairs, trajectory_strides
from oodil.config.settings import ClusterConfig
from oodil.data import Demonstrations
from oodil.reporting.statistics import purity

TINY = dict(n_clusters=3, sub_length=8, hidden=32, batch_size=48, pretrain_iters=30,
            joint_iters=120)


def synthetic(n_per=30, seed=0) -> tuple[Demonstrations, np.ndarray]:
    """Three generators of 2-D sequences (slow circle, fast circle, straight drift), ragged."""
    rng = np.random.default_rng(seed)
    trajs, labels = [], []
    for g in range(3):
        for _ in range(n_per):
            n = int(rng.integers(20, 70))
            t = np.arange(n)
            phase = rng.uniform(0, 2 * np.pi)
            if g == 0:
                x = np.stack([np.cos(0.3 * t + phase), np.sin(0.3 * t + phase)], 1)
            elif g == 1:
                x = np.stack([np.cos(0.9 * t + phase), np.sin(0.9 * t + phase)], 1) * 0.5
            else:
                x = np.stack([0.05 * t - 1.0, np.full(n, rng.uniform(-1, 1))], 1)
            trajs.append((x + rng.normal(0, 0.02, x.shape)).astype(np.float32))
            labels.append(f"g{g}")
    lengths = np.array([len(x) for x in trajs])
    demos = Demonstrations(traj_id=np.arange(len(trajs)), offsets=np.r_[0, np.cumsum(lengths)],
                           obs=np.concatenate(trajs), source=np.array(labels, dtype=object))
    return demos, np.array(labels)


def test_contrastive_loss_is_lowest_when_positives_are_identical():
    torch.manual_seed(0)
    za = torch.randn(64, 16)
    identical = contrastive_loss(za, za.clone(), 1.0)
    noisy = contrastive_loss(za, za + 0.5 * torch.randn(64, 16), 1.0)
    unrelated = contrastive_loss(za, torch.randn(64, 16), 1.0)
    assert identical < noisy < unrelated
    # Lower bound of Eq. 1 for identical pairs: log of (1 + sum of other terms) > 0.
    assert identical > 0


def test_centre_update_matches_eq4_by_hand():
    centres = np.array([[0.0, 0.0], [10.0, 10.0]])
    counts = np.array([2.0, 1.0])
    feats = np.array([[3.0, 0.0], [0.0, 3.0], [9.0, 9.0]])
    labels = np.array([0, 0, 1])
    new, new_counts = update_centres(centres, counts, feats, labels)
    # Cluster 0: m = 2, N = 2 + 2 = 4, beta = 1/2: 0.5 * (0, 0) + 0.5 * (1.5, 1.5)
    np.testing.assert_allclose(new[0], [0.75, 0.75])
    # Cluster 1: m = 1, N = 2, beta = 1/2: 0.5 * (10, 10) + 0.5 * (9, 9)
    np.testing.assert_allclose(new[1], [9.5, 9.5])
    np.testing.assert_array_equal(new_counts, [4.0, 2.0])
    # The batch form equals the per-sample form c <- c - (c - F) / N applied in turn.
    c, n = centres[0].copy(), 2.0
    for f in feats[:2]:
        n += 1
        c = c - (c - f) / n
    np.testing.assert_allclose(new[0], c)


def test_empty_clusters_keep_their_centre():
    centres = np.array([[0.0], [5.0]])
    new, counts = update_centres(centres, np.ones(2), np.array([[1.0]]), np.array([0]))
    assert new[1, 0] == 5.0 and counts[1] == 1.0


def test_windows_stay_inside_their_trajectory_and_short_ones_shrink_the_stride():
    lengths = np.array([15, 40, 200])
    offsets = np.r_[0, np.cumsum(lengths)]
    strides = trajectory_strides(lengths, 15, 5)
    assert strides.tolist() == [1, 2, 5]
    rng = np.random.default_rng(0)
    traj = np.array([0, 1, 2] * 50)
    a, b = sample_pairs(rng, offsets, lengths, strides, traj, 15)
    for rows in (a, b):
        assert (rows >= offsets[traj][:, None]).all() and (rows < offsets[traj + 1][:, None]).all()
        assert (np.diff(rows, axis=1) == strides[traj][:, None]).all()
    rows, owner = all_windows(offsets, lengths, strides, 15)
    assert set(owner.tolist()) == {0, 1, 2}
    assert rows[owner == 2].max() == offsets[3] - 1  # the cover reaches the trajectory's end
    with pytest.raises(ValueError, match="fewer than the sub-trajectory length"):
        trajectory_strides(np.array([10]), 15, 1)


def test_contrastive_clusters_recover_generators_of_ragged_sequences():
    demos, labels = synthetic()
    cfg = ClusterConfig(**{**TINY, "n_clusters": 5, "hidden": 64, "joint_iters": 300})
    _, a = fit_clusters(demos, cfg, seed=0)
    assert purity(a.cluster, labels) >= 0.9
    # k-means on the raw sub-trajectories cannot see that phase-shifted circles are one mode.
    # Over seeds 0-9 (experiments/test_margins.py): contrastive 0.967-1.0, k-means 0.72-0.82,
    # the gap at least 0.145, so these thresholds hold under another CPU's rounding too.
    _, km = fit_clusters(demos, ClusterConfig(**{**TINY, "n_clusters": 5, "method": "kmeans"}),
                         seed=0)
    assert purity(km.cluster, labels) < purity(a.cluster, labels) - 0.1


def test_same_seed_same_assignments():
    demos, _ = synthetic(n_per=12)
    cfg = ClusterConfig(**{**TINY, "joint_iters": 30})
    _, a = fit_clusters(demos, cfg, seed=3)
    _, b = fit_clusters(demos, cfg, seed=3)
    np.testing.assert_array_equal(a.cluster, b.cluster)
    np.testing.assert_array_equal(a.distance, b.distance)


def test_saved_model_reassigns_the_same_labels(tmp_path):
    demos, _ = synthetic(n_per=12)
    model, a = fit_clusters(demos, ClusterConfig(**{**TINY, "joint_iters": 30}), seed=1)
    model.save(tmp_path / "m")
    again = ClusterModel.load(tmp_path / "m").assign(demos)
    np.testing.assert_array_equal(again.cluster, a.cluster)
    np.testing.assert_allclose(again.distance, a.distance, rtol=1e-5)


@pytest.mark.parametrize("method", ["kmeans", "none"])
def test_variants(method, tmp_path):
    demos, _ = synthetic()
    model, a = fit_clusters(demos, ClusterConfig(**{**TINY, "method": method}), seed=0)
    if method == "none":
        assert (a.cluster == 0).all() and len(model.centres) == 1
    else:
        assert len(np.unique(a.cluster)) == 3 and model.encoder is None
    model.save(tmp_path / "m")
    np.testing.assert_array_equal(ClusterModel.load(tmp_path / "m").assign(demos).cluster,
                                  a.cluster)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match=r"cluster\.method"):
        ClusterConfig(method="dbscan")
    with pytest.raises(ValueError, match="unknown cluster settings"):
        ClusterConfig.from_params({"n_cluster": 3})


def test_contrastive_loss_has_the_value_of_eq1_on_a_hand_computed_batch():
    """Two pairs of identical unit vectors e1, e2: each anchor's positive has cosine 1, its
    two negatives cosine 0, so every row's -log softmax is log(1 + 2 exp(-1/τ))."""
    za = torch.tensor([[1.0, 0.0], [0.0, 1.0]])
    for tau in (1.0, 0.5):
        expected = np.log(1 + 2 * np.exp(-1 / tau))
        assert contrastive_loss(za, za.clone(), tau).item() == pytest.approx(expected, rel=1e-6)
    # opposite positives: cosine -1 against two negatives at 0
    loss = contrastive_loss(za, -za, 1.0).item()
    assert loss == pytest.approx(-np.log(np.exp(-1) / (np.exp(-1) + 2)), rel=1e-6)


def test_the_fit_runs_in_one_torch_thread_and_gives_the_threads_back(monkeypatch):
    """Two threads did not always give the same clusters for the same seed (docs/results.md)."""
    import oodil.clustering as clustering

    seen = []

    def fake_single_cluster(demos, cfg):
        seen.append(torch.get_num_threads())
        raise RuntimeError("stop here")

    monkeypatch.setattr(clustering, "single_cluster", fake_single_cluster)
    torch.set_num_threads(2)
    with pytest.raises(RuntimeError, match="stop here"):
        clustering.fit_clusters(None, ClusterConfig(method="none"), seed=0)
    assert seen == [1] and torch.get_num_threads() == 2
