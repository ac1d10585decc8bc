"""Which Panda arms can push the box at all: the reason the joint-4 arm is not a source.

    python experiments/panda_reach.py

For each arm (its disabled joints held at home): (1) the `straight` rule's success rate over 10
episodes in the simulator; (2) a kinematic check without contacts: from the home pose, damped
least squares on the enabled joints (joint limits kept) drives the hand along the push line
(y = 0, z = 3 cm, x from 0.40 to 0.84) and the largest hand error is printed; for the joint-4
arm also with the elbow held at other angles (the rest of its home pose by IK, as
``PandaPushEnv(held=...)`` does).
"""

from __future__ import annotations

import numpy as np

from oodil.envs.panda import GOAL_X, HOME, PandaPushEnv
from oodil.reporting.tables import format_table
from oodil.scenarios.panda import PUSH_HEIGHT, ScriptedPush, run_episode


def push_line_error(env: PandaPushEnv, home: np.ndarray) -> float:
    """Largest hand error along the push line, kinematics only (``PandaPushEnv.reach``)."""
    q, worst = home.copy(), 0.0
    for x in np.linspace(0.40, GOAL_X + 0.03, 23):
        target = np.array([x, 0.0, PUSH_HEIGHT])
        q = env.reach(q, target, iterations=40)
        worst = max(worst, float(np.linalg.norm(target - env.ee_position())))
    return worst


def rule_success(disabled: tuple[int, ...], episodes: int = 10,
                 held: dict[int, float] | None = None) -> float:
    env = PandaPushEnv(disabled, held=held)
    rule = ScriptedPush("straight")
    ok = [run_episode(env, rule, seed)[4] for seed in range(episodes)]
    env.close()
    return float(np.mean(ok))


def main() -> None:
    rows = []
    for disabled in [(1, 3), (1,), (6,), (4,)]:
        env = PandaPushEnv(disabled)
        rows.append({"disabled joints": str(list(disabled)), "elbow held at": "home",
                     "rule success": rule_success(disabled),
                     "push-line max error (m)": round(push_line_error(env, HOME.copy()), 3)})
        env.close()
    for elbow in (-2.2, -1.8, -1.6, -1.4, -1.0, -0.6):
        env = PandaPushEnv((4,), held={4: elbow})  # its other joints' home by IK
        rows.append({"disabled joints": "[4]", "elbow held at": f"{elbow} rad",
                     "rule success": rule_success((4,), held={4: elbow}),
                     "push-line max error (m)": round(push_line_error(env, env.home), 3)})
        env.close()
    print(format_table(rows))


if __name__ == "__main__":
    main()
