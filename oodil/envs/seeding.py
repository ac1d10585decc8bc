"""One seeding rule for our vector envs: an int seeds env i with ``seed + i`` (gymnasium's)."""

from __future__ import annotations


def per_env_seeds(seed: int | list[int] | None, num_envs: int) -> list[int | None]:
    if seed is None:
        return [None] * num_envs
    seeds = [seed + i for i in range(num_envs)] if isinstance(seed, int) else list(seed)
    if len(seeds) != num_envs:
        raise ValueError(f"need {num_envs} seeds, got {len(seeds)}")
    return seeds
