"""DVC stage `experts@<source>`: the demonstrator of one source, evaluated on its own dynamics.

The scenario decides what that is (`Scenario.train_demonstrator`): MuJoCo trains TRPO on the
source's true reward and saves it with its normaliser; Driving and Panda have a handmade rule
(nothing to train), evaluated the same way so every source's demonstrator is on record.
With ``demos.path`` set the pool is the user's file and no demonstrator is trained.
"""

import sys
import time

from oodil import scenarios
from oodil.config.settings import load_settings
from oodil.data import atomic_path, write_json
from oodil.runtime import paths
from oodil.runtime.stage import run_stage


def main() -> None:
    if len(sys.argv) != 2:
        raise ValueError("usage: python stages/experts.py <source name>")
    name = sys.argv[1]
    settings = load_settings()
    scenario = scenarios.build(settings.params)
    scenario.source(name)  # an unknown name fails before anything is written
    if settings.demos.path:
        with atomic_path(paths.EXPERTS / name) as out:
            out.mkdir(parents=True)
            write_json(out / "expert.json", {"source": name, "kind": "none",
                                             "demos_path": settings.demos.path})
        print(f"experts {name}: none trained (demos.path = {settings.demos.path} is the pool)")
        return
    start = time.perf_counter()
    with atomic_path(paths.EXPERTS / name) as out:
        out.mkdir(parents=True)
        info = scenario.train_demonstrator(name, settings.experts, settings.seed, out)
        write_json(out / "expert.json", info)
    ev = info["evaluation"]
    print(f"experts {name}: return {ev['return_mean']:.1f} ± {ev['return_std']:.1f} over "
          f"{ev['episodes']} episodes on its own dynamics "
          f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    run_stage(main)
