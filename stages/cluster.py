"""DVC stage `cluster`: group the demonstrations by mode (contrastive LSTM, k-means or none)."""

import time

import numpy as np
from tqdm import tqdm

from oodil.clustering import fit_clusters
from oodil.clustering.report import cluster_metrics
from oodil.config.settings import load_settings
from oodil.data import read_demos, write_json
from oodil.data.assignments import Assignments, write_assignments
from oodil.reporting.plots import plot_clusters
from oodil.runtime import paths
from oodil.runtime.stage import run_stage


def main() -> None:
    settings = load_settings()
    cfg = settings.cluster
    demos = read_demos(paths.DEMOS, min_length=cfg.sub_length)
    iterations = cfg.pretrain_iters + cfg.joint_iters if cfg.method == "contrastive" else 0
    start = time.perf_counter()
    with tqdm(total=iterations, desc=f"cluster ({cfg.method})", unit="it", mininterval=1.0,
              disable=iterations == 0) as bar:
        def progress(it: int, losses: dict) -> None:
            bar.update(1)
            if it % 50 == 0:
                bar.set_postfix({k: f"{v:.3f}" for k, v in losses.items()}, refresh=False)

        model, assignment = fit_clusters(demos, cfg, seed=settings.seed, progress=progress)
    seconds = time.perf_counter() - start
    far = assignment.distance > model.far_threshold
    write_assignments(paths.ASSIGNMENTS, Assignments(
        traj_id=demos.traj_id, cluster=assignment.cluster, distance=assignment.distance,
        far=far, source=demos.source))
    model.save(paths.CLUSTER_MODEL)
    metrics = cluster_metrics(demos, assignment, model)
    write_json(paths.METRICS / "cluster.json", metrics)
    write_json(paths.timing_file("cluster"), {
        "wall_clock_s": round(seconds, 2),
        "iterations_per_s": round(iterations / seconds, 1) if iterations else None})
    plot_clusters(assignment.embedding, demos.source, assignment.cluster,
                  paths.PLOTS / "clusters.png")
    print(f"cluster: {metrics['non_empty_clusters']} non-empty clusters, source purity "
          f"{metrics['purity_source']}, NMI {metrics['nmi_source']}, "
          f"transferable purity {metrics.get('purity_transferable', np.nan)} "
          f"in {seconds:.1f} s")


if __name__ == "__main__":
    run_stage(main)
