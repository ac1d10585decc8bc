"""DVC stage `experts@<source>`: the demonstrator of one source, evaluated on its own dynamics.

MuJoCo: TRPO on the source's true reward, saved with its normaliser. Driving and Panda: the
handmade rule (nothing to train), evaluated the same way so every source's demonstrator is on
record.
"""

import sys
import time

from oodil import scenarios
from oodil.data import atomic_path, write_json
from oodil.experts import (
    Expert,
    ExpertConfig,
    return_summary,
    rollout_demos,
    save_expert,
    train_expert,
)
from oodil.params import load_params, run_stage
from oodil.progress import step_printer
from oodil.scenarios import panda
from oodil.scenarios.driving import DrivingScenario, evaluate_rule

EVAL_SEED = 900_000  # evaluation episodes use seeds apart from the demonstrations'


def main() -> None:
    if len(sys.argv) != 2:
        raise ValueError("usage: python stages/experts.py <source name>")
    name = sys.argv[1]
    params = load_params()
    scenario = scenarios.build(params)
    source = scenario.source(name)
    cfg = ExpertConfig.from_params(params["experts"])
    seed = int(params["seed"])
    start = time.perf_counter()
    with atomic_path(scenarios.EXPERTS_DIR / name) as out:
        out.mkdir(parents=True)
        if isinstance(scenario, DrivingScenario):
            info = {"source": name, "kind": "rule", **source.dynamics.to_dict(),
                    **source.demonstrator.to_dict(),
                    "evaluation": evaluate_rule(source, cfg.eval_episodes, EVAL_SEED + seed)}
        elif isinstance(scenario, panda.PandaScenario):
            info = {"source": name, "kind": "rule", **source.dynamics,
                    "evaluation": panda.evaluate_rule(source, cfg.eval_episodes,
                                                      EVAL_SEED + seed,
                                                      scenario.max_episode_steps)}
        else:
            report = step_printer(f"experts {name}", cfg.steps, every=0.1)
            if source.expert_seed is not None:
                seed = source.expert_seed
            model, norm = train_expert(scenario.scenario, source.dynamics, cfg, seed,
                                       progress=lambda n: report(n, {}))
            save_expert(out, model, norm)
            demos, returns = rollout_demos(Expert(out), scenario.scenario, source.dynamics,
                                           cfg.eval_episodes, EVAL_SEED + seed, name,
                                           steps=int(params[scenario.scenario]["max_episode_steps"]))
            info = {"source": name, "kind": "trpo", **source.dynamics, "seed": seed,
                    "env_steps": cfg.steps,
                    "seconds": round(time.perf_counter() - start, 1),
                    "evaluation": return_summary(returns, demos.lengths - 1)}
        write_json(out / "expert.json", info)
    ev = info["evaluation"]
    print(f"experts {name}: return {ev['return_mean']:.1f} ± {ev['return_std']:.1f} over "
          f"{ev['episodes']} episodes on its own dynamics "
          f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    run_stage(main)
