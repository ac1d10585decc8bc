"""Adapting a trained pipeline to demonstrations unlike its pool (``oodil score --adapt``).

The trajectories flagged ``far`` are embedded by the trained encoder and split by k-means into
up to ``new_clusters`` new clusters, numbered after the trained ones: far means the trained
discriminators never saw anything like them, so none of them stays with one. Only the new
clusters get a state-only GAIL in the target (the transfer stage's job, under the same
``transfer`` settings: steps, imitator, starts, scaling, select), and their discriminators weigh
their trajectories as the trained ones weigh the rest: every weight is a D_k(s, s') on the same
[0, 1] scale. Under ``transfer.scaling: pool`` the new discriminators standardise their input
with the trained ones' statistics (those of the pool they were trained on). The trained
clusters and discriminators are not touched.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oodil.config.settings import Executor
from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.envs.target import TargetEnv
from oodil.runtime.jobs import run_job
from oodil.runtime.parallel import run_jobs
from oodil.weighting.method import WeightSettings
from oodil.weighting.scoring import Scored, Scorer, pad_short
from oodil.weighting.transfer import clustered_gail_weights, jobs_under

METHOD = "adapt"  # the name the new clusters' GAIL jobs run under


@dataclass(frozen=True)
class Adaptation:
    """What adapting cost and changed."""

    flagged: int  # far trajectories, each now in a new cluster
    new_clusters: list[int]
    env_steps: int
    seconds: float

    def to_dict(self) -> dict:
        return {"flagged": self.flagged, "new_clusters": self.new_clusters,
                "env_steps": self.env_steps, "seconds": round(self.seconds, 2)}


def adapt(scorer: Scorer, demos: Demonstrations, scored: Scored, env: TargetEnv,
          settings: WeightSettings, out_dir: str | Path, executor: Executor | int = 1,
          new_clusters: int = 2) -> tuple[Scored, Adaptation]:
    """``scored`` with the far trajectories re-clustered and re-weighed by new GAILs, whose
    models land in ``out_dir/cluster_<k>``."""
    if new_clusters < 1:
        raise ValueError(f"--new-clusters must be >= 1, got {new_clusters}")
    pool_scaling = (scorer.shared_input_scaling() if settings.transfer_scaling == "pool"
                    else None)
    flagged = np.flatnonzero(scored.far)
    if len(flagged) == 0:
        return scored, Adaptation(0, [], 0, 0.0)
    model = scorer.cluster_model
    mine = demos.select(flagged)
    embedding = model.assign(pad_short(mine, model.config.sub_length)).embedding
    from sklearn.cluster import KMeans  # lazily: scikit-learn imports in ~1.8 s

    kmeans = KMeans(min(new_clusters, len(flagged)), n_init=4, random_state=settings.seed)
    labels = kmeans.fit_predict(embedding.astype(np.float64))
    mine_cluster = int(max(len(model.centres), scored.cluster.max() + 1)) + labels
    cluster = scored.cluster.copy()
    cluster[flagged] = mine_cluster
    jobs = jobs_under(settings, mine, METHOD, mine_cluster, env, Path(out_dir), pool_scaling)
    results = list(run_jobs(run_job, jobs, executor))
    new_w = clustered_gail_weights(mine, mine_cluster, results, scorer.score_kind)
    _, traj = demos.transition_index()
    weight = scored.weights.weight.copy()
    weight[np.isin(traj, flagged)] = new_w  # both in trajectory order
    adapted = Scored(Weights.for_demos(demos, weight, cluster), cluster, scored.distance,
                     scored.novelty, scored.far)
    return adapted, Adaptation(len(flagged), sorted(int(k) for k in np.unique(mine_cluster)),
                               sum(r.env_steps for r in results),
                               sum(r.seconds for r in results))
