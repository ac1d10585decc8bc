"""Scoring new demonstrations without retraining (paper Appendix C.5).

A trained pipeline keeps what it needs to weigh demonstrations it has never seen: for each
clustered method, its clustering model and one discriminator per cluster
(``data/models/transfer/<method>/cluster_<k>``), and ``scorer.json`` beside them naming that
clustering model and the method's ``transfer.score``. A new trajectory goes to the nearest
centre that has a discriminator, and its transitions get D_k's weights under the method's
``transfer.score`` (``oodil.weighting.transferability``), as the transfer stage weighed the pool it
trained on.

Trajectories shorter than a sub-trajectory are padded with their last state for the assignment
only, so any trajectory with at least one transition can be scored. A trajectory is flagged
``far`` when its transitions are unlike the pool's (``oodil.weighting.novelty``, given the pool the
pipeline trained on) or its distance to its centre exceeds the training set's
``cluster.far_quantile``: its weight comes from a discriminator that never saw anything like
it. ``adapt`` gives the far trajectories clusters and discriminators of their own.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa

from oodil.adversarial.discriminator import TransitionDiscriminator, load_discriminator
from oodil.clustering import ClusterModel
from oodil.config.settings import check_transfer_score
from oodil.data.atomic import write_parquet
from oodil.data.demos import Demonstrations
from oodil.data.limits import read_json_file
from oodil.data.weights import Weights, write_weights
from oodil.runtime.model_files import ModelFileError, model_field
from oodil.weighting.novelty import NoveltyModel
from oodil.weighting.transferability import transferability

SPEC_FILE = "scorer.json"
CLUSTER_STAGE_MODEL = "../../cluster"  # from data/models/transfer/<method>/ to the cluster stage's


@dataclass
class Scored:
    weights: Weights  # per transition, the weights schema
    cluster: np.ndarray  # (n_traj,) each trajectory's cluster
    distance: np.ndarray  # (n_traj,) distance of each trajectory to its centre
    novelty: np.ndarray  # (n_traj,) oodil.weighting.novelty's score (NaN without the pool)
    far: np.ndarray  # (n_traj,) bool: novel transitions, or beyond the centres' threshold

    def trajectory_table(self) -> pa.Table:
        """The per-trajectory view plus ``distance``, ``novelty`` and ``far``."""
        view = self.weights.trajectory_view()
        return (view.append_column("distance", pa.array(self.distance, pa.float32()))
                .append_column("novelty", pa.array(self.novelty, pa.float32()))
                .append_column("far", pa.array(self.far, pa.bool_())))

    @property
    def trajectory_weights(self) -> np.ndarray:
        return np.asarray(self.weights.trajectory_view()["mean_weight"].to_numpy(), dtype=float)

    def write(self, path: str | Path) -> Path:
        """The per-transition file at ``path`` and the per-trajectory one beside it
        (``<stem>_trajectories.parquet``), each atomically; returns the second's path."""
        path = Path(path)
        traj_path = path.with_name(path.stem + "_trajectories.parquet")
        write_weights(path, self.weights)
        write_parquet(traj_path, self.trajectory_table())
        return traj_path

    def source_summary(self, demos: Demonstrations) -> list[dict]:
        """Per source: trajectories, share transferable (where known), mean weight, far."""
        w = self.trajectory_weights
        rows = []
        for src in dict.fromkeys(demos.source.tolist()):
            m = demos.source == src
            row = {"source": src, "trajectories": int(m.sum())}
            if demos.transferable is not None:
                row["share_transferable"] = float(demos.transferable[m].mean())
            rows.append({**row, "mean_weight": float(w[m].mean()),
                         "far": int(self.far[m].sum())})
        return rows


class Scorer:
    """The trained clustering model and the per-cluster discriminators of one method."""

    def __init__(self, cluster_model: ClusterModel,
                 discriminators: dict[int, TransitionDiscriminator],
                 score: str = "transition", novelty: NoveltyModel | None = None) -> None:
        if not discriminators:
            raise ValueError("no per-cluster discriminator found: run the transfer stage with "
                             "method 'ours' first")
        self.cluster_model = cluster_model
        self.discriminators = discriminators
        self.novelty = novelty
        self.score_kind = score  # a transfer.score name (checked where it was read)
        self.clusters = np.array(sorted(discriminators), dtype=np.int64)
        # for trajectories nearest an empty cluster's centre: the centres with a discriminator
        self._assigner = dataclasses.replace(cluster_model,
                                             centres=cluster_model.centres[self.clusters])

    @classmethod
    def load(cls, models_dir: str | Path, method: str = "ours",
             pool: Demonstrations | None = None) -> Scorer:
        """The clustering model, discriminators and score the transfer stage used for
        ``method`` (read from ``transfer/<method>/scorer.json``); with the ``pool`` they were
        trained on, the novelty score too."""
        models_dir = Path(models_dir)
        method_dir = models_dir / "transfer" / method
        spec_path = method_dir / SPEC_FILE
        if not spec_path.exists():
            raise FileNotFoundError(
                f"{spec_path} is missing: {models_dir} holds no scorer for method {method!r} "
                f"(run the transfer stage with {method!r} in methods; models written before "
                f"scorer.json existed need that stage re-run)")
        spec = read_json_file(spec_path)
        clustering = model_field(spec, "clustering", str, spec_path)
        score = model_field(spec, "score", str, spec_path)
        if Path(clustering).is_absolute() or not (method_dir / clustering).resolve(
                ).is_relative_to(models_dir.resolve()):
            raise ModelFileError(f"{spec_path}: its clustering {clustering!r} lies outside "
                                 f"{models_dir}; a scorer reads only its own models folder")
        try:
            check_transfer_score(score)
        except ValueError as exc:
            raise ModelFileError(f"{spec_path}: {exc}") from exc
        model = ClusterModel.load(method_dir / clustering)
        discs = {int(p.parent.name.removeprefix("cluster_")): load_discriminator(str(p))
                 for p in sorted(method_dir.glob("cluster_*/discriminator.pt"))}
        return cls(model, discs, score,
                   NoveltyModel.fit(pool) if pool is not None else None)

    @property
    def obs_dim(self) -> int:
        return self.cluster_model.obs_dim

    def shared_input_scaling(self) -> tuple[np.ndarray, np.ndarray]:
        """The mean and std of s that every discriminator standardises its input with (one
        scaling, as ``transfer.scaling: pool`` trains them); refused where they differ."""
        scalings = {(d.mean[:self.obs_dim].numpy().tobytes(),
                     d.std[:self.obs_dim].numpy().tobytes())
                    for d in self.discriminators.values()}
        if len(scalings) != 1:
            raise ValueError("transfer.scaling is pool, but the trained discriminators "
                             "standardise their input each by its own cluster (trained under "
                             "transfer.scaling: cluster): set it as they were trained")
        d = next(iter(self.discriminators.values()))
        return d.mean[:self.obs_dim].numpy().copy(), d.std[:self.obs_dim].numpy().copy()

    def score(self, demos: Demonstrations) -> Scored:
        padded = pad_short(demos, self.cluster_model.config.sub_length)
        full = self.cluster_model.assign(padded)  # exactly the cluster stage's assignment
        traj_cluster = full.cluster.astype(np.int32)
        distance = full.distance.astype(np.float32)
        orphan = ~np.isin(traj_cluster, self.clusters)  # nearest centre had no members
        if orphan.any():
            fallback = self._assigner.assign(padded.select(np.flatnonzero(orphan)))
            traj_cluster[orphan] = self.clusters[fallback.cluster]
            distance[orphan] = fallback.distance
        rows, traj = demos.transition_index()
        logits = np.zeros(len(rows), dtype=np.float32)
        trans_cluster = traj_cluster[traj]
        for k, disc in self.discriminators.items():
            m = trans_cluster == k
            if m.any():
                logits[m] = disc.logit_policy(*demos.transitions(rows[m]))
        weight = transferability(logits, traj, self.score_kind)
        far = distance > self.cluster_model.far_threshold
        novelty = np.full(demos.n_trajectories, np.nan)
        if self.novelty is not None:
            novelty = self.novelty.score(demos)
            far |= novelty > self.novelty.threshold
        return Scored(Weights.for_demos(demos, weight, traj_cluster), traj_cluster, distance,
                      novelty, far)


def save_scorer_spec(method_dir: str | Path, clustering: str, score: str) -> None:
    """Write ``scorer.json``: ``clustering`` is the clustering model's folder relative to
    ``method_dir`` (``CLUSTER_STAGE_MODEL`` for the cluster stage's), ``score`` the method's
    ``transfer.score``."""
    Path(method_dir, SPEC_FILE).write_text(json.dumps(
        {"clustering": clustering, "score": score}, indent=2) + "\n")


def pad_short(demos: Demonstrations, length: int) -> Demonstrations:
    """A copy where every trajectory has at least ``length`` states (last state repeated)."""
    short = demos.lengths < length
    if not short.any():
        return demos
    parts = []
    for i in range(demos.n_trajectories):
        obs = demos.trajectory(i)
        if len(obs) < length:
            obs = np.concatenate([obs, np.repeat(obs[-1:], length - len(obs), axis=0)])
        parts.append(obs)
    lengths = np.array([len(p) for p in parts])
    return Demonstrations(traj_id=demos.traj_id, offsets=np.concatenate([[0], np.cumsum(lengths)]),
                          obs=np.concatenate(parts).astype(np.float32), source=demos.source)
