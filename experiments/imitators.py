"""Which imitator reaches its demonstrators, in env steps and in seconds? (issue 1/4)

    python experiments/imitators.py --scenario hopper --demos <validation pool>.parquet \
        --arms ppo_gail dac --weights oracle naive_gail --seeds 0 1 [--steps 1000000] \
        [--out docs/experiments/imitators_hopper.json]
    python experiments/imitators.py --plot docs/experiments/imitators_hopper.json [more.json]
        docs/figures/imitators_hopper.png

Every arm is the final stage's job (``ImitateJob``, as ``stages/imitate.py`` makes it) on a
validation pool, with ``oracle`` weights (the ``transferable`` label) or ``naive_gail``'s
(all 1), at the scenario's composed settings with the arm's overrides on top. Its learning
curve is the true return (and success) of the deterministic policy on fixed evaluation seeds
at ``--points`` points, each with the training seconds so far (evaluations excluded): score
against env steps and against wall-clock; ``kept`` is the return of the policy the final
stage keeps under the arm's ``imitate.select`` (on Driving also its success per start band,
``experiments/driving_bands.py``, 150 episodes). ``--runs ARM:WEIGHTS:SEED[:STEPS] ...`` runs
a list instead of every arm x weights x seed (STEPS: that run's budget, so two budgets of one
arm run side by side in one invocation). Jobs run two side by side, one core each, so a
PPO-GAIL arm and a DAC arm are timed under the same sharing. Run it on a validation pool
(docs/protocol.md), never on a pool that is reported.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from driving_bands import band_success  # experiments/driving_bands.py

from oodil.adversarial.selection import selection_rule
from oodil.config.compose import compose
from oodil.config.settings import Settings
from oodil.data import read_demos, read_weights
from oodil.imitators import imitator_for, load_policy
from oodil.policy.evaluation import evaluate_policy
from oodil.policy.imitation import ImitateJob, aligned_transitions, run_imitate_job
from oodil.reporting.tables import format_table
from oodil.runtime.parallel import run_jobs
from oodil.scenarios import target_env

WEIGHTS = ("oracle", "naive_gail")
BAND_EPISODES, BAND_SEED = 150, 12345  # Driving's kept policy, per start band (driving_bands)
LAST = "imitate.select=last"  # the arms that keep the last policy say so, whatever the scenario
ARMS = {  # name -> overrides on the scenario's composed settings; ppo_gail_dac_recipe: PPO-GAIL
    # with what the anchors report matters (gradient penalty, absorbing ends, 8 D steps)
    "ppo_gail": ["imitate.algorithm=ppo_gail", LAST],
    "ppo_gail_dac_recipe": ["imitate.algorithm=ppo_gail", "gail.disc_grad_penalty=10",
                            "gail.terminal=absorbing", "gail.disc_updates=8", LAST],
    "ppo_gail_select": ["imitate.algorithm=ppo_gail", "imitate.select=least_distinguishable",
                        "imitate.checkpoint_every=375000"],
    "ppo_gail_length": ["imitate.algorithm=ppo_gail", "imitate.select=closest_length",
                        "imitate.checkpoint_every=187500"],
    "ppo_gail_states": ["imitate.algorithm=ppo_gail", "imitate.select=closest_states",
                        "imitate.checkpoint_every=187500"],
    "ppo_gail_ends": ["imitate.algorithm=ppo_gail", "imitate.select=closest_ends",
                      "imitate.checkpoint_every=187500"],
    "dac": ["imitate.algorithm=dac", LAST],
    "dac_128": ["imitate.algorithm=dac", "dac.generator.policy_hidden=[128,128]",
                "dac.discriminator.hidden=[128,128]", LAST],
    "dac_128_positive": ["imitate.algorithm=dac", "dac.generator.policy_hidden=[128,128]",
                         "dac.discriminator.hidden=[128,128]",
                         "dac.discriminator.reward=positive", LAST],
}


@dataclass(frozen=True)
class ValidationRun:
    """A scenario's composed settings and target, and a validation pool's transitions with
    one method's weights: ``oracle`` (the ``transferable`` label), ``naive_gail`` (all 1) or
    a weights file (``*.parquet``: a transfer stage's, on the same pool)."""

    settings: Settings
    env: object
    demos: object
    s: np.ndarray
    s_next: np.ndarray
    traj: np.ndarray  # per transition: its trajectory
    weights: np.ndarray


def validation_run(scenario: str, overrides: list[str], weighting: str,
                   demos_path: str) -> ValidationRun:
    params = compose([f"scenario={scenario}", *overrides])
    demos = read_demos(demos_path)
    s, s_next = demos.transitions()
    _, traj = demos.transition_index()
    if weighting.endswith(".parquet"):
        w = aligned_transitions(demos, read_weights(weighting))[2]
    else:
        w = (demos.transferable[traj].astype(np.float64) if weighting == "oracle"
             else np.ones(len(s)))
    return ValidationRun(Settings.from_params(params), target_env(params), demos, s, s_next,
                         traj, w)


def arm_job(args: tuple) -> dict:
    scenario, arm, weighting, demos_path, steps, seed, points, episodes, extra = args
    run = validation_run(scenario, [*ARMS[arm], *extra], weighting, demos_path)
    settings, env, demos, s, s_next, traj, w = (run.settings, run.env, run.demos, run.s,
                                                run.s_next, run.traj, run.weights)
    p = settings.imitate
    rule = selection_rule(p.select, p.checkpoint_every, p.holdout)
    with tempfile.TemporaryDirectory() as scratch:
        start = time.perf_counter()
        out = Path(scratch) / "policy.zip"
        result = run_imitate_job(ImitateJob(
            method=weighting, seed=seed, s=s, s_next=s_next, weights=w, env=env,
            imitator=imitator_for(settings, "imitate"), steps=steps,
            eval_every=steps // points, eval_episodes=episodes, eval_seed=10_000,
            out_path=str(out), terminal=demos.terminal_transitions(env.max_episode_steps),
            holdout=rule.held_out(traj, seed), selection=rule, traj=traj))
        wall = time.perf_counter() - start
        kept = evaluate_policy(out, env.make, episodes, 10_000).summary()  # what it keeps
        bands = (band_success(load_policy(out), env.make, BAND_EPISODES, BAND_SEED)
                 if scenario == "driving" else None)
    return {"arm": arm, "weights": weighting, "seed": seed, "env_steps": result.env_steps,
            "train_seconds": round(result.seconds, 1), "wall_seconds": round(wall, 1),
            "kept": {"return_mean": kept["return_mean"], "success_rate": kept["success_rate"],
                     "selection": result.selection,
                     **({} if bands is None else {"bands": bands})},
            "curve": [{k: row[k] for k in ("step", "seconds", "return_mean", "success_rate")}
                      for row in result.curve]}


def plot(sources: list[Path], figure: Path) -> None:
    """Return against env steps and against training seconds, one line per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [r for src in sources for r in json.loads(src.read_text())["runs"]]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    colours: dict[str, str] = {}
    for r in runs:
        key = f"{r['arm']} ({r['weights']})"
        colour = colours.setdefault(key, f"C{len(colours)}")
        steps = [p["step"] for p in r["curve"]]
        seconds = [p["seconds"] / 60 for p in r["curve"]]
        score = [p["return_mean"] for p in r["curve"]]
        label = key if r["seed"] == min(q["seed"] for q in runs if q["arm"] == r["arm"]
                                        and q["weights"] == r["weights"]) else None
        axes[0].plot(steps, score, color=colour, label=label)
        axes[1].plot(seconds, score, color=colour)
        selection = (r.get("kept") or {}).get("selection")
        if selection:  # the policy imitate.select kept, at its step, scored as evaluated
            axes[0].plot(selection["kept_step"], r["kept"]["return_mean"], "o", color=colour,
                         markerfacecolor="none")
    axes[0].set_xlabel("env steps")
    axes[1].set_xlabel("training minutes on one core")
    axes[0].set_ylabel("true return (deterministic, evaluation seeds)")
    axes[0].plot([], [], "o", color="grey", markerfacecolor="none", label="kept by select")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=110)
    print(f"-> {figure}")


def parse_run(text: str, steps: dict[str, int], parser: argparse.ArgumentParser
              ) -> tuple[str, str, int, int]:
    """``ARM:WEIGHTS:SEED[:STEPS]`` as (arm, weights, seed, steps); without STEPS, the arm's
    ``--steps``."""
    parts = text.split(":")
    if len(parts) not in (3, 4) or parts[0] not in ARMS or parts[1] not in WEIGHTS:
        parser.error(f"--runs {text!r}: expected ARM:WEIGHTS:SEED[:STEPS] with ARM one of "
                     f"{', '.join(ARMS)} and WEIGHTS one of {', '.join(WEIGHTS)}")
    if len(parts) == 3 and parts[0] not in steps:
        parser.error(f"--runs {text!r}: no STEPS and {parts[0]} is not among --arms")
    try:
        seed, budget = int(parts[2]), int(parts[3]) if len(parts) == 4 else steps[parts[0]]
    except ValueError:
        parser.error(f"--runs {text!r}: SEED and STEPS are whole numbers")
    return parts[0], parts[1], seed, budget


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--plot", nargs="+", type=Path, default=None, metavar="PATH",
                        help="draw the JSON files given (the last path: the PNG) and stop")
    parser.add_argument("--scenario", default="hopper")
    parser.add_argument("--demos", help="a validation pool with `transferable`")
    parser.add_argument("--arms", nargs="+", default=["ppo_gail", "dac"], choices=list(ARMS))
    parser.add_argument("--weights", nargs="+", default=["oracle"],
                        choices=WEIGHTS)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--runs", nargs="+", default=None, metavar="ARM:WEIGHTS:SEED[:STEPS]",
                        help="these runs instead of every arm x weights x seed")
    parser.add_argument("--steps", type=int, nargs="+", default=[1_000_000],
                        help="env steps per arm (one, or one per arm)")
    parser.add_argument("--points", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                        help="settings over every arm's, e.g. dac.generator.n_envs=8")
    parser.add_argument("--out", type=Path, default=None, help="JSON of every curve")
    args = parser.parse_args()
    if args.plot:
        plot(args.plot[:-1], args.plot[-1])
        return
    if args.demos is None:
        parser.error("--demos is required to run arms")
    steps = dict(zip(args.arms, args.steps * len(args.arms) if len(args.steps) == 1
                     else args.steps, strict=True))
    runs = ([parse_run(r, steps, parser) for r in args.runs] if args.runs else
            [(arm, weighting, seed, steps[arm]) for seed in args.seeds
             for weighting in args.weights for arm in args.arms])
    jobs = [(args.scenario, arm, weighting, args.demos, budget, seed, args.points,
             args.episodes, args.set) for arm, weighting, seed, budget in runs]
    results = []
    for res in run_jobs(arm_job, jobs, 2):
        results.append(res)
        last = res["curve"][-1]
        print(f"{res['arm']} {res['weights']} seed {res['seed']}: return "
              f"{last['return_mean']:.0f} after {res['env_steps']} steps (kept policy "
              f"{res['kept']['return_mean']:.0f}), "
              f"{res['train_seconds']:.0f} s", flush=True)
        if args.out is not None:
            args.out.write_text(json.dumps({"scenario": args.scenario, "demos": args.demos,
                                            "overrides": args.set, "runs": results},
                                           indent=1) + "\n")
    rows = [{"arm": r["arm"], "weights": r["weights"], "seed": r["seed"],
             **{f"{p['step'] // 1000}k": round(p["return_mean"]) for p in r["curve"][1:]},
             "kept": round(r["kept"]["return_mean"]) if "kept" in r else None,
             "train s": r["train_seconds"]}
            for r in sorted(results, key=lambda r: (r["arm"], r["weights"], r["seed"]))]
    columns = list(dict.fromkeys(k for row in rows for k in row))  # budgets may differ
    print(format_table(rows, columns))


if __name__ == "__main__":
    main()
