"""Can a Driving pool rank weighting methods? The final GAIL on uniform weights (naive_gail)
against weights equal to the ``transferable`` label (oracle), on one pool seed.

    python experiments/pool_design_probe.py --pool mixed --seed 101 [--final-seeds 0,1]

Generates the pool (``driving_pool=<pool> seed=<seed>``), trains the final GAIL (the default
recipe and budget) on each kind of weights per final seed, two jobs at a time, and prints the
success on 100 of the evaluate stage's episodes. A pool where oracle - naive_gail is small
leaves nothing for any weighting method to win. The labels are read for the design only: the
pool is designed on a seed the reported replicates do not use.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import torch

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from oodil.adversarial.gail import train_gail  # noqa: E402
from oodil.config.compose import compose  # noqa: E402
from oodil.config.settings import GAILConfig  # noqa: E402
from oodil.policy.evaluation import evaluate, evaluation_seed  # noqa: E402
from oodil.scenarios import build, target_env  # noqa: E402


def final_success(args: tuple[list[str], str, int]) -> tuple[str, int, float]:
    overrides, weights, seed = args
    torch.set_num_threads(1)
    params = compose(overrides)
    demos, _ = build(params).generate(int(params["seed"]))
    rows, traj = demos.transition_index()
    s, s_next = demos.transitions(rows)
    w = None if weights == "naive_gail" else demos.transferable[traj].astype(np.float64)
    env = target_env(params)
    result = train_gail(env.make, s, s_next, w, GAILConfig.from_params(params["gail"]),
                        int(params["imitate"]["steps"]), seed)
    eval_seed = evaluation_seed(replicate=params["seed"],
                                evaluate_seed=params["evaluate"]["seed"])
    summary = evaluate(lambda o: result.model.predict(o, deterministic=True)[0], env.make, 100,
                       eval_seed).summary()
    return weights, seed, float(summary["success_rate"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pool", default="mixed", help="conf/driving_pool/<name>.yaml")
    parser.add_argument("--seed", type=int, required=True, help="the design pool's seed")
    parser.add_argument("--final-seeds", default="0,1")
    args = parser.parse_args()
    overrides = ["scenario=driving", f"driving_pool={args.pool}", f"seed={args.seed}"]
    seeds = [int(x) for x in args.final_seeds.split(",")]
    tasks = [(overrides, w, seed) for seed in seeds for w in ("naive_gail", "oracle")]
    with ProcessPoolExecutor(2) as pool:
        results = list(pool.map(final_success, tasks))
    for weights in ("naive_gail", "oracle"):
        mine = [r for r in results if r[0] == weights]
        print(f"{weights}: success {', '.join(f'{s:.2f} (seed {seed})' for _, seed, s in mine)}"
              f"; mean {np.mean([s for _, _, s in mine]):.3f}")


if __name__ == "__main__":
    main()
