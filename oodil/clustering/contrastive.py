"""Sequence-based contrastive clustering (paper §4.1, Algorithm 1).

Two random sub-trajectories of one trajectory form a positive pair, sub-trajectories of the other
trajectories in the batch are the negatives (Eq. 1, cosine similarity over a temperature). After
``pretrain_iters`` contrastive-only iterations the centres are initialised, then the encoder is
trained on the joint loss (Eq. 3) while every iteration re-assigns the batch with the updated
encoder and moves the centres by the count-based update (Eq. 4).

Written here rather than taken from a library: no maintained package implements this joint
contrastive + clustering objective on sequences.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch
import torch.nn.functional as F

from oodil.clustering.model import ClusterModel, SequenceEncoder, normalisation, sq_distances
from oodil.clustering.windows import (
    all_windows,
    max_start,
    sample_pairs,
    trajectory_strides,
    window_rows,
)
from oodil.config.settings import ClusterConfig
from oodil.data.demos import Demonstrations

Progress = Callable[[int, dict], None]


def contrastive_loss(za: torch.Tensor, zb: torch.Tensor, temperature: float) -> torch.Tensor:
    """Eq. 1 for both members of every pair: -log softmax of the positive's cosine similarity
    over all other sub-trajectories of the batch (the anchor itself excluded)."""
    z = F.normalize(torch.cat([za, zb]), dim=1)
    sim = z @ z.T / temperature
    n = za.shape[0]
    sim = sim.masked_fill(torch.eye(2 * n, dtype=torch.bool), float("-inf"))
    target = torch.cat([torch.arange(n, 2 * n), torch.arange(n)])
    return F.cross_entropy(sim, target)


def cluster_loss(features: torch.Tensor, centres: torch.Tensor) -> torch.Tensor:
    """The clustering term of Eq. 3 without λ/2: mean ||F - C y||² to the nearest centre."""
    d2 = torch.cdist(features, centres).pow(2)
    return d2.min(dim=1).values.mean()


def update_centres(centres: np.ndarray, counts: np.ndarray, features: np.ndarray,
                   labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Count-based centre update (Eq. 4): c_k ← (1-β) c_k + β · mean of the features assigned.

    β = m_k / N_k, with m_k the assignments to k in this batch and N_k all assignments to k so
    far (the initial centre counts once). This equals the per-sample update c_k ← c_k − (c_k −
    F_n)/N_k applied in turn (Yang et al., 2017), the "learning rate controlled by the count"
    that Eq. 4 describes; Eq. 4 read literally (β = 1/m_k times the *sum*) would not be a convex
    combination and would scale the centres up every step.
    """
    centres = centres.copy()
    counts = counts.copy()
    k_all = len(centres)
    m = np.bincount(labels, minlength=k_all)
    sums = np.zeros_like(centres, dtype=np.float64)
    np.add.at(sums, labels, features)
    hit = m > 0
    counts[hit] += m[hit]
    beta = m[hit] / counts[hit]
    centres[hit] = (1 - beta)[:, None] * centres[hit] + beta[:, None] * (sums[hit] / m[hit, None])
    return centres, counts


def _init_centres(cfg: ClusterConfig, features: np.ndarray, rng: np.random.Generator
                  ) -> np.ndarray:
    k = min(cfg.n_clusters, len(features))
    if cfg.centre_init == "random":  # the paper: K random trajectories' sub-trajectories
        return features[rng.choice(len(features), k, replace=False)].astype(np.float64)
    from sklearn.cluster import kmeans_plusplus  # lazily: scikit-learn imports in ~1.8 s

    centres, _ = kmeans_plusplus(features.astype(np.float64), k,
                                 random_state=int(rng.integers(2**31)))
    return centres


def _init_windows(cfg: ClusterConfig, offsets: np.ndarray, lengths: np.ndarray,
                  strides: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Sub-trajectories whose representations seed the centres: one random window of every
    trajectory (the paper's choice) or, with length sampling, a sample over all windows."""
    n = len(lengths)
    if cfg.batch_sampling == "length":
        rows, _ = all_windows(offsets, lengths, strides, cfg.sub_length)
        if len(rows) > cfg.init_max_windows:
            rows = rows[rng.choice(len(rows), cfg.init_max_windows, replace=False)]
        return rows
    start = (rng.random(n) * (max_start(lengths, strides, cfg.sub_length) + 1)).astype(np.int64)
    return window_rows(offsets, np.arange(n), start, strides, cfg.sub_length)


def train_contrastive(demos: Demonstrations, cfg: ClusterConfig, seed: int,
                      progress: Progress | None = None) -> ClusterModel:
    """Algorithm 1: returns the fitted encoder and centres as a reusable ``ClusterModel``."""
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    mean, std = normalisation(demos.obs)
    obs = torch.from_numpy(((demos.obs - mean) / std).astype(np.float32))
    lengths = demos.lengths
    strides = trajectory_strides(lengths, cfg.sub_length, cfg.stride)
    n_traj = demos.n_trajectories
    batch = min(cfg.batch_size, n_traj)
    encoder = SequenceEncoder(demos.obs_dim, cfg.hidden)
    optimiser = torch.optim.Adam(encoder.parameters(), lr=cfg.lr)
    centres_np: np.ndarray | None = None
    counts = np.ones(cfg.n_clusters)

    # Sampling trajectories in proportion to their length makes every state count the same;
    # uniform sampling lets many short trajectories (Driving's speed-5 car) take every centre.
    p_traj = lengths / lengths.sum() if cfg.batch_sampling == "length" else None

    def seed_centres() -> np.ndarray:
        rows = _init_windows(cfg, demos.offsets, lengths, strides, rng)
        with torch.no_grad():
            return _init_centres(cfg, encoder(obs[rows]).numpy(), rng)

    for it in range(cfg.pretrain_iters + cfg.joint_iters):
        if it == cfg.pretrain_iters:
            centres_np = seed_centres()
            counts = np.ones(len(centres_np))
        traj = rng.choice(n_traj, size=batch, replace=False, p=p_traj)
        ra, rb = sample_pairs(rng, demos.offsets, lengths, strides, traj, cfg.sub_length)
        x = obs[np.concatenate([ra, rb])]
        features = encoder(x)
        l_con = contrastive_loss(features[:batch], features[batch:], cfg.temperature)
        loss = l_con
        l_clu = torch.zeros(())
        if centres_np is not None:
            l_clu = cluster_loss(features, torch.from_numpy(centres_np).float())
            loss = l_con + cfg.lam / 2 * l_clu
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        if centres_np is not None:  # re-assign with the updated encoder, then move the centres
            with torch.no_grad():
                f_new = encoder(x).numpy().astype(np.float64)
            labels = sq_distances(f_new, centres_np).argmin(axis=1)
            centres_np, counts = update_centres(centres_np, counts, f_new, labels)
        if progress is not None:
            progress(it, {"loss": loss.item(), "contrast": l_con.item(),
                          "cluster": l_clu.item()})

    encoder.eval()
    if centres_np is None:  # no joint iterations: centres from the pre-trained encoder
        centres_np = seed_centres()
    return ClusterModel(cfg, demos.obs_dim, mean, std, centres_np.astype(np.float32), encoder)
