"""DVC stage `finetune`: score extra demonstrations with the trained models (no re-clustering,
no new transfer GAILs) and fine-tune the final policies on old + new, sampled ∝ weight, keeping
the checkpoint ``imitate.select`` chooses (its held-out share drawn from old and new alike)."""

import time

import numpy as np

from oodil.adversarial.selection import selection_rule
from oodil.config.settings import load_settings
from oodil.data import atomic_path, read_demos, read_weights, write_json
from oodil.data.digest import content_sha256
from oodil.imitators import imitator_for
from oodil.policy.evaluation import evaluate_policy, evaluation_seed
from oodil.policy.imitation import ImitateJob, aligned_transitions, discriminator_path
from oodil.reporting.statistics import roc_auc
from oodil.runtime import paths, provenance
from oodil.runtime.job_cache import JobCache
from oodil.runtime.jobs import run_job
from oodil.runtime.parallel import run_jobs
from oodil.runtime.stage import run_stage
from oodil.scenarios import target_env
from oodil.weighting.adaptation import adapt
from oodil.weighting.method import WeightSettings
from oodil.weighting.scoring import Scorer


def main() -> None:
    settings = load_settings()
    p = settings.finetune
    if not p.path:
        with atomic_path(paths.FINETUNE) as out:
            out.mkdir()
            (out / "NOTHING_TO_DO").write_text("finetune.path is null: no extra demonstrations\n")
        write_json(paths.METRICS / "finetune.json", {"path": None})
        print("finetune: finetune.path is null, nothing to score")
        return
    method = p.method
    provenance.check(settings.params, "transfer", "imitate")
    eval_seed = evaluation_seed(replicate=settings.seed, evaluate_seed=settings.evaluate.seed)
    old = read_demos(paths.DEMOS)
    scorer = Scorer.load(paths.MODELS, method, pool=old)
    new = read_demos(p.path, obs_dim=scorer.obs_dim)
    start = time.perf_counter()
    scored = scorer.score(new)
    score_s = time.perf_counter() - start
    known = new.transferable is not None and 0 < new.transferable.mean() < 1
    roc_scored = roc_auc(scored.trajectory_weights, new.transferable) if known else None
    env = target_env(settings.params)
    adaptation = None
    s_old, n_old, w_old = aligned_transitions(old, read_weights(paths.weights_file(method)))
    s_new, n_new = new.transitions()
    s = np.concatenate([s_old, s_new])
    s_next = np.concatenate([n_old, n_new])
    terminal = np.concatenate([old.terminal_transitions(env.max_episode_steps),
                               new.terminal_transitions(env.max_episode_steps)])
    seeds = settings.imitate.seeds
    rule = selection_rule(settings.imitate.select, settings.imitate.checkpoint_every,
                          settings.imitate.holdout)
    traj = np.concatenate([old.transition_index()[1],
                           old.n_trajectories + new.transition_index()[1]])

    def trained(seed: int) -> str:
        return str(paths.policy_file(method, seed))

    def returns(path: str) -> dict:
        return evaluate_policy(path, env.make, settings.evaluate.episodes,
                               eval_seed).summary()

    with atomic_path(paths.FINETUNE) as out:
        out.mkdir()
        if p.adapt:  # the new clusters' GAILs land in data/finetune/adapted/cluster_<k>
            scored, adaptation = adapt(scorer, new, scored, env,
                                       WeightSettings.from_settings(settings), out / "adapted",
                                       settings.executor, p.new_clusters)
        w = np.concatenate([w_old, scored.weights.weight.astype(np.float64)])
        scored.write(out / "weights_new.parquet")
        jobs = [ImitateJob(method=method, seed=seed, s=s, s_next=s_next, weights=w, env=env,
                           imitator=imitator_for(settings, "imitate"), steps=p.steps,
                           eval_every=0, eval_episodes=0, eval_seed=0,
                           out_path=str(paths.policy_file(method, seed, out / "policy")),
                           init_policy=trained(seed),
                           init_discriminator=str(discriminator_path(trained(seed))),
                           terminal=terminal, holdout=rule.held_out(traj, seed), selection=rule,
                           traj=traj)
                for seed in seeds]
        print(f"finetune: {new.n_trajectories} new trajectories scored in {score_s:.2f} s; "
              f"fine-tuning {len(jobs)} policies x {p.steps} steps", flush=True)
        cache = JobCache("finetune")
        results = list(run_jobs(run_job, jobs, settings.executor, cache))
        kept = {r.seed: r.selection for r in results}  # imitate.select's record, or None
        per_seed = [{"seed": seed, "before": returns(trained(seed)),
                     "after": returns(str(paths.policy_file(method, seed, out / "policy"))),
                     "selection": kept[seed]}
                    for seed in seeds]
    traj_w = scored.trajectory_weights
    metrics = {
        "path": p.path, "sha256": content_sha256(p.path),
        "method": method, "new_trajectories": new.n_trajectories,
        "new_transitions": new.n_transitions, "far": int(scored.far.sum()),
        "score_seconds": round(score_s, 3),
        "share_of_sampling_new": round(float(w[len(w_old):].sum() / w.sum()), 4),
        "roc_auc_new_scored": None if roc_scored is None else round(roc_scored, 4),
        "roc_auc_new": (round(roc_auc(traj_w, new.transferable), 4) if known else None),
        "adaptation": None if adaptation is None else adaptation.to_dict(),
        "steps_per_seed": p.steps,
        "seconds": round(sum(r.seconds for r in results), 2),
        "return_before": round(float(np.mean([r["before"]["return_mean"] for r in per_seed])), 2),
        "return_after": round(float(np.mean([r["after"]["return_mean"] for r in per_seed])), 2),
        "per_seed": per_seed}
    write_json(paths.METRICS / "finetune.json", metrics)
    cache.clear()
    print(f"finetune: return {metrics['return_before']:.1f} before, "
          f"{metrics['return_after']:.1f} after; new demos' ROC-AUC {metrics['roc_auc_new']} "
          f"({metrics['roc_auc_new_scored']} before adapting), {metrics['far']} far")


if __name__ == "__main__":
    run_stage(main)
