"""One GAIL per cluster in the target env, D_k read as the weight (§4.2): ``ours`` on the
cluster stage's clusters, ``ours_no_cluster`` on all demonstrations at once (K = 1) and
``kmeans`` on k-means clusters of sub-trajectories (Appendix C.6). The GAIL jobs and the rule
that turns D_k into weights are ``oodil.weighting.transfer``'s."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from oodil.clustering import ClusterModel, fit_clusters
from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.weighting.method import Role, WeightRun
from oodil.weighting.scoring import CLUSTER_STAGE_MODEL, save_scorer_spec
from oodil.weighting.transfer import clustered_gail_weights, jobs_under


@dataclass(frozen=True)
class ClusteredGail:
    """One GAIL per cluster, D_k read as the weight."""

    name: str
    description: str
    clustering: str  # "stage": the cluster stage's clusters; else ClusterConfig.method
    role: Role = ""
    paper_name: str = ""
    needs: tuple[str, ...] = ()

    def check(self, demos: Demonstrations) -> None:
        pass

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list:
        s = run.settings
        model: ClusterModel | None = None
        if self.clustering == "stage":
            labels = np.asarray(run.cluster_labels, dtype=np.int32)
        else:
            model, assignment = fit_clusters(run.demos, replace(s.cluster,
                                                                method=self.clustering), s.seed)
            labels = assignment.cluster.astype(np.int32)
        run.groups[self.name] = labels
        out = run.models_dir / self.name
        out.mkdir(parents=True, exist_ok=True)
        if model is not None:
            model.save(out / "clustering")
        save_scorer_spec(out, CLUSTER_STAGE_MODEL if model is None else "clustering",
                         s.transfer_score)
        return jobs_under(s, run.demos, self.name, labels, run.target, out)

    def assemble(self, run: WeightRun, results: list) -> Weights:
        return clustered_weights(run.demos, run.groups[self.name], results,
                                 run.settings.transfer_score)


def clustered_weights(demos: Demonstrations, traj_cluster: np.ndarray, results: list,
                      score: str = "transition") -> Weights:
    """A clustered GAIL's weights file from its per-cluster results."""
    return Weights.for_demos(demos, clustered_gail_weights(demos, traj_cluster, results, score),
                             np.asarray(traj_cluster, dtype=np.int32))


METHODS = (
    ClusteredGail("ours", "the cluster stage's assignments, one GAIL per cluster", "stage",
                  role="proposed", paper_name="Ours"),
    ClusteredGail("ours_no_cluster", "one GAIL over all demonstrations (K = 1)", "none"),
    ClusteredGail("kmeans", "k-means on sub-trajectories (Appendix C.6), one GAIL per cluster",
                  "kmeans"),
)
