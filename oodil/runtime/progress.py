"""Progress lines for long training jobs (they run in worker processes, so no shared bar)."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.logger import Logger


def silence_sb3(model: BaseAlgorithm) -> BaseAlgorithm:
    """Our progress lines replace SB3's logs; without a logger of its own, every ``learn()``
    leaves an empty SB3-<date> folder in the temp dir."""
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


def step_printer(label: str, total: int, every: float = 0.1) -> Callable[[int, dict], None]:
    """A GAIL progress callback printing one line per ``every`` of ``total`` steps, with steps/s."""
    start = time.perf_counter()
    next_at = [every * total]

    def report(steps: int, info: dict) -> None:
        if steps < next_at[0] and steps < total:
            return
        while next_at[0] <= steps:
            next_at[0] += every * total
        rate = steps / max(time.perf_counter() - start, 1e-9)
        extra = " ".join(f"{k} {v:.3g}" for k, v in info.items() if v is not None)
        print(f"{label}: {steps}/{total} steps ({100 * steps / total:.0f}%), {rate:.0f} steps/s"
              f" {extra}", file=sys.stderr, flush=True)

    return report
