"""DVC stage `cluster`: group the demonstrations by mode (contrastive LSTM, k-means or none)."""

import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from oodil.clustering import ClusterConfig, fit_clusters
from oodil.clustering.report import cluster_metrics
from oodil.data import read_demos, write_json
from oodil.data.assignments import Assignments, write_assignments
from oodil.params import load_params
from oodil.plots import plot_clusters
from oodil.stage import run_stage


def main() -> None:
    params = load_params()
    cfg = ClusterConfig.from_params(params["cluster"])
    demos = read_demos("data/demos/demos.parquet", min_length=cfg.sub_length)
    iterations = cfg.pretrain_iters + cfg.joint_iters if cfg.method == "contrastive" else 0
    start = time.perf_counter()
    with tqdm(total=iterations, desc=f"cluster ({cfg.method})", unit="it", mininterval=1.0,
              disable=iterations == 0) as bar:
        def progress(it: int, losses: dict) -> None:
            bar.update(1)
            if it % 50 == 0:
                bar.set_postfix({k: f"{v:.3f}" for k, v in losses.items()}, refresh=False)

        model, assignment = fit_clusters(demos, cfg, seed=int(params["seed"]), progress=progress)
    seconds = time.perf_counter() - start
    far = assignment.distance > model.far_threshold
    write_assignments("data/clusters/assignments.parquet", Assignments(
        traj_id=demos.traj_id, cluster=assignment.cluster, distance=assignment.distance,
        far=far, source=demos.source))
    model.save("data/models/cluster")
    metrics = cluster_metrics(demos, assignment, model, seconds)
    write_json("data/metrics/cluster.json", metrics)
    plot_clusters(assignment.embedding, demos.source, assignment.cluster,
                  Path("data/plots/clusters.png"))
    print(f"cluster: {metrics['non_empty_clusters']} non-empty clusters, source purity "
          f"{metrics['purity_source']}, NMI {metrics['nmi_source']}, "
          f"transferable purity {metrics.get('purity_transferable', np.nan)} "
          f"in {seconds:.1f} s")


if __name__ == "__main__":
    run_stage(main)
