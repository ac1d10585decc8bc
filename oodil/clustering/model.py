"""A fitted clustering: turns any trajectories into cluster labels, reusable without retraining.

The representation of a sub-trajectory is the one thing every step uses: the LSTM output at its
last state (contrastive), the flattened normalised states (kmeans), or nothing (none). A whole
trajectory is labelled by a majority vote of its sub-trajectories' nearest centres (Eq. 2), over a
fixed cover of windows, so labels are deterministic and use the training representation.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from oodil.clustering.windows import all_windows, trajectory_strides
from oodil.config.settings import ClusterConfig
from oodil.data.atomic import atomic_path
from oodil.data.demos import Demonstrations
from oodil.data.limits import check_limit, read_json_file
from oodil.data.standardise import mean_and_std
from oodil.runtime.model_files import ModelFileError, check_network, load_tensors, model_field

MODEL_VERSION = "1"


class SequenceEncoder(nn.Module):
    """One-layer LSTM over a sub-trajectory; F(ξ_sub) is its last output, scaled to unit length.

    The contrastive loss only sees directions (cosine similarity), so the length of the raw
    output is unconstrained noise; unit length makes the Euclidean distances of Eqs. 2-4 measure
    exactly what the contrastive loss shaped (the issue note of the cluster stage gives the
    Driving figures with and without it).
    """

    def __init__(self, obs_dim: int, hidden: int) -> None:
        super().__init__()
        self.lstm = nn.LSTM(obs_dim, hidden, num_layers=1, batch_first=True)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out, _ = self.lstm(x)
        return nn.functional.normalize(out[:, -1], dim=1)


@dataclass
class Assignment:
    cluster: np.ndarray  # (n_traj,) int32
    distance: np.ndarray  # (n_traj,) float32, mean distance of its windows to that centre
    embedding: np.ndarray  # (n_traj, D) float32, mean window representation


@dataclass
class ClusterModel:
    config: ClusterConfig
    obs_dim: int
    mean: np.ndarray  # (obs_dim,) normalisation of the states
    std: np.ndarray
    centres: np.ndarray  # (K, D)
    encoder: SequenceEncoder | None = None
    far_threshold: float = float("inf")  # distance beyond which a trajectory is "far"

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        return ((obs - self.mean) / self.std).astype(np.float32)

    def represent(self, windows: np.ndarray, batch: int = 4096) -> np.ndarray:
        """Representations (W, D) of normalised windows (W, length, obs_dim)."""
        if self.config.method == "none":
            return np.zeros((len(windows), 1), dtype=np.float32)
        if self.config.method == "kmeans":
            return windows.reshape(len(windows), -1)
        assert self.encoder is not None
        out = []
        with torch.no_grad():
            for i in range(0, len(windows), batch):
                out.append(self.encoder(torch.from_numpy(windows[i:i + batch])).numpy())
        return np.concatenate(out) if out else np.zeros((0, self.centres.shape[1]), np.float32)

    def nearest(self, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest centre (Eq. 2) and the distance to it, per row."""
        d2 = sq_distances(features, self.centres)
        k = d2.argmin(axis=1)
        return k, np.sqrt(d2[np.arange(len(k)), k])

    def assign(self, demos: Demonstrations) -> Assignment:
        if demos.obs_dim != self.obs_dim:
            raise ValueError(f"the clustering model expects obs_dim {self.obs_dim}, the "
                             f"demonstrations have {demos.obs_dim}")
        cfg = self.config
        strides = trajectory_strides(demos.lengths, cfg.sub_length, cfg.stride)
        rows, traj = all_windows(demos.offsets, demos.lengths, strides, cfg.sub_length)
        feats = self.represent(self.normalise(demos.obs)[rows])
        k, _ = self.nearest(feats)
        n, n_k = demos.n_trajectories, len(self.centres)
        votes = np.zeros((n, n_k))
        np.add.at(votes, (traj, k), 1.0)
        # Majority vote; ties go to the centre nearest the trajectory's mean representation.
        counts = np.bincount(traj, minlength=n)[:, None]
        embedding = np.zeros((n, feats.shape[1]))
        np.add.at(embedding, traj, feats)
        embedding /= counts
        d_mean = np.sqrt(sq_distances(embedding, self.centres))
        cluster = (votes - 1e-6 * d_mean / (d_mean.max() + 1e-12)).argmax(axis=1)
        win_d = np.sqrt(((feats - self.centres[cluster[traj]]) ** 2).sum(-1))
        distance = np.bincount(traj, weights=win_d, minlength=n) / counts[:, 0]
        return Assignment(cluster=cluster.astype(np.int32), distance=distance.astype(np.float32),
                          embedding=embedding.astype(np.float32))

    def save(self, path: str | os.PathLike) -> None:
        """A directory with config.json and state.pt, written atomically."""
        with atomic_path(path) as tmp:
            tmp.mkdir()
            meta = {"format_version": MODEL_VERSION, "config": self.config.to_dict(),
                    "obs_dim": self.obs_dim, "n_clusters": len(self.centres),
                    "far_threshold": self.far_threshold}
            (Path(tmp) / "config.json").write_text(json.dumps(meta, indent=2) + "\n")
            torch.save({"mean": torch.from_numpy(self.mean), "std": torch.from_numpy(self.std),
                        "centres": torch.from_numpy(self.centres),
                        "encoder": None if self.encoder is None else self.encoder.state_dict()},
                       Path(tmp) / "state.pt")

    @classmethod
    def load(cls, path: str | os.PathLike) -> ClusterModel:
        """A model ``save`` wrote; its config is checked (settings' rules and the size limits)
        before anything is built."""
        path = Path(path)
        if not (path / "config.json").exists():
            raise FileNotFoundError(f"{path} holds no clustering model (config.json missing)")
        meta = read_json_file(path / "config.json")
        try:
            config = ClusterConfig(**model_field(meta, "config", dict, path / "config.json"))
        except TypeError as exc:
            raise ModelFileError(f"{path / 'config.json'}: its config does not fit "
                                 f"({exc})") from exc
        except ValueError as exc:
            raise ModelFileError(f"{path / 'config.json'}: {exc}") from exc
        obs_dim = model_field(meta, "obs_dim", int, path / "config.json")
        check_network(obs_dim, [config.hidden], path / "config.json",
                      lambda d, w: 4 * w[0] * (d + w[0] + 2))  # one LSTM layer
        check_limit("sub_length", config.sub_length * config.stride, str(path / "config.json"),
                    "its sub-trajectory span (sub_length x stride)")
        far = float(model_field(meta, "far_threshold", int | float, path / "config.json"))
        if not math.isfinite(far):
            raise ModelFileError(f"{path / 'config.json'}: its far_threshold is {far}, not a "
                                 f"finite number")
        state = load_tensors(path / "state.pt")
        arrays = {k: model_field(state, k, torch.Tensor, path / "state.pt").numpy()
                  for k in ("mean", "std", "centres")}
        if (arrays["mean"].shape != (obs_dim,) or arrays["std"].shape != (obs_dim,)
                or arrays["centres"].ndim != 2):
            raise ModelFileError(f"{path / 'state.pt'}: its statistics do not have the shape "
                                 f"of obs_dim {obs_dim}")
        encoder = None
        if model_field(state, "encoder", dict | type(None), path / "state.pt") is not None:
            encoder = SequenceEncoder(obs_dim, config.hidden)
            try:
                encoder.load_state_dict(state["encoder"])
            except (RuntimeError, TypeError, ValueError) as exc:
                raise ModelFileError(f"{path / 'state.pt'}: its encoder does not fit the "
                                     f"network config.json names "
                                     f"({str(exc).splitlines()[0]})") from exc
            encoder.eval()
        return cls(config=config, obs_dim=obs_dim, mean=arrays["mean"], std=arrays["std"],
                   centres=arrays["centres"], encoder=encoder, far_threshold=far)


def sq_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances (len(a), len(b)) without a (len(a), len(b), D) temporary."""
    a = a.astype(np.float64)
    b = b.astype(np.float64)
    d2 = (a * a).sum(1)[:, None] - 2.0 * a @ b.T + (b * b).sum(1)[None, :]
    return np.maximum(d2, 0.0)


def normalisation(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The clustering networks' input statistics: ``mean_and_std`` in float32."""
    mean, std = mean_and_std(obs)
    return mean.astype(np.float32), std.astype(np.float32)
