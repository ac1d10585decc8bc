"""Which label-free signal tells a good checkpoint of a GAIL run from a bad one? (issue 1/4)

    python experiments/checkpoint_signals.py --scenario hopper --demos <validation pool> \
        --weights oracle --seeds 0 1 --steps 3000000 --checkpoints 16 \
        --out docs/experiments/checkpoint_signals_hopper.json

One PPO-GAIL run per (weights, seed) at the scenario's composed settings, holding out 10 % of
the demonstration trajectories as ``imitate.select: least_distinguishable`` does, with a
checkpoint every ``steps / checkpoints`` env steps. At the end every checkpoint is measured:

- ``true_return``, ``true_length``, ``true_success``: the deterministic policy on the
  evaluation seeds (10,000+), true reward, for judging the signals only;
- label-free candidates, on selection seeds (20,000+) that evaluation never uses:
  ``length_det`` / ``length_stoch``: mean episode length of deterministic / stochastic
  rollouts, and ``length_gap``: its distance to the weighted held-out demonstrations' mean
  trajectory length, relative to it; ``auc_train`` (today's rule: gradient-boosted two-sample
  ROC-AUC on the training rollout), ``auc_det`` (the same on the deterministic rollouts),
  ``auc_linear_det`` (a logistic regression on them: a weaker test); ``logit_final_det``: the
  final discriminator's mean logit on them (lower: more demonstration-like);
  ``state_gap_det``: the deterministic rollouts' mean state against the weighted
  demonstrations', in the demonstrations' standard deviations, averaged over dimensions;
  ``state_w1_det``: the per-dimension 1-Wasserstein distance between the two, likewise scaled
  and averaged (neither saturates where a classifier tells every rollout apart).

Run it on a validation pool only. The figures go to docs/experiments/imitators.md.
"""

from __future__ import annotations

import argparse
import json
import time
from contextlib import closing
from pathlib import Path

import numpy as np
import torch
from imitators import validation_run  # experiments/imitators.py: the same pools and weights

from oodil.adversarial.selection import (
    Checkpoints,
    demonstration_length,
    features,
    selection_rule,
    two_sample_auc,
)
from oodil.imitators import imitator_for
from oodil.reporting.tables import format_table
from oodil.runtime.parallel import run_jobs

EVAL_SEED, SELECT_SEED = 10_000, 20_000


def rollouts(act, make_env, episodes: int, seed: int) -> dict:
    """Returns, lengths and (s, s') of ``episodes`` episodes, one per car of a vector env."""
    env = make_env(episodes)
    with closing(env):
        obs, _ = env.reset(seed=seed)
        returns, lengths = np.zeros(episodes), np.zeros(episodes, dtype=np.int64)
        running, success = np.ones(episodes, dtype=bool), np.zeros(episodes, dtype=bool)
        s, s_next = [], []
        while running.any():
            new_obs, reward, terminated, truncated, info = env.step(act(obs))
            s.append(obs[running])
            s_next.append(new_obs[running])
            returns[running] += reward[running]
            lengths[running] += 1
            done = (terminated | truncated) & running
            if "success" in info:
                success[done] = np.asarray(info["success"], dtype=bool)[done]
            running &= ~done
            obs = new_obs
    return {"returns": returns, "lengths": lengths, "success": success,
            "s": np.concatenate(s), "s_next": np.concatenate(s_next)}


def linear_auc(demo: np.ndarray, policy: np.ndarray, seed: int) -> float:
    from sklearn.linear_model import LogisticRegression
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import train_test_split
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    x = np.concatenate([demo, policy])
    y = np.concatenate([np.ones(len(demo)), np.zeros(len(policy))])
    x_fit, x_test, y_fit, y_test = train_test_split(x, y, test_size=0.5, random_state=seed,
                                                    stratify=y)
    clf = make_pipeline(StandardScaler(), LogisticRegression(max_iter=1000))
    clf.fit(x_fit, y_fit)
    return float(roc_auc_score(y_test, clf.predict_proba(x_test)[:, 1]))


def state_gaps(demo: np.ndarray, weight: np.ndarray, policy: np.ndarray) -> tuple[float, float]:
    """(mean gap, 1-Wasserstein gap) of ``policy``'s states against the ``weight``-weighted
    ``demo`` states, per dimension in the demonstrations' standard deviations, averaged."""
    from scipy.stats import wasserstein_distance

    mean = np.average(demo, axis=0, weights=weight)
    std = np.sqrt(np.average((demo - mean) ** 2, axis=0, weights=weight)) + 1e-8
    gap = float(np.mean(np.abs(policy.mean(axis=0) - mean) / std))
    w1 = float(np.mean([wasserstein_distance(policy[:, j], demo[:, j], v_weights=weight)
                        / std[j] for j in range(demo.shape[1])]))
    return gap, w1


def signals_job(args: tuple) -> dict:
    scenario, weighting, demos_path, steps, seed, n_checkpoints, episodes, holdout, extra = args
    run = validation_run(scenario, ["imitate.algorithm=ppo_gail", *extra], weighting,
                         demos_path)
    settings, env, demos, s, s_next, traj, w = (run.settings, run.env, run.demos, run.s,
                                                run.s_next, run.traj, run.weights)
    if holdout:
        rule = selection_rule("least_distinguishable", steps // n_checkpoints,
                              settings.imitate.holdout)
        held = rule.held_out(traj, seed)
        train_w, checkpoints = rule.checkpoints(s, s_next, w, held, steps, seed,
                                                keep_discriminator=True)
    else:  # train on every trajectory; the two-sample tests then judge against them all
        held, train_w = np.ones(len(s), dtype=bool), w
        checkpoints = Checkpoints.from_holdout(s, s_next, w, steps // n_checkpoints, steps,
                                               seed, keep_discriminator=True)
    _, index, lengths = np.unique(traj[held], return_inverse=True, return_counts=True)
    traj_w = np.bincount(index, weights=w[held]) / lengths  # each held trajectory's mean weight
    demo_length = demonstration_length(traj[held], w[held])[0]  # closest_length's reference
    start = time.perf_counter()
    result = imitator_for(settings, "imitate").train(
        env.make, s, s_next, train_w, steps, seed,
        demo_terminal=demos.terminal_transitions(env.max_episode_steps),
        checkpoints=checkpoints)
    seconds = time.perf_counter() - start
    model, disc = result.model, result.discriminator
    points = []
    for i, state in enumerate(checkpoints.states):
        model.policy.load_state_dict(state)
        det = lambda o: model.predict(o, deterministic=True)[0]  # noqa: E731
        stoch = lambda o: model.predict(o, deterministic=False)[0]  # noqa: E731
        true = rollouts(det, env.make, episodes, EVAL_SEED)
        sel = rollouts(det, env.make, episodes, SELECT_SEED)
        sel_stoch = rollouts(stoch, env.make, episodes, SELECT_SEED)
        det_features = features(sel["s"], sel["s_next"])
        with torch.no_grad():
            logit = disc.logits(torch.as_tensor(sel["s"], dtype=torch.float32),
                                torch.as_tensor(sel["s_next"], dtype=torch.float32))
        log_std = state.get("log_std")
        gap, w1 = state_gaps(s[w > 0], w[w > 0], sel["s"])
        points.append({
            "step": checkpoints.steps[i],
            "true_return": round(float(true["returns"].mean()), 1),
            "true_length": float(true["lengths"].mean()),
            "true_success": round(float(true["success"].mean()), 3),
            "length_det": float(sel["lengths"].mean()),
            "length_stoch": float(sel_stoch["lengths"].mean()),
            "length_gap": round(abs(float(sel["lengths"].mean()) - demo_length) / demo_length,
                                4),
            "auc_train": round(two_sample_auc(checkpoints.demo, checkpoints.samples[i],
                                              seed), 4),
            "auc_det": round(two_sample_auc(checkpoints.demo, det_features, seed), 4),
            "auc_linear_det": round(linear_auc(checkpoints.demo, det_features, seed), 4),
            "logit_final_det": round(float(logit.mean()), 3),
            "state_gap_det": round(gap, 4), "state_w1_det": round(w1, 4),
            "log_std_mean": None if log_std is None else round(float(log_std.mean()), 3)})
    return {"weights": weighting, "seed": seed, "holdout": holdout,
            "train_seconds": round(seconds, 1), "demo_length": demo_length,
            "trajectories": {"length": lengths.tolist(),
                             "mean_weight": [round(float(x), 6) for x in traj_w]},
            "points": points}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default="hopper")
    parser.add_argument("--demos", required=True, help="a validation pool with `transferable`")
    parser.add_argument("--weights", nargs="+", default=["oracle"],
                        help="oracle, naive_gail or a transfer stage's weights file (*.parquet) "
                             "of the same pool")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--steps", type=int, default=3_000_000)
    parser.add_argument("--checkpoints", type=int, default=16)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--no-holdout", action="store_true",
                        help="train on every trajectory (the lengths compare against all)")
    parser.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    jobs = [(args.scenario, weighting, args.demos, args.steps, seed, args.checkpoints,
             args.episodes, not args.no_holdout, args.set)
            for seed in args.seeds for weighting in args.weights]
    results = []
    for res in run_jobs(signals_job, jobs, 2):
        results.append(res)
        print(f"{res['weights']} seed {res['seed']}: {res['train_seconds']:.0f} s", flush=True)
        print(format_table(res["points"]), flush=True)
        if args.out is not None:
            args.out.write_text(json.dumps({"scenario": args.scenario, "demos": args.demos,
                                            "overrides": args.set, "runs": results},
                                           indent=1) + "\n")


if __name__ == "__main__":
    main()
