"""Peak RSS of a process that builds 16 Panda arms, steps them, then builds 16 more for
scoring: with the first 16 still open (f-MDP before the close) or closed first (after).

python experiments/panda_copies_peak_memory.py   (each case in a fresh process)
"""

import subprocess
import sys

import numpy as np

CASE = """
import resource, sys
import numpy as np
from oodil.scenarios.panda import PandaTarget
close_first = sys.argv[1] == "closed"
target = PandaTarget((1, 3), 200)

def run(env):
    env.reset(seed=0)
    low, high = env.single_action_space.low, env.single_action_space.high
    rng = np.random.default_rng(0)
    for _ in range(50):
        env.step(rng.uniform(low, high, (env.num_envs, len(low))).astype(np.float32))

train = target.make(16)
run(train)
if close_first:
    train.close()
score = target.make(16)
run(score)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024)
"""


def peak_mb(case: str) -> int:
    out = subprocess.run([sys.executable, "-c", CASE, case], capture_output=True, text=True,
                         check=True)
    return int(out.stdout.split()[-1])


if __name__ == "__main__":
    rows = {case: [peak_mb(case) for _ in range(2)] for case in ("open", "closed")}
    for case, mb in rows.items():
        print(f"{case:>6}: peak RSS {np.mean(mb):.0f} MB ({mb})")
    print(f"closed / open: {np.mean(rows['closed']) / np.mean(rows['open']):.2f}")
