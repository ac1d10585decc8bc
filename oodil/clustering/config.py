"""Settings of the cluster stage (``cluster`` in params.yaml); defaults are the paper's."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from oodil.params import dataclass_from_section

METHODS = ("contrastive", "kmeans", "none")
CENTRE_INITS = ("kmeans++", "random")
BATCH_SAMPLINGS = ("length", "uniform")


@dataclass(frozen=True)
class ClusterConfig:
    method: str = "contrastive"  # contrastive (paper), kmeans (Appendix C.6), none (one cluster)
    n_clusters: int = 10  # K: Driving 10, MuJoCo 5, Panda 10 (paper)
    sub_length: int = 15  # states per sub-trajectory: Driving 15, MuJoCo and Panda 20
    stride: int = 1  # rows between the states of a sub-trajectory (1 = contiguous)
    hidden: int = 128  # LSTM hidden size (paper)
    batch_size: int = 128  # trajectories per batch, two sub-trajectories each (paper)
    lr: float = 0.01  # Adam (paper)
    lam: float = 0.01  # λ, weight of the clustering term (paper)
    temperature: float = 0.5  # divides the cosine similarities of Eq. 1 (paper: 1, plain cosine)
    pretrain_iters: int = 200  # contrastive-only iterations before the centres exist (paper)
    joint_iters: int = 2000  # iterations of the joint loss (paper)
    batch_sampling: str = "length"  # length (each state counts once) or uniform (per trajectory)
    init_max_windows: int = 5000  # sub-trajectories whose representations seed the centres
    centre_init: str = "kmeans++"  # kmeans++, or random (paper: K random trajectories)
    kmeans_max_windows: int = 20000  # sub-trajectories given to k-means (kmeans method)
    far_quantile: float = 0.99  # training distances below this quantile count as "near"

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"cluster.method must be one of {METHODS}, got '{self.method}'")
        if self.centre_init not in CENTRE_INITS:
            raise ValueError(f"cluster.centre_init must be one of {CENTRE_INITS}, "
                             f"got '{self.centre_init}'")
        if self.batch_sampling not in BATCH_SAMPLINGS:
            raise ValueError(f"cluster.batch_sampling must be one of {BATCH_SAMPLINGS}, "
                             f"got '{self.batch_sampling}'")
        for name in ("n_clusters", "sub_length", "stride", "hidden", "batch_size"):
            if getattr(self, name) < 1:
                raise ValueError(f"cluster.{name} must be >= 1, got {getattr(self, name)}")
        if self.temperature <= 0:
            raise ValueError(f"cluster.temperature must be > 0, got {self.temperature}")

    @classmethod
    def from_params(cls, p: dict) -> ClusterConfig:
        return dataclass_from_section(cls, "cluster", p)

    def to_dict(self) -> dict:
        return asdict(self)
