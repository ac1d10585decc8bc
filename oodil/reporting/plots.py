"""The pipeline's figures of clusters, learning curves and reports (matplotlib, Agg backend,
atomic saves). A scenario's figures of its pool and weights: ``oodil.scenarios.figures``."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from oodil.data.atomic import save_figure

matplotlib.rcParams["text.parse_math"] = False  # text from data drawn as written


def plot_clusters(embedding: np.ndarray, source: np.ndarray, cluster: np.ndarray,
                  path: str | os.PathLike) -> None:
    """2-D PCA of the trajectory representations, coloured by source and by cluster (Fig. 1b)."""
    from sklearn.decomposition import PCA

    if embedding.shape[1] >= 2 and len(embedding) >= 2:
        xy = PCA(n_components=2, random_state=0).fit_transform(embedding)
    else:
        xy = np.column_stack([embedding[:, 0] if embedding.shape[1] else np.zeros(len(source)),
                              np.zeros(len(source))])
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    colours = plt.get_cmap("tab10")
    for ax, labels, title in ((axes[0], source, "by source"), (axes[1], cluster, "by cluster")):
        for k, name in enumerate(dict.fromkeys(np.asarray(labels).tolist())):
            m = labels == name
            ax.scatter(xy[m, 0], xy[m, 1], s=8, alpha=0.6, color=colours(k % 10),
                       label=f"{name} ({int(m.sum())})")
        ax.set_title(f"Trajectory representations {title}")
        ax.set_xlabel("PC 1")
        ax.set_ylabel("PC 2")
        ax.legend(fontsize=7, markerscale=2, loc="best")
    save_figure(fig, path)


def plot_learning_curves(curves: dict[str, list[dict]], path: str | os.PathLike) -> None:
    """Evaluation return (and success rate, where the task has one) against environment steps,
    mean ± std over seeds."""
    has_success = any(r.get("success_rate") not in (None, "") for rows in curves.values()
                      for r in rows)
    fig, axes = plt.subplots(1, 2 if has_success else 1, figsize=(12 if has_success else 7, 4.5),
                             squeeze=False)
    axes = axes[0]
    keys = ("return", "success") if has_success else ("return",)
    for k, (method, rows) in enumerate(curves.items()):
        if not rows:
            continue
        step = np.array([r["step"] for r in rows], dtype=float)
        for ax, key in zip(axes, keys, strict=True):
            mean = np.array([r[f"{key}_mean" if key == "return" else "success_rate"]
                             for r in rows], dtype=float)
            std = np.array([r[f"{key}_std"] for r in rows], dtype=float)
            colour = plt.get_cmap("tab10")(k % 10)
            ax.plot(step, mean, color=colour, label=method)
            ax.fill_between(step, mean - std, mean + std, color=colour, alpha=0.2)
    axes[0].set_ylabel("return on the target (true reward)")
    if has_success:
        axes[1].set_ylabel("success rate on the target")
    for ax in axes:
        ax.set_xlabel("environment steps of the final imitation")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    save_figure(fig, path)


def plot_report(rows: list[dict], path: str | os.PathLike, proposed: str) -> None:
    """Interval plot: one row of panels per (scenario, composition), return and success rate
    side by side; each method's IQM over replicates with its 95 % bootstrap interval
    (``proposed`` on top), and the paper's mean as a black tick where it exists."""
    cells = list(dict.fromkeys((r["scenario"], r["composition"]) for r in rows))
    metrics = [m for m in ("return", "success") if any(r[f"{m}_iqm"] is not None for r in rows)]
    fig, axes = plt.subplots(len(cells), len(metrics), squeeze=False,
                             figsize=(5 * len(metrics), 0.4 + 0.45 * max(
                                 sum(1 for r in rows if (r["scenario"], r["composition"]) == c)
                                 for c in cells) * len(cells) + 0.8 * len(cells)))
    for row_axes, (scenario, comp) in zip(axes, cells, strict=True):
        mine = sorted((r for r in rows if (r["scenario"], r["composition"]) == (scenario, comp)),
                      key=lambda r: r["method"] != proposed)
        for ax, metric in zip(row_axes, metrics, strict=True):
            for y, r in enumerate(mine):
                if r[f"{metric}_iqm"] is None:
                    continue
                low, high = r[f"{metric}_ci_low"], r[f"{metric}_ci_high"]
                ax.plot([low, high], [y, y], color=f"C{y}", lw=6, alpha=0.5,
                        solid_capstyle="butt")
                ax.plot([r[f"{metric}_iqm"]], [y], "o", color=f"C{y}")
                if metric == "return" and r["paper_mean"] is not None:
                    ax.plot([r["paper_mean"]], [y], "k|", ms=14, mew=2)
            ax.set_yticks(range(len(mine)), [f"{r['method']} (n={r['n']})" for r in mine])
            ax.set_ylim(-0.7, len(mine) - 0.3)
            ax.invert_yaxis()
            ax.set_xlabel(f"{metric} on the target: IQM, 95 % CI"
                          + (" (| paper)" if metric == "return" and any(
                              r["paper_mean"] is not None for r in mine) else ""))
            ax.set_title(f"{scenario} {comp}", fontsize=9)
            ax.grid(axis="x", alpha=0.3)
    save_figure(fig, path)
