"""Figures of a demonstration pool and of its weights, drawn by the scenarios'
``plot_demos`` and ``plot_weights`` (matplotlib, Agg backend, atomic saves): paths over the
Driving map or the Panda table, and per-source returns and weights for any scenario. Text
is drawn as written (no mathtext: source names come from data)."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from oodil.data.atomic import save_figure
from oodil.data.demos import Demonstrations
from oodil.envs import driving_world as world
from oodil.envs.driving_world import DrivingDynamics

matplotlib.rcParams["text.parse_math"] = False  # text from data drawn as written

MAX_PATHS_PER_GROUP = 80


def _driving_axes(ax: plt.Axes, target: DrivingDynamics) -> None:
    for x_lo, x_hi, y_lo, y_hi in target.obstacles():
        ax.add_patch(Rectangle((x_lo, y_lo), x_hi - x_lo, y_hi - y_lo, color="0.35", zorder=3))
    ax.axhline(world.GOAL_Y, color="tab:green", lw=1.5, ls="--", zorder=2)
    ax.set_xlim(0, world.WIDTH)
    ax.set_ylim(0, world.HEIGHT)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def _subsample(indices: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    if len(indices) <= MAX_PATHS_PER_GROUP:
        return indices
    return np.sort(rng.choice(indices, MAX_PATHS_PER_GROUP, replace=False))


def plot_driving_demos(demos: Demonstrations, target: DrivingDynamics,
                       path: str | os.PathLike) -> None:
    """Demonstration paths coloured by source over the target's obstacles (paper Fig. 3a)."""
    rng = np.random.default_rng(0)
    fig, ax = plt.subplots(figsize=(7, 6))
    _driving_axes(ax, target)
    colours = plt.get_cmap("tab10")
    for k, name in enumerate(dict.fromkeys(demos.source.tolist())):
        idx = _subsample(np.flatnonzero(demos.source == name), rng)
        for j, i in enumerate(idx):
            xy = world.obs_to_xy(demos.trajectory(int(i)))
            ax.plot(xy[:, 0], xy[:, 1], color=colours(k % 10), lw=0.7, alpha=0.6,
                    label=name if j == 0 else None)
    ax.set_title("Demonstrations by source over the target's obstacles (grey)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8, ncol=1)
    save_figure(fig, path)


def plot_panda_demos(demos: Demonstrations, frame: np.ndarray, goal_x: float,
                     path: str | os.PathLike) -> None:
    """A rendered frame of the target arm and the box, and the end-effector paths by source
    from above (x-y) and from the side (x-z); dashed paths are the non-transferable ones."""
    rng = np.random.default_rng(0)
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8),
                             gridspec_kw={"width_ratios": [1.1, 1, 1]})
    axes[0].imshow(frame)
    axes[0].set_axis_off()
    axes[0].set_title("Target arm at home, box at its start")
    colours = plt.get_cmap("tab10")
    for k, name in enumerate(dict.fromkeys(demos.source.tolist())):
        idx = _subsample(np.flatnonzero(demos.source == name), rng)
        for j, i in enumerate(idx):
            traj = demos.trajectory(int(i))
            style = "-" if demos.transferable is None or demos.transferable[i] else "--"
            for ax, col in ((axes[1], 1), (axes[2], 2)):
                ax.plot(traj[:, 0], traj[:, col], style, color=colours(k % 10), lw=0.7,
                        alpha=0.6, label=name if j == 0 and col == 1 else None)
    for ax, label in ((axes[1], "y (m)"), (axes[2], "z (m)")):
        ax.axvline(goal_x, color="tab:green", lw=1.5, ls="--")
        ax.set_xlabel("x (m)")
        ax.set_ylabel(label)
    axes[1].set_title("End-effector paths from above (dashed: not transferable)")
    axes[2].set_title("End-effector paths from the side")
    axes[1].legend(fontsize=8, loc="lower right")
    save_figure(fig, path)


def plot_driving_weights(demos: Demonstrations, traj_weight: dict[str, np.ndarray],
                         target: DrivingDynamics, path: str | os.PathLike) -> None:
    """Demonstration paths coloured by their mean transferability, one panel per method."""
    rng = np.random.default_rng(0)
    n = len(traj_weight)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 5.6 * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    cmap = plt.get_cmap("viridis")
    groups = [np.flatnonzero(demos.source == s) for s in dict.fromkeys(demos.source.tolist())]
    shown = np.concatenate([_subsample(g, rng) for g in groups])
    for ax, (method, w) in zip(axes.flat, traj_weight.items(), strict=False):
        _driving_axes(ax, target)
        hi = float(w.max()) if w.max() > 0 else 1.0
        for i in shown[np.argsort(w[shown])]:  # high weights drawn last, on top
            xy = world.obs_to_xy(demos.trajectory(int(i)))
            ax.plot(xy[:, 0], xy[:, 1], color=cmap(w[i] / hi), lw=0.8, alpha=0.8)
        sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, hi))
        fig.colorbar(sm, ax=ax, fraction=0.04, label="mean weight of the trajectory")
        ax.set_title(f"{method}: transferability of each demonstration")
    save_figure(fig, path, dpi=100)


def plot_source_returns(demos: Demonstrations, path: str | os.PathLike) -> None:
    """MuJoCo pools: each source's demonstration returns on its own dynamics, and the first
    observation entry (torso height without x) over time for a few demonstrations each."""
    names = list(dict.fromkeys(demos.source.tolist()))
    fig, (ax_r, ax_t) = plt.subplots(1, 2, figsize=(11, 4))
    colours = plt.get_cmap("tab10")
    rows, traj = demos.transition_index()
    returns = (np.bincount(traj, weights=demos.reward[rows], minlength=demos.n_trajectories)
               if demos.reward is not None else np.zeros(demos.n_trajectories))
    ax_r.boxplot([returns[demos.source == n] for n in names])
    ax_r.set_xticks(range(1, len(names) + 1), names, rotation=20, fontsize=8)
    ax_r.set_ylabel("return on the source's own dynamics")
    ax_r.set_title("Demonstration returns by source")
    rng = np.random.default_rng(0)
    for k, name in enumerate(names):
        idx = np.flatnonzero(demos.source == name)
        for j, i in enumerate(rng.choice(idx, min(5, len(idx)), replace=False)):
            ax_t.plot(demos.trajectory(int(i))[:, 0], color=colours(k % 10), lw=0.7,
                      alpha=0.7, label=name if j == 0 else None)
    ax_t.set_xlabel("t")
    ax_t.set_ylabel("obs[0]")
    ax_t.set_title("First observation entry over time")
    ax_t.legend(fontsize=8)
    save_figure(fig, path)


def plot_source_weights(demos: Demonstrations, traj_weight: dict[str, np.ndarray],
                        path: str | os.PathLike) -> None:
    """Mean trajectory weight per source for each method (± std over the source's
    trajectories); transferable sources are hatched. Any scenario, no map needed."""
    names = list(dict.fromkeys(demos.source.tolist()))
    methods = list(traj_weight)
    width = 0.8 / max(1, len(methods))
    fig, ax = plt.subplots(figsize=(max(6, 1.6 * len(names)), 4))
    for j, method in enumerate(methods):
        w = traj_weight[method]
        for i, name in enumerate(names):
            m = demos.source == name
            transferable = demos.transferable is not None and bool(demos.transferable[m].mean()
                                                                   > 0.5)
            ax.bar(i + (j - (len(methods) - 1) / 2) * width, w[m].mean(), width,
                   yerr=w[m].std(), color=plt.get_cmap("tab10")(j % 10),
                   hatch="//" if transferable else None, edgecolor="black", lw=0.5,
                   label=method if i == 0 else None)
    ax.set_xticks(range(len(names)), names, rotation=15, fontsize=8)
    ax.set_ylabel("mean trajectory weight")
    ax.set_title("Transferability by source (hatched: transferable)")
    ax.legend(fontsize=8)
    save_figure(fig, path)
